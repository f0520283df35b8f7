// Exported animated 2D noise: the time forms of export/noise2d.glsl (designer.export).
//
// Public (t: time, seconds; t = 0 is the still noise):
//   float gn_noise(vec2 p, float t)                 n at p and time t
//   float gn_noise(ivec2 cell, vec2 frac, float t)  the exact cell form at time t
//   vec3  gn_noise_colormap(vec2 p, float t)
//   vec3  gn_noise_colormap(ivec2 cell, vec2 frac, float t)

#include "export/animated.glsl"

float gn_noise(ivec2 cell, vec2 frac, float t) {
    _gn_export_drift(cell, frac, t);
    _gn_export_set_time(t);
    float n = gn_noise(cell, frac);
    _gn_export_set_time(0.0);
    return n;
}

float gn_noise(vec2 p, float t) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split_drifted(vec3(p, 0.0), t, cell, frac);
    _gn_export_set_time(t);
    float n = gn_noise(cell.xy, frac.xy);
    _gn_export_set_time(0.0);
    return n;
}

vec3 gn_noise_colormap(ivec2 cell, vec2 frac, float t) {
    return gn_colormap(gn_display_unit(gn_noise(cell, frac, t)));
}

vec3 gn_noise_colormap(vec2 p, float t) {
    return gn_colormap(gn_display_unit(gn_noise(p, t)));
}
