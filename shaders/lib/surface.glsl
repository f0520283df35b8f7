// Setup-free surface noise (Lagae et al. 2009, section 5) at one point, evaluated alone:
// the impulses are exactly those of solid noise (same cells, hash, draws, 3D truncation test
// d2 < R^2 in cell units, 3D envelope exp(-q d2)); each kernel oscillates along its frequency
// vector projected into the tangent plane of the shaded point and renormalised to its length:
// f -> |f| normalise(f - <f, n> n), zero when f is parallel to n. Twin of
// designer.reference.evaluate_points with normals (project_to_tangent_plane).
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   float _gn_surface3d_cell(ivec3 cell, vec3 frac, vec3 normal)
//       normalised surface noise n = N / sigma at the point cell + frac (cell units, frac in
//       [0, 1)) with unit normal `normal`; sigma is the solid-noise sigma (u_inv_sigma), see
//       designer.normalization (a vec2, Z / sigma, with GN_COMPLEX defined)
//   vec3 _gn_project_frequency(vec3 frequency, vec3 normal)
//       the projected frequency vector (cycles per cell)
//   vec3 _gn_draw_kernel3(inout uint state, out float weight)
//       a 3D impulse's weight and kernel frequency, read in sequence after its position
//
// Uses the uniforms of lib/gabor.glsl (u_seed_hash, u_inv_sigma, u_envelope_rate).

#include "lib/gabor.glsl"

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

vec3 _gn_project_frequency(vec3 frequency, vec3 normal) {
    vec3 tangent = frequency - dot(frequency, normal) * normal;
    float tangent_length = length(tangent);
    float magnitude = length(frequency);
    // The CPU reference's test is tangent_length <= 1e-12 |f|; float32 cannot resolve that,
    // and a kernel that nearly parallel to n has a direction dominated by rounding either way.
    if (tangent_length <= 1.0e-7 * magnitude || tangent_length == 0.0) {
        return vec3(0.0);
    }
    return tangent * (magnitude / tangent_length);
}

// The draws of a 3D impulse after its position, read in sequence from `state`: the weight in
// [-1, 1) and the frequency vector of its kernel (cycles per cell, before any projection).
vec3 _gn_draw_kernel3(inout uint state, out float weight) {
    weight = 2.0 * _gn_stream_float(state) - 1.0;
    int region = _gn_region_choose(_gn_stream_float(state));
    float u_f = _gn_stream_float(state);
    float u_theta = _gn_stream_float(state);
    float u_phi = _gn_stream_float(state);
    return _gn_region_frequency3(region, u_f, u_theta, u_phi);
}

// Un-normalised sum over the impulses of one 3D cell (see _gn_gabor3d_cell_sum in gabor.glsl).
GN_SUM_T _gn_surface3d_cell_sum(uint state, vec3 f, vec3 normal) {
    int left = _gn_poisson_count(_gn_stream_float(state));
    GN_SUM_T sum = GN_SUM_T(0.0);
    while (left > 0) {
        precise vec3 d;
        precise float d2 = GN_RADIUS2;
        uint base = state;  // the impulse's base state (its time phase, lib/animation.glsl)
        while (left > 0) {
            --left;
            base = state;
            float px = _gn_stream_float(state);
            float py = _gn_stream_float(state);
            float pz = _gn_stream_float(state);
            d = f - vec3(px, py, pz);
#if defined GN_PERIODIC
            d.xy = d.xy * u_cell_scale;
#endif
#if defined GN_ANTIALIAS
            d2 = d.x * d.x * u_filter_shrink.x + d.y * d.y * u_filter_shrink.y + d.z * d.z;
#else
            d2 = d.x * d.x + d.y * d.y + d.z * d.z;
#endif
            if (_gn_kernel_inside(d2)) {
                break;
            }
            _gn_stream_jump(state, GN_JUMP5_MUL, GN_JUMP5_ADD);
        }
        if (!_gn_kernel_inside(d2)) {
            break;
        }
        float weight;
        vec3 frequency = _gn_project_frequency(_gn_draw_kernel3(state, weight), normal);
#if defined GN_ANTIALIAS
        // the plane render's axis-aligned filter (x, y in the plane of normal +z)
        weight *= _gn_filter_amplitude(frequency.xy);
        frequency.xy *= u_filter_shrink;
#endif
        sum += weight * GN_TERM_AT(d2, GN_TIME_PHASE(dot(frequency, d), base),
                                   GN_HALF_SLOPE(d), frequency);
    }
    return sum;
}

GN_SUM_T _gn_surface3d_cell(ivec3 cell, vec3 frac, vec3 normal) {
    GN_SUM_T sum = GN_SUM_T(0.0);
#define GN_VISIT(state, f) sum += _gn_surface3d_cell_sum(state, f, normal)
    GN_FOR_NEAR_CELLS3(cell, frac, GN_VISIT)
#undef GN_VISIT
    return sum * u_inv_sigma;
}
