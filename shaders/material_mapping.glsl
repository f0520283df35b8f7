// The material preview's mapping of a mesh point onto the noise (shared by material.glsl and
// material_displaced.glsl): the object-space point (solid, surface) or the texture coordinate
// (uv) as the (cell, frac) of the noise point, and the display unit of a value.
//
//   MAPPING_UV       c_xy + (uv - 0.5) * uv_scale * k * e; with GN_PERIODIC the baked texture
//                    set's mapping (x0, y0) + uv * uv_scale * P (periodic cells, wrapped for
//                    the hash by _gn_periodic_cells)
//   MAPPING_SURFACE, MAPPING_SOLID   c + k x
// (designer.material.preview.shader_cells gives the uniforms.) The centre is passed split into
// (cell, frac) and the offset is added in cell units, so only the small offset is float32.

#include "lib/gabor.glsl"
#include "lib/surface.glsl"

uniform ivec3 u_center_cell;     // cell of the noise point c of the object's centre
uniform vec3 u_center_frac;      // its frac (cell units); 2D mapping: .xy only
uniform float u_object_to_cells; // k / s: cells per object unit (surface, solid)
uniform vec2 u_uv_to_cells;      // uv_scale * k * e / s: cells per UV unit (uv; periodic:
                                 // uv_scale * (k_x, k_y) periodic cells per UV unit)

// The point's (cell, frac), as designer.params.split_coordinates makes them (in float32 here).
#if defined MAPPING_UV
void mapped_cell(vec3 point, vec2 uv, out ivec2 cell, out vec2 frac) {
#if defined GN_PERIODIC
    vec2 q = u_center_frac.xy + uv * u_uv_to_cells;  // uv (0, 0) at (x0, y0)
#else
    vec2 q = u_center_frac.xy + (uv - 0.5) * u_uv_to_cells;
#endif
    vec2 base = floor(q);
    frac = q - base;
    cell = u_center_cell.xy + ivec2(base);
    bvec2 wrapped = greaterThanEqual(frac, vec2(1.0));
    cell += ivec2(wrapped);
    frac = mix(frac, vec2(0.0), wrapped);
#if defined GN_PERIODIC
    cell = _gn_periodic_cells(cell);  // any uv: cells >= 0 for the hash, hashed as cell mod k
#endif
}
#else
void mapped_cell(vec3 point, vec2 uv, out ivec3 cell, out vec3 frac) {
    vec3 q = u_center_frac + point * u_object_to_cells;
    vec3 base = floor(q);
    frac = q - base;
    cell = u_center_cell + ivec3(base);
    bvec3 wrapped = greaterThanEqual(frac, vec3(1.0));
    cell += ivec3(wrapped);
    frac = mix(frac, vec3(0.0), wrapped);
}
#endif

// t = clamp(0.5 + n / 6, 0, 1): the unit that drives albedo, roughness, metalness and bumps.
float unit_of(float n) {
    return clamp(0.5 + n / 6.0, 0.0, 1.0);
}
