// Exported animation, the time forms every dimension shares (designer.export; after
// export/noise*.glsl and export/animation.glsl).
//
// Public:
//   float gn_noise_plane(ivec2 cell, vec2 frac, float t)   n on the view plane at time t
//                                                          (seconds): the still noise at
//                                                          the point moved by -drift t, with
//                                                          each kernel's phase term
//
// Interface (library-internal: _gn_*):
//   float _gn_export_elapsed(float t)     the time the drift moves by: t, or with a loop
//                                         t mod T (a periodic view's drift is rounded to a
//                                         whole number of periods per loop: the same noise)
//   void  _gn_export_drift(inout ivec2 cell, inout vec2 frac, float t)
//                                         (cell, frac) of the plane moved by -drift t

void _gn_export_drift(inout ivec2 cell, inout vec2 frac, float t);  // below

float gn_noise_plane(ivec2 cell, vec2 frac, float t) {
    _gn_export_drift(cell, frac, t);
    _gn_export_set_time(t);
    float n = gn_noise_plane(cell, frac);
    _gn_export_set_time(0.0);
    return n;
}

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

float _gn_export_elapsed(float t) {
#if defined GN_ANIM_LOOP_DRIFT
    return t - u_loop * floor(t / u_loop);
#else
    return t;
#endif
}

void _gn_export_drift(inout ivec2 cell, inout vec2 frac, float t) {
#if defined GN_PERIODIC
    vec2 side = u_periodic_cell_size;
#else
    vec2 side = vec2(u_cell_size);
#endif
    vec2 moved = frac - u_drift * _gn_export_elapsed(t) / side;
    vec2 whole = floor(moved);
    frac = moved - whole;
    bvec2 wrapped = greaterThanEqual(frac, vec2(1.0));  // a tiny negative rounds to 1.0
    whole += vec2(wrapped);
    frac = mix(frac, vec2(0.0), wrapped);
    cell += ivec2(whole);
}
