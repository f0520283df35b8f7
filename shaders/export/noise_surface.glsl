// Exported surface noise (Lagae et al. 2009, section 5): the public functions of an exported
// shader (designer.export), on top of the library. Every uniform declared here and in the
// library becomes a baked constant when the file is exported (u_name -> GN_NAME; block
// members keep their names).
//
// Public:
//   const float GN_CELL_SIZE                   cell side s, noise units
//   float gn_noise(vec3 p, vec3 normal)        normalised noise n at p (noise units) on a
//                                              surface with that normal (any length > 0)
//   float gn_noise(ivec3 cell, vec3 frac, vec3 normal)
//                                              n at the point (cell + frac) * GN_CELL_SIZE,
//                                              frac in [0, 1): exact at any distance;
//                                              periodic (GN_PERIODIC): x and y of the point
//                                              in units of GN_PERIODIC_CELL_SIZE, any int32
//                                              cell.xy (taken modulo GN_PERIOD_CELLS)
//   vec3  gn_noise_colormap(vec3 p, vec3 normal)    the spec's colour of n (sRGB, [0, 1])
//   vec3  gn_noise_colormap(ivec3 cell, vec3 frac, vec3 normal)
//   float gn_noise_plane(ivec2 cell, vec2 frac)   n on the view plane z = view.z, normal +z

#include "lib/surface.glsl"
#include "export/colormap.glsl"
#include "export/split.glsl"

uniform float u_cell_size;
uniform int u_view_depth_cell;
uniform float u_view_depth_frac;

float gn_noise(ivec3 cell, vec3 frac, vec3 normal) {
#if defined GN_PERIODIC
    cell.xy = _gn_periodic_cells(cell.xy);
#endif
    return GN_VALUE(_gn_surface3d_cell(cell, frac, normalize(normal)));
}

float gn_noise(vec3 p, vec3 normal) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split(p, cell, frac);
    return gn_noise(cell, frac, normal);
}

vec3 gn_noise_colormap(ivec3 cell, vec3 frac, vec3 normal) {
    return gn_colormap(gn_display_unit(gn_noise(cell, frac, normal)));
}

vec3 gn_noise_colormap(vec3 p, vec3 normal) {
    return gn_colormap(gn_display_unit(gn_noise(p, normal)));
}

float gn_noise_plane(ivec2 cell, vec2 frac) {
    return gn_noise(ivec3(cell, u_view_depth_cell), vec3(frac, u_view_depth_frac),
                    vec3(0.0, 0.0, 1.0));
}
