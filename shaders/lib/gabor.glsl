// Sparse Gabor noise at one point, evaluated alone (docs/ALGORITHM.md): the 5x5 (5x5x5)
// neighbour cells of the point's cell, their impulses from the counter-based hash.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   uniform uint  u_seed_hash;      _gn_pcg(seed) (designer.prng.pcg of the spec's seed)
//   uniform float u_inv_sigma;      1 / sigma (designer.normalization.noise_sigma)
//   uniform float u_inv_cell_size;  1 / s, per noise unit (only for _gn_gabor2d / _gn_gabor3d)
//   (with GN_COMPLEX defined, every float result below is a vec2: Z / sigma, (Re, Im))
//   float _gn_gabor2d_cell(ivec2 cell, vec2 frac)  normalised noise n = N / sigma at the
//                                                  point cell + frac (cell units, frac in
//                                                  [0, 1) as designer.params.split_coordinates
//                                                  makes it)
//   float _gn_gabor3d_cell(ivec3 cell, vec3 frac)  the same for solid noise
//   float _gn_gabor2d(vec2 p), _gn_gabor3d(vec3 p) convenience for a point in noise units; the
//                                                  float32 split loses precision far from the
//                                                  origin (use the _cell forms there)
//
// Cost structure: whole cells whose box is certainly beyond the radius are culled by
// narrowing the loop bounds (_gn_cell_range, conservative); each impulse first draws only its
// position, the rest of its draws only when it is inside the radius; every draw is read at a
// precomputed LCG jump from the impulse's base state, so the draws do not form one long
// serial chain of multiplications. (On llvmpipe, where fragments run in SIMD lanes, an `if`
// does not skip work; a variant that searched for the next accepted impulse in an inner loop
// was measured slower there.)

#include "lib/prng.glsl"
#include "lib/poisson.glsl"
#include "lib/regions.glsl"
#include "lib/kernel.glsl"
#if defined GN_VARIATION
#include "lib/fields.glsl"
// Variation (lib/fields.glsl): 2D impulses learn their cell, where their fields are read.
#define GN_CELL_PARAM , ivec2 impulse_cell
#define GN_CELL_ARG(cell) , cell
#else
#define GN_CELL_PARAM
#define GN_CELL_ARG(cell)
#endif

// GN_TIME_PHASE(phase, state): the kernel phase (cycles) of the impulse of base state `state`,
// plus its phase term nu_i t in an animated frame (GN_ANIMATED: the program includes
// lib/animation.glsl before this file); `phase` unchanged in a still one, so still programs
// compile exactly as before.
#if defined GN_ANIMATED
#define GN_TIME_PHASE(phase, state) ((phase) + _gn_time_phase(state))
#else
#define GN_TIME_PHASE(phase, state) (phase)
#endif

uniform uint u_seed_hash;
uniform float u_inv_sigma;
uniform float u_inv_cell_size;

// GN_FOR_NEAR_CELLS2(CELL, FRAC, VISIT) and GN_FOR_NEAR_CELLS3(CELL, FRAC, VISIT): the loop over
// the neighbour cells of the point CELL + FRAC that can hold an impulse within reach (whole
// cells certainly beyond it culled by _gn_cell_range). For each cell it runs the statement
// VISIT(state, fx, fy) (2D) or VISIT(state, f) (3D): `state` is the cell's hashed PRNG state,
// fx, fy / f the point relative to that cell's origin (frac - offset, each coordinate rounded
// once, as the truncation test needs). GLSL has no function-valued arguments, hence macros:
// a user #defines its VISIT just before the loop and #undefs it after (_gn_gabor3d_cell below).
#if defined GN_ANTIALIAS
// Anti-aliased: the filtered kernel reaches R / sqrt(m) nominal cells along x and y
// (u_filter_reach cells visited); the culling below leaves gaps in (periodic) cell units,
// which are never wider than nominal units, so it stays conservative.
#define GN_FOR_NEAR_CELLS2(CELL, FRAC, VISIT) \
    for (int oy = -u_filter_reach.y; oy <= u_filter_reach.y; ++oy) { \
        float gap_y = _gn_axis_gap((FRAC).y, oy); \
        float rest_y = GN_RADIUS2 + GN_CULL_MARGIN2 - u_filter_shrink.y * gap_y * gap_y; \
        ivec2 range_x = _gn_cell_range_to((FRAC).x, rest_y / u_filter_shrink.x, \
                                         u_filter_reach.x); \
        precise float fy = (FRAC).y - float(oy); \
        for (int ox = range_x.x; ox <= range_x.y; ++ox) { \
            precise float fx = (FRAC).x - float(ox); \
            VISIT(_gn_cell_seed2_hashed(u_seed_hash, (CELL) + ivec2(ox, oy)), fx, fy); \
        } \
    }

