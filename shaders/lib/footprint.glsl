// Anti-aliasing with a per-point Gaussian footprint (the material preview's screen-space
// filter; docs/ALGORITHM.md, "Anti-aliasing", general footprint). Twin of
// designer.reference.evaluate_filtered (with its max_reach rule).
//
// A footprint of covariance S (nominal cell units^2; e.g. a quarter of J J^T for the
// derivatives J = [dq/dx, dq/dy] of the noise position per screen pixel) filters every kernel
// in closed form: with M = I + 2 q S,
//     det(M)^(-1/2) exp(-pi^2 f^T (I - M^-1) f / q) exp(-q d^T M^-1 d) cos(2 pi <M^-1 f, d>).
// The filtered kernel extends R sqrt(M_ii) cells along axis i; when that needs more than
// `max_reach` cells (a grazing or far-away footprint), or only a hair more than R cells, it is
// cut at the largest envelope level that fits in the cells visited:
//     K_i = clamp(ceil(R sqrt(M_ii) - GN_REACH_SLACK), R, max_reach),
//     R_eff = min(R, min_i K_i / sqrt(M_ii)),   contributes iff d^T M^-1 d < R_eff^2
// i.e. at an envelope value t_eff = t^((R_eff / R)^2) >= t: for a footprint of 1 % of a cell
// t_eff = 1.02 t, and the loop stays 5 cells wide (up to M_ii = 1.1, t_eff <= t^0.91).
// Whole cells are culled as in lib/gabor.glsl, against the sphere of radius
// R_eff sqrt(lambda_max(M)) that holds the ellipse (lambda_max bounded by the largest row sum
// of |M|), so a small footprint costs about what the unfiltered loop does.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   struct GnFootprint { mat3 inv; float gain; float radius2; ivec3 reach; };
//       M^-1 (2D uses the upper-left 2 x 2), det(M)^(-1/2), R_eff^2, K per axis
//   GnFootprint _gn_footprint(mat3 covariance, int dims, int max_reach)
//   vec3 _gn_gabor2d_fd_filtered(ivec2 cell, vec2 frac, vec2 e1, vec2 e2, GnFootprint fp)
//   vec3 _gn_gabor3d_fd_filtered(ivec3 cell, vec3 frac, vec3 normal, vec3 e1, vec3 e2,
//                                bool surface, GnFootprint fp)
//       (n(p), n(p + e1), n(p + e2)) of the filtered noise, as lib/noise_fd.glsl's unfiltered
//       functions (the same impulse set for the three points, offsets in cell units).
//
// Uses lib/surface.glsl (and through it lib/gabor.glsl's uniforms).

#include "lib/surface.glsl"

const float GN_REACH_SLACK = 0.1;

struct GnFootprint {
    mat3 inv;
    float gain;
    float radius2;
    ivec3 reach;
    float cull2;  // squared radius of a sphere holding the ellipse, cell units (+ margin)
};

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

// Offsets in [-limit, limit] along an axis whose gap from frac is below sqrt(reach2).
ivec2 _gn_footprint_range(float frac, float reach2, int limit) {
    if (reach2 < 0.0) {
        return ivec2(1, 0);
    }
    float reach = sqrt(reach2) + GN_CULL_MARGIN;
    return ivec2(max(-limit, int(floor(frac - 1.0 - reach)) + 1),
                 min(limit, int(ceil(frac + reach)) - 1));
}

GnFootprint _gn_footprint(mat3 covariance, int dims, int max_reach) {
    mat3 m = mat3(1.0) + (2.0 * u_envelope_rate) * covariance;
    if (dims == 2) {
        m[0][2] = 0.0;
        m[1][2] = 0.0;
        m[2] = vec3(0.0, 0.0, 1.0);
    }
    GnFootprint fp;
    fp.inv = inverse(m);
    fp.gain = inversesqrt(max(determinant(m), 1.0e-30));
    vec3 spread = sqrt(vec3(m[0][0], m[1][1], m[2][2]));  // extent / R per axis
    fp.reach = clamp(ivec3(ceil(float(GN_R) * spread - GN_REACH_SLACK)), ivec3(GN_R),
                     ivec3(max_reach));
    vec3 fits = vec3(fp.reach) / spread;
    float radius = min(float(GN_R), min(min(fits.x, fits.y), dims == 3 ? fits.z : fits.x));
    fp.radius2 = radius * radius;
    vec3 rows = abs(m[0]) + abs(m[1]) + abs(m[2]);  // symmetric: row sums = column sums
    float lambda_max = max(max(rows.x, rows.y), dims == 3 ? rows.z : 0.0);
    fp.cull2 = fp.radius2 * lambda_max + GN_CULL_MARGIN2;
    return fp;
}

