// Display mapping of normalised noise (contract: Images) and gradient colormaps, the twin of
// designer/colormap.py, with the stops in a texture; the rule itself is lib/colormap_lookup.glsl.
//
// Public:
//   uniform sampler2D u_colormap;        RGBA32F, S x 1: texel i = (r, g, b, position) of
//                                        stop i, positions non-decreasing
//   uniform int u_colormap_size;         S >= 1
//   float gn_display_unit(float n)       clamp(0.5 + n / 6, 0, 1); NaN -> 0
//   vec3  gn_colormap(float u)           colour at u (see lib/colormap_lookup.glsl)

#include "lib/colormap_lookup.glsl"

#ifndef GN_BINDING_COLORMAP
#define GN_BINDING_COLORMAP 5
#endif

layout(binding = GN_BINDING_COLORMAP) uniform sampler2D u_colormap;

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

vec4 _gn_colormap_stop(int index) {
    return texelFetch(u_colormap, ivec2(index, 0), 0);
}
