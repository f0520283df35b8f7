// Exported animated solid noise: the time forms of export/noise_solid.glsl (designer.export).
// The drift moves x and y; z stays (a solid may also be animated through its slice).
//
// Public (t: time, seconds; t = 0 is the still noise):
//   float gn_noise(vec3 p, float t)
//   vec3  gn_noise_colormap(vec3 p, float t)

#include "export/animated.glsl"

float gn_noise(vec3 p, float t) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split_drifted(p, t, cell, frac);
    _gn_export_set_time(t);
    float n = gn_noise(cell, frac);
    _gn_export_set_time(0.0);
    return n;
}

vec3 gn_noise_colormap(vec3 p, float t) {
    return gn_colormap(gn_display_unit(gn_noise(p, t)));
}
