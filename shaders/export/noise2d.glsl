// Exported 2D noise: the public functions of an exported shader (designer.export), on top of the
// library. Every uniform declared here and in the library becomes a baked constant when the
// file is exported (u_name -> GN_NAME; block members keep their names).
//
// Public:
//   const float GN_CELL_SIZE                   cell side s, noise units
//   float gn_noise(vec2 p)                     normalised noise n at p (noise units)
//   float gn_noise(ivec2 cell, vec2 frac)      n at the point (cell + frac) * GN_CELL_SIZE,
//                                              frac in [0, 1): exact at any distance;
//                                              periodic (GN_PERIODIC): the point
//                                              (cell + frac) * GN_PERIODIC_CELL_SIZE, any
//                                              int32 cell (taken modulo GN_PERIOD_CELLS)
//   vec3  gn_noise_colormap(vec2 p)            the spec's colour of n (sRGB-encoded, [0, 1])
//   vec3  gn_noise_colormap(ivec2 cell, vec2 frac)
//   float gn_noise_plane(ivec2 cell, vec2 frac)   n on the view plane (here: gn_noise)

#include "lib/gabor.glsl"
#include "export/colormap.glsl"
#include "export/split.glsl"

uniform float u_cell_size;

float gn_noise(ivec2 cell, vec2 frac) {
#if defined GN_PERIODIC
    cell = _gn_periodic_cells(cell);
#endif
    return GN_VALUE(_gn_gabor2d_cell(cell, frac));
}

float gn_noise(vec2 p) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split(vec3(p, 0.0), cell, frac);
    return gn_noise(cell.xy, frac.xy);
}

vec3 gn_noise_colormap(ivec2 cell, vec2 frac) {
    return gn_colormap(gn_display_unit(gn_noise(cell, frac)));
}

vec3 gn_noise_colormap(vec2 p) {
    return gn_colormap(gn_display_unit(gn_noise(p)));
}

float gn_noise_plane(ivec2 cell, vec2 frac) {
    return gn_noise(cell, frac);
}
