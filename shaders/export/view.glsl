// The view of the ShaderToy and WebGL targets of an exported shader (designer.export): the
// spec's view plane, positions kept relative to the view centre, whose cell and fraction are
// split in double precision outside the shader (baked by designer.params.split_coordinates for
// ShaderToy, by the page's script for WebGL), so a view far from the origin is as exact as one
// near it.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   uniform ivec2 u_view_center_cell;   cell of the view centre
//   uniform vec2  u_view_center_frac;   its fraction in [0, 1) (cell units)
//   vec3 _gn_view_color(vec2 offset, float t)
//                                       the spec's colour at `offset` cell units from the centre
//                                       at time t, seconds (an animated spec, GN_EXPORT_TIMED:
//                                       export/animated.glsl; a still one ignores t)
//
// Needs gn_noise_plane (export/noise*.glsl) and gn_colormap (export/colormap.glsl).

uniform ivec2 u_view_center_cell;
uniform vec2 u_view_center_frac;

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

vec3 _gn_view_color(vec2 offset, float t) {
    vec2 local = u_view_center_frac + offset;
    vec2 whole = floor(local);
    vec2 frac = local - whole;
    bvec2 wrapped = greaterThanEqual(frac, vec2(1.0));  // a tiny negative local rounds to 1.0
    whole += vec2(wrapped);
    frac = mix(frac, vec2(0.0), wrapped);
#if defined GN_EXPORT_TIMED
    float n = gn_noise_plane(u_view_center_cell + ivec2(whole), frac, t);
#else
    float n = gn_noise_plane(u_view_center_cell + ivec2(whole), frac);
#endif
    return gn_colormap(gn_display_unit(n));
}