#define GN_FOR_NEAR_CELLS3(CELL, FRAC, VISIT) \
    for (int oz = -GN_R; oz <= GN_R; ++oz) { \
        float gap_z = _gn_axis_gap((FRAC).z, oz); \
        float reach_z = GN_RADIUS2 + GN_CULL_MARGIN2 - gap_z * gap_z; \
        ivec2 range_y = _gn_cell_range_to((FRAC).y, reach_z / u_filter_shrink.y, \
                                         u_filter_reach.y); \
        precise float fz = (FRAC).z - float(oz); \
        for (int oy = range_y.x; oy <= range_y.y; ++oy) { \
            float gap_y = _gn_axis_gap((FRAC).y, oy); \
            float rest_y = reach_z - u_filter_shrink.y * gap_y * gap_y; \
            ivec2 range_x = _gn_cell_range_to((FRAC).x, rest_y / u_filter_shrink.x, \
                                             u_filter_reach.x); \
            precise float fy = (FRAC).y - float(oy); \
            for (int ox = range_x.x; ox <= range_x.y; ++ox) { \
                precise float fx = (FRAC).x - float(ox); \
                VISIT(_gn_cell_seed3_hashed(u_seed_hash, (CELL) + ivec3(ox, oy, oz)), \
                      vec3(fx, fy, fz)); \
            } \
        } \
    }
#else
#define GN_FOR_NEAR_CELLS2(CELL, FRAC, VISIT) \
    for (int oy = -GN_R; oy <= GN_R; ++oy) { \
        float gap_y = _gn_axis_gap((FRAC).y, oy); \
        ivec2 range_x = _gn_cell_range((FRAC).x, GN_RADIUS2 + GN_CULL_MARGIN2 - gap_y * gap_y); \
        precise float fy = (FRAC).y - float(oy); \
        for (int ox = range_x.x; ox <= range_x.y; ++ox) { \
            precise float fx = (FRAC).x - float(ox); \
            VISIT(_gn_cell_seed2_hashed(u_seed_hash, (CELL) + ivec2(ox, oy)), fx, fy); \
        } \
    }

#define GN_FOR_NEAR_CELLS3(CELL, FRAC, VISIT) \
    for (int oz = -GN_R; oz <= GN_R; ++oz) { \
        float gap_z = _gn_axis_gap((FRAC).z, oz); \
        float reach_z = GN_RADIUS2 + GN_CULL_MARGIN2 - gap_z * gap_z; \
        ivec2 range_y = _gn_cell_range((FRAC).y, reach_z); \
        precise float fz = (FRAC).z - float(oz); \
        for (int oy = range_y.x; oy <= range_y.y; ++oy) { \
            float gap_y = _gn_axis_gap((FRAC).y, oy); \
            ivec2 range_x = _gn_cell_range((FRAC).x, reach_z - gap_y * gap_y); \
            precise float fy = (FRAC).y - float(oy); \
            for (int ox = range_x.x; ox <= range_x.y; ++ox) { \
                precise float fx = (FRAC).x - float(ox); \
                VISIT(_gn_cell_seed3_hashed(u_seed_hash, (CELL) + ivec3(ox, oy, oz)), \
                      vec3(fx, fy, fz)); \
            } \
        } \
    }
