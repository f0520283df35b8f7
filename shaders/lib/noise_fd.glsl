// Noise at a point and at two nearby points in one pass over the impulses, for finite-difference
// gradients (bump mapping in shaders/material.glsl).
//
// The impulses visited, their draws and the truncation test are those of the point p itself
// (exactly as _gn_gabor2d_cell / _gn_gabor3d_cell / _gn_surface3d_cell), so the first value is
// the noise at p bit for bit in which impulses count; the two offset points p + e1, p + e2
// reuse that impulse set with their own envelope and phase. Their difference quotients are
// therefore the finite differences of a smooth function (no jumps where an impulse crosses the
// truncation radius between p and p + e), about a third of the cost of three evaluations.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   vec3 _gn_gabor2d_fd(ivec2 cell, vec2 frac, vec2 e1, vec2 e2)
//   vec3 _gn_gabor3d_fd(ivec3 cell, vec3 frac, vec3 normal, vec3 e1, vec3 e2, bool surface)
//       (n(p), n(p + e1), n(p + e2)), normalised; offsets e1, e2 in cell units (small: at
//       most a fraction of a cell). `surface` selects setup-free surface noise with the unit
//       `normal` (the same normal at all three points); otherwise solid noise.
//
// Periodic noise (GN_PERIODIC): cell, frac and the offsets are in the periodic cells (sides
// u_cell_scale in nominal cells, lib/kernel.glsl); the offsets from the impulses and e1, e2
// are scaled by u_cell_scale (float32, as _gn_gabor2d_cell does) before the truncation test,
// envelope and phase, so the first value is _gn_gabor2d_cell's / _gn_gabor3d_cell's noise at p
// and the three values are of the periodic noise.

#include "lib/surface.glsl"

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

vec3 _gn_kernel3(float d2, vec3 d, vec3 e1, vec3 e2, vec3 frequency) {
    vec3 p1 = d + e1;
    vec3 p2 = d + e2;
    return vec3(_gn_kernel(d2, dot(frequency, d)),
                _gn_kernel(dot(p1, p1), dot(frequency, p1)),
                _gn_kernel(dot(p2, p2), dot(frequency, p2)));
}

// The three values' sums over the impulses of one cell. The draws are read in sequence: the
// same values _gn_gabor2d_cell_sum / _gn_gabor3d_cell_sum read at precomputed jumps.
vec3 _gn_gabor2d_fd_cell_sum(uint state, float fx, float fy, vec2 e1, vec2 e2) {
    vec3 sum = vec3(0.0);
    for (int left = _gn_poisson_count(_gn_stream_float(state)); left > 0; --left) {
        float px = _gn_stream_float(state);
        float py = _gn_stream_float(state);
        precise float dx = fx - px;
        precise float dy = fy - py;
#if defined GN_PERIODIC
        dx = dx * u_cell_scale.x;
        dy = dy * u_cell_scale.y;
#endif
        precise float d2 = dx * dx + dy * dy;
        if (_gn_kernel_inside(d2)) {
            float weight = 2.0 * _gn_stream_float(state) - 1.0;
            int region = _gn_region_choose(_gn_stream_float(state));
            float u_f = _gn_stream_float(state);
            float u_theta = _gn_stream_float(state);
            vec2 frequency = _gn_region_frequency2(region, u_f, u_theta);
            sum += weight * _gn_kernel3(d2, vec3(dx, dy, 0.0), vec3(e1, 0.0), vec3(e2, 0.0),
                                       vec3(frequency, 0.0));
        } else {
            _gn_stream_jump(state, GN_JUMP4_MUL, GN_JUMP4_ADD);
        }
    }
    return sum;
}

vec3 _gn_gabor3d_fd_cell_sum(uint state, vec3 f, vec3 normal, vec3 e1, vec3 e2, bool surface) {
    vec3 sum = vec3(0.0);
    for (int left = _gn_poisson_count(_gn_stream_float(state)); left > 0; --left) {
        float px = _gn_stream_float(state);
        float py = _gn_stream_float(state);
        float pz = _gn_stream_float(state);
        precise vec3 d = f - vec3(px, py, pz);
#if defined GN_PERIODIC
        d.xy = d.xy * u_cell_scale;
#endif
        precise float d2 = d.x * d.x + d.y * d.y + d.z * d.z;
        if (_gn_kernel_inside(d2)) {
            float weight;
            vec3 frequency = _gn_draw_kernel3(state, weight);
            if (surface) {
                frequency = _gn_project_frequency(frequency, normal);
            }
            sum += weight * _gn_kernel3(d2, d, e1, e2, frequency);
        } else {
            _gn_stream_jump(state, GN_JUMP5_MUL, GN_JUMP5_ADD);
        }
    }
    return sum;
}

vec3 _gn_gabor2d_fd(ivec2 cell, vec2 frac, vec2 e1, vec2 e2) {
    vec3 sum = vec3(0.0);
#if defined GN_PERIODIC
    e1 = e1 * u_cell_scale;  // periodic cell units -> nominal cell units, as the offsets
    e2 = e2 * u_cell_scale;
#endif
#define GN_VISIT(state, fx, fy) sum += _gn_gabor2d_fd_cell_sum(state, fx, fy, e1, e2)
    GN_FOR_NEAR_CELLS2(cell, frac, GN_VISIT)
#undef GN_VISIT
    return sum * u_inv_sigma;
}

vec3 _gn_gabor3d_fd(ivec3 cell, vec3 frac, vec3 normal, vec3 e1, vec3 e2, bool surface) {
    vec3 sum = vec3(0.0);
#if defined GN_PERIODIC
    e1.xy = e1.xy * u_cell_scale;
    e2.xy = e2.xy * u_cell_scale;
#endif
#define GN_VISIT(state, f) sum += _gn_gabor3d_fd_cell_sum(state, f, normal, e1, e2, surface)
    GN_FOR_NEAR_CELLS3(cell, frac, GN_VISIT)
#undef GN_VISIT
    return sum * u_inv_sigma;
}
