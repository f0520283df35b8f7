// Exported animated surface noise: the time forms of export/noise_surface.glsl
// (designer.export). The drift moves x and y; z stays.
//
// Public (t: time, seconds; t = 0 is the still noise):
//   float gn_noise(vec3 p, vec3 normal, float t)
//   vec3  gn_noise_colormap(vec3 p, vec3 normal, float t)

#include "export/animated.glsl"

float gn_noise(vec3 p, vec3 normal, float t) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split_drifted(p, t, cell, frac);
    _gn_export_set_time(t);
    float n = gn_noise(cell, frac, normal);
    _gn_export_set_time(0.0);
    return n;
}

vec3 gn_noise_colormap(vec3 p, vec3 normal, float t) {
    return gn_colormap(gn_display_unit(gn_noise(p, normal, t)));
}
