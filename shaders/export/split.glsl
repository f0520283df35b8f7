// Cells of an exported shader (designer.export): the split of a noise-unit point into
// (cell, frac) and, for periodic noise (GN_PERIODIC; docs/ALGORITHM.md, "Periodic noise"), the
// wrap of any cell to the non-negative cells the hash needs. Shared by export/noise*.glsl.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   void  _gn_export_split(vec3 p, out ivec3 cell, out vec3 frac)
//       the point form's float32 split: non-periodic, _gn_split (cell side GN_CELL_SIZE);
//       periodic, x and y are first reduced modulo the period, m = mod(p.xy, GN_PERIOD) in
//       float32, then split with the periodic cell side GN_PERIODIC_CELL_SIZE = P / k
//       (designer.params.split_periodic in float32), z with GN_CELL_SIZE; frac in [0, 1)
//   GN_PERIODIC only:
//   uniform vec2 u_period;                    P = (P_x, P_y), noise units (view.window's size)
//   uniform vec2 u_periodic_cell_size;        P / k, noise units: the periodic cell sides
//   uniform vec2 u_inv_periodic_cell_size;    k / P, per noise unit
//   (_gn_periodic_cells, which wraps any int32 cell for the hash, is in lib/hash.glsl)

#if defined GN_PERIODIC
uniform vec2 u_period;
uniform vec2 u_periodic_cell_size;
uniform vec2 u_inv_periodic_cell_size;

#endif

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

void _gn_export_split(vec3 p, out ivec3 cell, out vec3 frac) {
#if defined GN_PERIODIC
    // m in [0, P] up to rounding (a tiny negative m or m == P is a neighbour of the edge
    // cell, which _gn_periodic_cells wraps); from here on the precision depends on P alone
    vec2 reduced = mod(p.xy, u_period);
    vec3 scaled = vec3(reduced * u_inv_periodic_cell_size, p.z * u_inv_cell_size);
    vec3 base = floor(scaled);
    frac = scaled - base;
    cell = ivec3(base);
    bvec3 wrapped = greaterThanEqual(frac, vec3(1.0));
    cell += ivec3(wrapped);
    frac = mix(frac, vec3(0.0), wrapped);
#else
    _gn_split(p, cell, frac);
#endif
}
