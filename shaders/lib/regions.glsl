// Frequency regions: the mixture table and the area-uniform sampling of (F, theta[, phi]).
// Twin of designer/params.py (RegionTable) and designer/reference.py (generate_impulses).
// Frequencies are in cycles per *cell*; orientations are sampled in turns (theta / 2 pi).
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   block GnRegions (std140, binding GN_BINDING_REGIONS = 1), up to GN_MAX_REGIONS = 16:
//       ivec4 _gn_region_info;                          x: number of regions
//       vec4  _gn_region_cumulative[GN_MAX_REGIONS / 4]; cumulative weights, 4 per vec4; the
//                                                       last region's entry is 2.0
//       vec4  _gn_region_frequency[GN_MAX_REGIONS];     (Fc_min^2, Fc_max^2 - Fc_min^2,
//                                                        theta_min, theta_max - theta_min),
//                                                        the angles in turns (radians / 2 pi)
//       vec4  _gn_region_direction[GN_MAX_REGIONS];     (cos theta_min, sin theta_min,
//                                                        sin phi_min, sin phi_max - sin phi_min)
//   int  _gn_region_choose(float u)                    first region i with u < cumulative[i]
//   vec2 _gn_region_frequency2(int region, float u_f, float u_theta)
//   vec3 _gn_region_frequency3(int region, float u_f, float u_theta, float u_phi)
//        frequency vector Fc * omega, with Fc = sqrt(Fc_min^2 + u_f * span) and
//        theta = theta_min + u_theta * span (sin phi likewise in 3D).
//
// Compile-time switches (set by the renderer from the spec):
//   GN_SINGLE_REGION       only one region: no mixture draw lookup
//   GN_FIXED_ORIENTATION   every region has theta_min == theta_max: cos/sin precomputed
//   GN_FIXED_FREQUENCY     every region has F_min == F_max: no frequency draw needed
//   GN_FIXED_ELEVATION     every region has phi_min == phi_max (3D)
// (A switched-off draw is still part of the stream: the draws after it keep their places.)

#include "lib/trig.glsl"

#ifndef GN_BINDING_REGIONS
#define GN_BINDING_REGIONS 1
#endif

layout(std140, binding = GN_BINDING_REGIONS) uniform GnRegions {
    ivec4 _gn_region_info;
    vec4 _gn_region_cumulative[GN_MAX_REGIONS / 4];
    vec4 _gn_region_frequency[GN_MAX_REGIONS];
    vec4 _gn_region_direction[GN_MAX_REGIONS];
};

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

int _gn_region_choose(float u) {
#if defined GN_SINGLE_REGION
    return 0;
#else
    int region = 0;
    int last = _gn_region_info.x - 1;
    while (region < last && u >= _gn_region_cumulative[region >> 2][region & 3]) {
        ++region;
    }
    return region;
#endif
}

// (cos theta, sin theta) of an orientation draw.
vec2 _gn_region_orientation(int region, float u_theta) {
#if defined GN_FIXED_ORIENTATION
    return _gn_region_direction[region].xy;
#else
    vec4 table = _gn_region_frequency[region];
    float turns = table.z + u_theta * table.w;
    return vec2(_gn_cos_cycles(turns), _gn_sin_cycles(turns));
#endif
}

// Fc = sqrt(Fc_min^2 + u_f * (Fc_max^2 - Fc_min^2)), cycles per cell.
float _gn_region_magnitude(int region, float u_f) {
    vec4 table = _gn_region_frequency[region];
#if defined GN_FIXED_FREQUENCY
    return sqrt(table.x);
#else
    return sqrt(table.x + u_f * table.y);
#endif
}

vec2 _gn_region_frequency2(int region, float u_f, float u_theta) {
    return _gn_region_magnitude(region, u_f) * _gn_region_orientation(region, u_theta);
}

vec3 _gn_region_frequency3(int region, float u_f, float u_theta, float u_phi) {
    vec4 direction = _gn_region_direction[region];
    float magnitude = _gn_region_magnitude(region, u_f);
#if defined GN_FIXED_ELEVATION
    float sin_phi = direction.z;
#else
    float sin_phi = direction.z + u_phi * direction.w;
#endif
    float cos_phi = sqrt(max(0.0, 1.0 - sin_phi * sin_phi));
    vec2 planar = _gn_region_orientation(region, u_theta);
    return magnitude * vec3(cos_phi * planar, sin_phi);
}
