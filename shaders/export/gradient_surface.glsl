// Exported surface noise's gradient: included after export/noise_surface.glsl (and its time forms)
// by export_shader(spec, "glsl", gradient=True), whose program defines GN_GRADIENT: the library
// then sums vec4 (n, dn/dd) per kernel (lib/kernel.glsl, GN_TERM_AT), the analytic gradient of
// designer.evaluate(..., gradient=True); the offsets d are in nominal cells, hence / GN_CELL_SIZE.
//
// Public (per noise unit; the same arguments as gn_noise):
//   vec4 gn_noise_gradient(vec3 p, vec3 normal), (ivec3 cell, vec3 frac, vec3 normal)
//   vec4 gn_noise_gradient(vec3 p, vec3 normal, float t)   (animated specs)

vec4 gn_noise_gradient(ivec3 cell, vec3 frac, vec3 normal) {
#if defined GN_PERIODIC
    cell.xy = _gn_periodic_cells(cell.xy);
#endif
    vec4 sum = _gn_surface3d_cell(cell, frac, normalize(normal));
    return vec4(sum.x, sum.yzw / u_cell_size);
}

vec4 gn_noise_gradient(vec3 p, vec3 normal) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split(p, cell, frac);
    return gn_noise_gradient(cell, frac, normal);
}

#if defined GN_EXPORT_TIMED
vec4 gn_noise_gradient(vec3 p, vec3 normal, float t) {
    ivec3 cell;
    vec3 frac;
    _gn_export_split_drifted(p, t, cell, frac);
    _gn_export_set_time(t);
    vec4 n = gn_noise_gradient(cell, frac, normal);
    _gn_export_set_time(0.0);
    return n;
}
#endif
