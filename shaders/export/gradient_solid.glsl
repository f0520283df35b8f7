// Exported solid noise's gradient: included after export/noise_solid.glsl (and its time forms)
// by export_shader(spec, "glsl", gradient=True), whose program defines GN_GRADIENT: the library
// then sums vec4 (n, dn/dd) per kernel (lib/kernel.glsl, GN_TERM_AT), the analytic gradient of
// designer.evaluate(..., gradient=True); the offsets d are in nominal cells, hence / GN_CELL_SIZE.
//
// Public (per noise unit; the same arguments as gn_noise):
//   vec4 gn_noise_gradient(vec3 p), (ivec3 cell, vec3 frac)  (n, dn/dx, dn/dy, dn/dz)
//   vec4 gn_noise_gradient(vec3 p, float t)   (animated specs)

vec4 gn_noise_gradient(ivec3 cell, vec3 frac) {
#if defined GN_PERIODIC
    cell.xy = _gn_periodic_cells(cell.xy);
#endif
    vec4 sum = _gn_gabor3d_cell(cell, frac);
    return vec4(sum.x, sum.yzw / u_cell_size);
}

vec4 gn_noise_gradient(vec3 p) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split(p, cell, frac);
    return gn_noise_gradient(cell, frac);
}

#if defined GN_EXPORT_TIMED
vec4 gn_noise_gradient(vec3 p, float t) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split_drifted(p, t, cell, frac);
    _gn_export_set_time(t);
    vec4 n = gn_noise_gradient(cell, frac);
    _gn_export_set_time(0.0);
    return n;
}
#endif