#endif

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

// Un-normalised sum over the impulses of one 2D cell, for the point at (fx, fy) relative to
// the cell's origin (fx = frac.x - float(ox), already rounded as the truncation test needs).
// Contribution of the impulse whose draws follow `state` (0 when outside the radius).
GN_SUM_T _gn_gabor2d_impulse(uint state, float fx, float fy GN_CELL_PARAM) {
    float px = _gn_stream_float_at(state, GN_JUMP1_MUL, GN_JUMP1_ADD);
    float py = _gn_stream_float_at(state, GN_JUMP2_MUL, GN_JUMP2_ADD);
    precise float dx = fx - px;
    precise float dy = fy - py;
#if defined GN_PERIODIC
    dx = dx * u_cell_scale.x;
    dy = dy * u_cell_scale.y;
#endif
#if defined GN_ANTIALIAS
    precise float d2 = dx * dx * u_filter_shrink.x + dy * dy * u_filter_shrink.y;
#else
    precise float d2 = dx * dx + dy * dy;
#endif
    GN_SUM_T value = GN_SUM_T(0.0);
    if (_gn_kernel_inside(d2)) {
        float weight = 2.0 * _gn_stream_float_at(state, GN_JUMP3_MUL, GN_JUMP3_ADD) - 1.0;
        float u_region = _gn_stream_float_at(state, GN_JUMP4_MUL, GN_JUMP4_ADD);
        float u_f = _gn_stream_float_at(state, GN_JUMP5_MUL, GN_JUMP5_ADD);
        float u_theta = _gn_stream_float_at(state, GN_JUMP6_MUL, GN_JUMP6_ADD);
#if defined GN_VARIATION
        vec2 frequency =
            _gn_varied_frequency2(impulse_cell, vec2(px, py), u_region, u_f, u_theta, weight);
#else
        vec2 frequency = _gn_region_frequency2(_gn_region_choose(u_region), u_f, u_theta);
#endif
#if defined GN_ANTIALIAS
        weight *= _gn_filter_amplitude(frequency);
        frequency *= u_filter_shrink;
#endif
        value = weight * GN_TERM_AT(d2, GN_TIME_PHASE(dot(frequency, vec2(dx, dy)), state),
                                    GN_HALF_SLOPE(vec3(dx, dy, 0.0)), vec3(frequency, 0.0));
    }
    return value;
}

GN_SUM_T _gn_gabor2d_cell_sum(uint state, float fx, float fy GN_CELL_PARAM) {
    GN_SUM_T sum = GN_SUM_T(0.0);
    // `state` is positioned after the count draw; impulse j's draws k = 1..6 are read at
    // LCG^k of its base state, and the base advances by one 6-step jump per impulse.
    // (Unrolling this loop by two was measured slower on llvmpipe: the masked second
    // impulse of an odd count costs a whole evaluation.)
    int count = _gn_poisson_count(_gn_stream_float(state));
    for (int j = 0; j < count; ++j) {
        sum += _gn_gabor2d_impulse(state, fx, fy GN_CELL_ARG(impulse_cell));
        _gn_stream_jump(state, GN_JUMP6_MUL, GN_JUMP6_ADD);
    }
    return sum;
}

GN_SUM_T _gn_gabor2d_cell(ivec2 cell, vec2 frac) {
    GN_SUM_T sum = GN_SUM_T(0.0);
#define GN_VISIT(state, fx, fy) \
    sum += _gn_gabor2d_cell_sum(state, fx, fy GN_CELL_ARG(cell + ivec2(ox, oy)))
    GN_FOR_NEAR_CELLS2(cell, frac, GN_VISIT)
#undef GN_VISIT
    return sum * u_inv_sigma;
}