// One filtered kernel at offset d (and d + e1, d + e2), given M^-1 d and d^T M^-1 d.
vec3 _gn_kernel3_filtered(vec3 d, vec3 e1, vec3 e2, vec3 frequency, GnFootprint fp) {
    vec3 shifted = fp.inv * frequency;
    float lost = dot(frequency, frequency) - dot(frequency, shifted);
    float amplitude = fp.gain * exp(-9.869604401089358 * lost / u_envelope_rate);
    vec3 p1 = d + e1;
    vec3 p2 = d + e2;
    return amplitude * vec3(_gn_kernel(dot(d, fp.inv * d), dot(shifted, d)),
                            _gn_kernel(dot(p1, fp.inv * p1), dot(shifted, p1)),
                            _gn_kernel(dot(p2, fp.inv * p2), dot(shifted, p2)));
}

vec3 _gn_gabor2d_fd_filtered_cell(uint state, vec2 f, vec2 e1, vec2 e2, GnFootprint fp) {
    vec3 sum = vec3(0.0);
    for (int left = _gn_poisson_count(_gn_stream_float(state)); left > 0; --left) {
        float px = _gn_stream_float(state);
        float py = _gn_stream_float(state);
        vec2 d = f - vec2(px, py);
#if defined GN_PERIODIC
        d = d * u_cell_scale;
#endif
        vec3 d3 = vec3(d, 0.0);
        if (dot(d3, fp.inv * d3) < fp.radius2) {
            float weight = 2.0 * _gn_stream_float(state) - 1.0;
            int region = _gn_region_choose(_gn_stream_float(state));
            float u_f = _gn_stream_float(state);
            float u_theta = _gn_stream_float(state);
            vec2 frequency = _gn_region_frequency2(region, u_f, u_theta);
            sum += weight * _gn_kernel3_filtered(d3, vec3(e1, 0.0), vec3(e2, 0.0),
                                                vec3(frequency, 0.0), fp);
        } else {
            _gn_stream_jump(state, GN_JUMP4_MUL, GN_JUMP4_ADD);
        }
    }
    return sum;
}

vec3 _gn_gabor3d_fd_filtered_cell(uint state, vec3 f, vec3 normal, vec3 e1, vec3 e2,
                                 bool surface, GnFootprint fp) {
    vec3 sum = vec3(0.0);
    for (int left = _gn_poisson_count(_gn_stream_float(state)); left > 0; --left) {
        float px = _gn_stream_float(state);
        float py = _gn_stream_float(state);
        float pz = _gn_stream_float(state);
        vec3 d = f - vec3(px, py, pz);
#if defined GN_PERIODIC
        d.xy = d.xy * u_cell_scale;
#endif
        if (dot(d, fp.inv * d) < fp.radius2) {
            float weight;
            vec3 frequency = _gn_draw_kernel3(state, weight);
            if (surface) {
                frequency = _gn_project_frequency(frequency, normal);
            }
            sum += weight * _gn_kernel3_filtered(d, e1, e2, frequency, fp);
        } else {
            _gn_stream_jump(state, GN_JUMP5_MUL, GN_JUMP5_ADD);
        }
    }
    return sum;
}

vec3 _gn_gabor2d_fd_filtered(ivec2 cell, vec2 frac, vec2 e1, vec2 e2, GnFootprint fp) {
    vec3 sum = vec3(0.0);
    for (int oy = -fp.reach.y; oy <= fp.reach.y; ++oy) {
        float gap_y = _gn_axis_gap(frac.y, oy);
        ivec2 range_x = _gn_footprint_range(frac.x, fp.cull2 - gap_y * gap_y, fp.reach.x);
        for (int ox = range_x.x; ox <= range_x.y; ++ox) {
            uint state = _gn_cell_seed2_hashed(u_seed_hash, cell + ivec2(ox, oy));
            sum += _gn_gabor2d_fd_filtered_cell(state, frac - vec2(ox, oy), e1, e2, fp);
        }
    }
    return sum * u_inv_sigma;
}

vec3 _gn_gabor3d_fd_filtered(ivec3 cell, vec3 frac, vec3 normal, vec3 e1, vec3 e2,
                            bool surface, GnFootprint fp) {
    vec3 sum = vec3(0.0);
    for (int oz = -fp.reach.z; oz <= fp.reach.z; ++oz) {
        float gap_z = _gn_axis_gap(frac.z, oz);
        float rest_z = fp.cull2 - gap_z * gap_z;
        ivec2 range_y = _gn_footprint_range(frac.y, rest_z, fp.reach.y);
        for (int oy = range_y.x; oy <= range_y.y; ++oy) {
            float gap_y = _gn_axis_gap(frac.y, oy);
            ivec2 range_x = _gn_footprint_range(frac.x, rest_z - gap_y * gap_y, fp.reach.x);
            for (int ox = range_x.x; ox <= range_x.y; ++ox) {
                uint state = _gn_cell_seed3_hashed(u_seed_hash, cell + ivec3(ox, oy, oz));
                sum += _gn_gabor3d_fd_filtered_cell(state, frac - vec3(ox, oy, oz), normal, e1,
                                                   e2, surface, fp);
            }
        }
    }
    return sum * u_inv_sigma;
}
