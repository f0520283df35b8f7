// Program: the first pass of the binned renderer (compute). Generates the impulses of every
// cell of a tile's grid once and sorts them into bins, so the second pass (noise_binned.glsl)
// reads them instead of re-deriving them per pixel.
//
// The grid covers cells u_grid_origin .. u_grid_origin + u_grid_size - 1 (x, y); each cell is
// split into GN_BINS_X x GN_BINS_Y bins (powers of two, so `int(p * GN_BINS_X)` of an exact
// position draw p is exact). Bins are numbered row-major over the whole grid: bin column
// cx * GN_BINS_X + bx, bin row cy * GN_BINS_Y + by. Impulses are stored bin by bin in that order
// (within a bin: depth layer, then the order of the cell's stream), so every run of bins along
// one bin row is one contiguous range of impulses; u_offsets (an image of (columns + 1) x rows)
// holds the first impulse of each bin, column `columns` the end of the row.
//
// Kernels, one per define (all with local size GN_GROUP_SIZE):
//   GN_KERNEL_COUNT    one invocation per cell: impulse count of each of its bins -> u_counts
//   GN_KERNEL_ROWSUM   one invocation per bin row: its total -> b_row_total[row]
//   GN_KERNEL_BASE     one invocation: exclusive scan of the row totals -> b_row_base[row],
//                      the grand total -> b_row_base[rows]
//   GN_KERNEL_OFFSETS  one invocation per bin row: u_offsets = base + exclusive scan of counts
//   GN_KERNEL_SCATTER  one invocation per cell: regenerates the impulses, writes their records
//                      to u_impulse_a / u_impulse_b at offset + rank within the bin
// Surface noise on the plane z = view.z (GN_SLICE3D and GN_SURFACE_PLANE): as solid noise,
// with each frequency projected into the plane (normal +z) and renormalised.
// Solid noise (GN_SLICE3D): the cells of the 5 depth layers around the slice z are folded into
// the 2D grid; impulses with dz^2 >= R^2 are dropped, and each record carries
// dz2 = dz*dz (exact, `precise`), the z envelope in its weight and fz dz as a phase (cycles).
//
// Impulse records at texel (slot % GN_IMPULSE_WIDTH, slot / GN_IMPULSE_WIDTH):
//   u_impulse_a (RGBA32UI): the packed record of lib/impulse_record.glsl
//   u_impulse_b (RG32F, GN_SLICE3D or GN_ANIMATED): (dz2, fz * dz) (the phase in cycles; 0, 0
//                in 2D), plus the impulse's phase term nu_i t (lib/animation.glsl) in an
//                animated frame

#if defined COMPUTE_SHADER

#include "lib/prng.glsl"
#include "lib/poisson.glsl"
#include "lib/regions.glsl"
#include "lib/kernel.glsl"
#include "lib/impulse_record.glsl"
#if defined GN_ANIMATED
#include "lib/animation.glsl"
#endif
#if defined GN_VARIATION
#include "lib/fields.glsl"
// Variation (2D): records hold weight * gain / u_record_gain_bound (the gain is at most the
// bound, so the packed weight stays in [-1, 1]); the pixel pass multiplies the bound back in
// through its u_inv_sigma.
uniform float u_record_gain_bound;
#endif

layout(local_size_x = GN_GROUP_SIZE) in;

uniform uint u_seed_hash;
uniform ivec2 u_grid_origin;
uniform ivec2 u_grid_size;
uniform int u_depth_cell;
uniform float u_depth_frac;

const int GN_BIN_COUNT = GN_BINS_X * GN_BINS_Y;

layout(std430, binding = 0) buffer GnRowTotals {
    uint b_row_total[];
};
layout(std430, binding = 1) buffer GnRowBases {
    uint b_row_base[];
};

layout(r32ui, binding = 0) uniform uimage2D u_counts;
layout(r32ui, binding = 1) uniform uimage2D u_offsets;
layout(rgba32ui, binding = 2) uniform writeonly uimage2D u_impulse_a;
#if defined GN_SLICE3D || defined GN_ANIMATED
layout(rg32f, binding = 3) uniform writeonly image2D u_impulse_b;
#endif

#if defined GN_SLICE3D
const int GN_LAYERS = 2 * GN_R + 1;
#else
const int GN_LAYERS = 1;
#endif

// Stream of one layer of a grid cell, positioned after the count draw; returns the count.
int _gn_cell_stream(ivec2 cell, int layer, out uint state) {
#if defined GN_SLICE3D
    state = _gn_cell_seed3_hashed(u_seed_hash, ivec3(cell, u_depth_cell + layer - GN_R));
#else
    state = _gn_cell_seed2_hashed(u_seed_hash, cell);
#endif
    return _gn_poisson_count(_gn_stream_float(state));
}

int _gn_bin_of(float px, float py) {
    return int(py * float(GN_BINS_Y)) * GN_BINS_X + int(px * float(GN_BINS_X));
}

ivec2 _gn_bin_texel(ivec2 grid_cell, int bin) {
    return grid_cell * ivec2(GN_BINS_X, GN_BINS_Y) + ivec2(bin % GN_BINS_X, bin / GN_BINS_X);
}