// Un-normalised sum over the impulses of one 3D cell (see _gn_gabor2d_cell_sum).
GN_SUM_T _gn_gabor3d_cell_sum(uint state, vec3 f) {
    GN_SUM_T sum = GN_SUM_T(0.0);
    for (int left = _gn_poisson_count(_gn_stream_float(state)); left > 0; --left) {
        float px = _gn_stream_float_at(state, GN_JUMP1_MUL, GN_JUMP1_ADD);
        float py = _gn_stream_float_at(state, GN_JUMP2_MUL, GN_JUMP2_ADD);
        float pz = _gn_stream_float_at(state, GN_JUMP3_MUL, GN_JUMP3_ADD);
        precise vec3 d = f - vec3(px, py, pz);
#if defined GN_PERIODIC
        d.xy = d.xy * u_cell_scale;
#endif
#if defined GN_ANTIALIAS
        precise float d2 =
            d.x * d.x * u_filter_shrink.x + d.y * d.y * u_filter_shrink.y + d.z * d.z;
#else
        precise float d2 = d.x * d.x + d.y * d.y + d.z * d.z;
#endif
        if (_gn_kernel_inside(d2)) {
            float weight = 2.0 * _gn_stream_float_at(state, GN_JUMP4_MUL, GN_JUMP4_ADD) - 1.0;
            int region = _gn_region_choose(_gn_stream_float_at(state, GN_JUMP5_MUL, GN_JUMP5_ADD));
            float u_f = _gn_stream_float_at(state, GN_JUMP6_MUL, GN_JUMP6_ADD);
            float u_theta = _gn_stream_float_at(state, GN_JUMP7_MUL, GN_JUMP7_ADD);
            float u_phi = _gn_stream_float_at(state, GN_JUMP8_MUL, GN_JUMP8_ADD);
            vec3 frequency = _gn_region_frequency3(region, u_f, u_theta, u_phi);
#if defined GN_ANTIALIAS
            weight *= _gn_filter_amplitude(frequency.xy);
            frequency.xy *= u_filter_shrink;
#endif
            sum += weight * GN_TERM_AT(d2, GN_TIME_PHASE(dot(frequency, d), state),
                                       GN_HALF_SLOPE(d), frequency);
        }
        _gn_stream_jump(state, GN_JUMP8_MUL, GN_JUMP8_ADD);
    }
    return sum;
}

GN_SUM_T _gn_gabor3d_cell(ivec3 cell, vec3 frac) {
    GN_SUM_T sum = GN_SUM_T(0.0);
#define GN_VISIT(state, f) sum += _gn_gabor3d_cell_sum(state, f)
    GN_FOR_NEAR_CELLS3(cell, frac, GN_VISIT)
#undef GN_VISIT
    return sum * u_inv_sigma;
}

// Split a noise-unit coordinate into (cell, frac) in float32 (designer.params.split_coordinates
// does this in float64 on the CPU; far from the origin the two differ).
void _gn_split(vec3 p, out ivec3 cell, out vec3 frac) {
    vec3 scaled = p * u_inv_cell_size;
    vec3 base = floor(scaled);
    frac = scaled - base;
    cell = ivec3(base);
    bvec3 wrapped = greaterThanEqual(frac, vec3(1.0));
    cell += ivec3(wrapped);
    frac = mix(frac, vec3(0.0), wrapped);
}

GN_SUM_T _gn_gabor2d(vec2 p) {
    ivec3 cell;
    vec3 frac;
    _gn_split(vec3(p, 0.0), cell, frac);
    return _gn_gabor2d_cell(cell.xy, frac.xy);
}

GN_SUM_T _gn_gabor3d(vec3 p) {
    ivec3 cell;
    vec3 frac;
    _gn_split(p, cell, frac);
    return _gn_gabor3d_cell(cell, frac);
}
