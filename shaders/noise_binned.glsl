// Program: the second pass of the binned renderer: per pixel, the impulses of the bins within
// the kernel radius, read from the records of impulse_bins.glsl (2D noise, or the slice of
// solid noise with GN_SLICE3D). Output: R32F, the normalised noise n; with GN_COMPLEX
// (phasor outputs, phase and intensity channels) RGBA32F, lib/phasor.glsl's channels of Z.
//
// The truncation test is the exact one of docs/ALGORITHM.md: dx = (frac.x - float(o.x)) - px
// with o the impulse's cell minus the pixel's, dy likewise, d2 = dx*dx + dy*dy (+ dz2) in
// float32 `precise`; the bin culling around it is conservative (see lib/kernel.glsl).
// Records are read with imageLoad (on llvmpipe about 3x cheaper than texelFetch), one packed
// RGBA32UI record per impulse (lib/impulse_record.glsl).
//
// Uniforms (besides lib/pixel.glsl and lib/kernel.glsl):
//   ivec2 u_grid_origin;                  absolute cell of grid cell (0, 0)
//   float u_inv_sigma;                    1 / sigma
//   uimage2D u_offsets;                   first impulse of each bin (impulse_bins.glsl)
//   uimage2D u_impulse_a;                 packed impulse records
//   image2D u_impulse_b;                  (dz2, phase) of each record (GN_SLICE3D, or
//                                         GN_ANIMATED: the phase then includes nu_i t)

#if defined VERTEX_SHADER

#include "lib/fullscreen.glsl"

#elif defined FRAGMENT_SHADER

#include "lib/kernel.glsl"
#include "lib/pixel.glsl"
#include "lib/impulse_record.glsl"
#if defined GN_COMPLEX
#include "lib/phasor.glsl"
#endif

layout(r32ui, binding = 1) uniform readonly uimage2D u_offsets;
layout(rgba32ui, binding = 2) uniform readonly uimage2D u_impulse_a;
#if defined GN_SLICE3D || defined GN_ANIMATED
layout(rg32f, binding = 3) uniform readonly image2D u_impulse_b;
#endif

uniform ivec2 u_grid_origin;
uniform float u_inv_sigma;

#if defined GN_COMPLEX
layout(location = 0) out vec4 f_noise;
#else
layout(location = 0) out float f_noise;
#endif

const float GN_BIN_HEIGHT = 1.0 / float(GN_BINS_Y);

// Contribution of impulse record i to the pixel (0 outside the kernel radius).
GN_SUM_T _gn_binned_term(uint i, int pixel_cell_x, float frac_x, float fy, float rate) {
    ivec2 texel = ivec2(int(i % uint(GN_IMPULSE_WIDTH)), int(i / uint(GN_IMPULSE_WIDTH)));
    uvec4 record = imageLoad(u_impulse_a, texel);
    int o = _gn_record_offset(record, pixel_cell_x);
    precise float dx = (frac_x - float(o)) - _gn_record_px(record);
    precise float dy = fy - _gn_record_py(record);
#if defined GN_PERIODIC
    dx = dx * u_cell_scale.x;
    dy = dy * u_cell_scale.y;
#endif
    precise float d2 = dx * dx + dy * dy;
    vec2 frequency = _gn_record_frequency(record);
    float phase = frequency.x * dx + frequency.y * dy;
#if defined GN_SLICE3D
    vec2 depth = imageLoad(u_impulse_b, texel).xy;
    precise float d3 = d2 + depth.x;
    phase += depth.y;
#elif defined GN_ANIMATED
    phase += imageLoad(u_impulse_b, texel).y;
    float d3 = d2;
#else
    float d3 = d2;
#endif
    GN_SUM_T value = _gn_record_weight(record) * exp2(rate * d2) * GN_WAVE(phase);
    return _gn_kernel_inside(d3) ? value : GN_SUM_T(0.0);
}

void main() {
    ivec2 cell;
    vec2 frac;
    _gn_pixel_position(cell, frac);
    ivec2 grid_cell = cell - u_grid_origin;
    float rate = -GN_LOG2E * u_envelope_rate;
    GN_SUM_T sum = GN_SUM_T(0.0);
    for (int oy = -GN_R; oy <= GN_R; ++oy) {
        precise float fy = frac.y - float(oy);
        for (int sub = 0; sub < GN_BINS_Y; ++sub) {
            // bin row band [low, low + side) in cell units relative to the pixel's cell
            float low = float(oy) + float(sub) * GN_BIN_HEIGHT;
            float gap = max(max(low - frac.y, frac.y - (low + GN_BIN_HEIGHT)), 0.0);
            float reach2 = GN_RADIUS2 + GN_CULL_MARGIN2 - gap * gap;
            float reach = sqrt(max(reach2, 0.0)) + GN_CULL_MARGIN;
            int first = max(int(floor((frac.x - reach) * float(GN_BINS_X))), -GN_R * GN_BINS_X);
            int last = min(int(floor((frac.x + reach) * float(GN_BINS_X))),
                           (GN_R + 1) * GN_BINS_X - 1);
            int row = (grid_cell.y + oy) * GN_BINS_Y + sub;
            int column = grid_cell.x * GN_BINS_X;
            uint start = imageLoad(u_offsets, ivec2(column + first, row)).x;
            uint end = imageLoad(u_offsets, ivec2(column + last + 1, row)).x;
            if (reach2 < 0.0) {
                end = start;
            }
            // two records per iteration (halves the loop overhead on llvmpipe); the second
            // one may lie past the range (then it is read, possibly as zeros, and dropped)
            for (uint i = start; i < end; i += 2u) {
                sum += _gn_binned_term(i, grid_cell.x, frac.x, fy, rate);
                GN_SUM_T second = _gn_binned_term(i + 1u, grid_cell.x, frac.x, fy, rate);
                sum += i + 1u < end ? second : GN_SUM_T(0.0);
            }
        }
    }
#if defined GN_COMPLEX
    f_noise = _gn_phasor_channels(sum * u_inv_sigma);
#else
    f_noise = sum * u_inv_sigma;
#endif
}

#endif
