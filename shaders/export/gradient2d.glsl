// Exported 2D noise's gradient: included after export/noise2d.glsl (and its time forms)
// by export_shader(spec, "glsl", gradient=True), whose program defines GN_GRADIENT: the library
// then sums vec4 (n, dn/dd) per kernel (lib/kernel.glsl, GN_TERM_AT), the analytic gradient of
// designer.evaluate(..., gradient=True); the offsets d are in nominal cells, hence / GN_CELL_SIZE.
//
// Public (per noise unit; the same arguments as gn_noise):
//   vec3 gn_noise_gradient(vec2 p), (ivec2 cell, vec2 frac)  (n, dn/dx, dn/dy)
//   vec3 gn_noise_gradient(vec2 p, float t), (ivec2 cell, vec2 frac, float t)   (animated specs)

vec3 gn_noise_gradient(ivec2 cell, vec2 frac) {
#if defined GN_PERIODIC
    cell = _gn_periodic_cells(cell);
#endif
    vec4 sum = _gn_gabor2d_cell(cell, frac);
    return vec3(sum.x, sum.yz / u_cell_size);
}

vec3 gn_noise_gradient(vec2 p) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split(vec3(p, 0.0), cell, frac);
    return gn_noise_gradient(cell.xy, frac.xy);
}

#if defined GN_EXPORT_TIMED
vec3 gn_noise_gradient(ivec2 cell, vec2 frac, float t) {
    _gn_export_drift(cell, frac, t);
    _gn_export_set_time(t);
    vec3 n = gn_noise_gradient(cell, frac);
    _gn_export_set_time(0.0);
    return n;
}

vec3 gn_noise_gradient(vec2 p, float t) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split_drifted(vec3(p, 0.0), t, cell, frac);
    _gn_export_set_time(t);
    vec3 n = gn_noise_gradient(cell.xy, frac.xy);
    _gn_export_set_time(0.0);
    return n;
}
#endif