void main() {
#if defined GN_KERNEL_COUNT || defined GN_KERNEL_SCATTER
    int index = int(gl_GlobalInvocationID.x);
    if (index >= u_grid_size.x * u_grid_size.y) {
        return;
    }
    ivec2 grid_cell = ivec2(index % u_grid_size.x, index / u_grid_size.x);
    ivec2 cell = u_grid_origin + grid_cell;
    uint tally[GN_BIN_COUNT];
    for (int bin = 0; bin < GN_BIN_COUNT; ++bin) {
        tally[bin] = 0u;
    }
#if defined GN_KERNEL_SCATTER
    uint first[GN_BIN_COUNT];
    for (int bin = 0; bin < GN_BIN_COUNT; ++bin) {
        first[bin] = imageLoad(u_offsets, _gn_bin_texel(grid_cell, bin)).x;
    }
#endif
    for (int layer = 0; layer < GN_LAYERS; ++layer) {
        uint state;
        int count = _gn_cell_stream(cell, layer, state);
#if defined GN_SLICE3D
        precise float fz = u_depth_frac - float(layer - GN_R);
#endif
        for (int j = 0; j < count; ++j) {
#if defined GN_ANIMATED && defined GN_KERNEL_SCATTER
            uint base = state;
#endif
            uint px_draw = _gn_stream_next(state);
            uint py_draw = _gn_stream_next(state);
            float px = _gn_unit_float(px_draw);
            float py = _gn_unit_float(py_draw);
#if defined GN_SLICE3D
            float pz = _gn_stream_float(state);
            precise float dz = fz - pz;
            precise float dz2 = dz * dz;
            if (!_gn_kernel_inside(dz2)) {
                _gn_stream_jump(state, GN_JUMP5_MUL, GN_JUMP5_ADD);
                continue;
            }
#endif
            int bin = _gn_bin_of(px, py);
#if defined GN_KERNEL_COUNT
            tally[bin] += 1u;
#if defined GN_SLICE3D
            _gn_stream_jump(state, GN_JUMP5_MUL, GN_JUMP5_ADD);
#else
            _gn_stream_jump(state, GN_JUMP4_MUL, GN_JUMP4_ADD);
#endif
#else
            float weight = 2.0 * _gn_stream_float(state) - 1.0;
            float u_region = _gn_stream_float(state);
            float u_f = _gn_stream_float(state);
            float u_theta = _gn_stream_float(state);
#if !defined GN_VARIATION
            int region = _gn_region_choose(u_region);
#endif
#if defined GN_SLICE3D
            float u_phi = _gn_stream_float(state);
            vec3 frequency = _gn_region_frequency3(region, u_f, u_theta, u_phi);
#if defined GN_SURFACE_PLANE
            // Surface noise on the plane z = const (normal +z): the frequency projected into
            // the plane, renormalised (_gn_project_frequency in lib/surface.glsl).
            float tangent_length = length(frequency.xy);
            float magnitude = length(frequency);
            frequency = (tangent_length <= 1.0e-7 * magnitude || tangent_length == 0.0)
                ? vec3(0.0)
                : vec3(frequency.xy * (magnitude / tangent_length), 0.0);
#endif
            weight *= exp2((-GN_LOG2E * u_envelope_rate) * dz2);
#elif defined GN_VARIATION
            vec2 frequency = _gn_varied_frequency2(cell, vec2(px, py), u_region, u_f, u_theta,
                                                   weight);
            weight /= u_record_gain_bound;
#else
            vec2 frequency = _gn_region_frequency2(region, u_f, u_theta);
#endif
            uint slot = first[bin] + tally[bin];
            tally[bin] += 1u;
            ivec2 texel = ivec2(int(slot % uint(GN_IMPULSE_WIDTH)),
                                int(slot / uint(GN_IMPULSE_WIDTH)));
            imageStore(u_impulse_a, texel,
                       _gn_record_pack(px_draw, py_draw, grid_cell.x, weight, frequency.xy));
#if defined GN_SLICE3D && defined GN_ANIMATED
            imageStore(u_impulse_b, texel,
                       vec4(dz2, frequency.z * dz + _gn_time_phase(base), 0.0, 0.0));
#elif defined GN_SLICE3D
            imageStore(u_impulse_b, texel, vec4(dz2, frequency.z * dz, 0.0, 0.0));
#elif defined GN_ANIMATED
            imageStore(u_impulse_b, texel, vec4(0.0, _gn_time_phase(base), 0.0, 0.0));
#endif
#endif
        }
    }
#if defined GN_KERNEL_COUNT
    for (int bin = 0; bin < GN_BIN_COUNT; ++bin) {
        imageStore(u_counts, _gn_bin_texel(grid_cell, bin), uvec4(tally[bin]));
    }
#endif

#elif defined GN_KERNEL_ROWSUM
    int row = int(gl_GlobalInvocationID.x);
    if (row >= u_grid_size.y * GN_BINS_Y) {
        return;
    }
    uint sum = 0u;
    for (int column = 0; column < u_grid_size.x * GN_BINS_X; ++column) {
        sum += imageLoad(u_counts, ivec2(column, row)).x;
    }
    b_row_total[row] = sum;

#elif defined GN_KERNEL_BASE
    if (gl_GlobalInvocationID.x != 0u) {
        return;
    }
    uint sum = 0u;
    int rows = u_grid_size.y * GN_BINS_Y;
    for (int row = 0; row < rows; ++row) {
        b_row_base[row] = sum;
        sum += b_row_total[row];
    }
    b_row_base[rows] = sum;

#elif defined GN_KERNEL_OFFSETS
    int row = int(gl_GlobalInvocationID.x);
    if (row >= u_grid_size.y * GN_BINS_Y) {
        return;
    }
    uint sum = b_row_base[row];
    int columns = u_grid_size.x * GN_BINS_X;
    for (int column = 0; column < columns; ++column) {
        imageStore(u_offsets, ivec2(column, row), uvec4(sum));
        sum += imageLoad(u_counts, ivec2(column, row)).x;
    }
    imageStore(u_offsets, ivec2(columns, row), uvec4(sum));
#endif
}

#endif
