// Exported colormap: the stops of the spec's colormap as a baked array (u_colormap_stops ->
// GN_COLORMAP_STOPS), read by the library's lookup rule.
//
// Public:
//   const vec4 GN_COLORMAP_STOPS[]    (r, g, b, position) of each stop
//   float gn_display_unit(float n)    clamp(0.5 + n / 6, 0, 1)
//   vec3  gn_colormap(float u)        colour at u in [0, 1]

#include "lib/colormap_lookup.glsl"

uniform vec4 u_colormap_stops[1];

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

vec4 _gn_colormap_stop(int index) {
    return u_colormap_stops[index];
}
