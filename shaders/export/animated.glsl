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
//                                         (cell, frac) of the plane moved by -drift t, the
//                                         shift D t (D = drift / side) in cells split exactly:
//                                         t as whole seconds 4096 a + b and a fraction f, D
//                                         as pieces hi + mid + lo of 12, 12 and the rest
//                                         significant bits; each product hi b, hi a, mid b,
//                                         mid a is exact in float32 (24 bits, with or without
//                                         `precise`) and gives its whole cells to the cell,
//                                         only lo (4096 a + b) + D f and the fractions of the
//                                         products (a few cells) are rounded: exact to ~1e-7
//                                         cells for |t| < 2^24 s and |D t| < 2^24 cells
//   void  _gn_export_split_drifted(vec3 p, float t, out ivec3 cell, out vec3 frac)
//                                         the point form's split of p (_gn_export_split),
//                                         then x and y moved by -drift t (_gn_export_drift):
//                                         the point form keeps the precision of p at any t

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
    precise float elapsed = _gn_export_elapsed(t);
    precise float seconds = floor(elapsed);
    precise float fraction = elapsed - seconds;
    precise float blocks = floor(seconds * (1.0 / 4096.0));
    precise float rest = seconds - blocks * 4096.0;  // seconds = 4096 blocks + rest
    // exact products (12-bit pieces times whole numbers below 2^12, times 4096)
    precise vec2 high_rest = u_drift_cells_hi * rest;
    precise vec2 high_blocks = u_drift_cells_hi * blocks * 4096.0;
    precise vec2 middle_rest = u_drift_cells_mid * rest;
    precise vec2 middle_blocks = u_drift_cells_mid * blocks * 4096.0;
    precise vec2 shift_whole = floor(high_rest) + floor(high_blocks) + floor(middle_rest)
        + floor(middle_blocks);
    precise vec2 shift_part = (high_rest - floor(high_rest)) + (high_blocks - floor(high_blocks))
        + (middle_rest - floor(middle_rest)) + (middle_blocks - floor(middle_blocks))
        + u_drift_cells_lo * seconds + u_drift_cells * fraction;
    vec2 moved = frac - shift_part;
    vec2 whole = floor(moved);
    frac = moved - whole;
    bvec2 wrapped = greaterThanEqual(frac, vec2(1.0));  // a tiny negative rounds to 1.0
    whole += vec2(wrapped);
    frac = mix(frac, vec2(0.0), wrapped);
    cell += ivec2(whole) - ivec2(shift_whole);
}

void _gn_export_split_drifted(vec3 p, float t, out ivec3 cell, out vec3 frac) {
    _gn_export_split(p, cell, frac);
    ivec2 moved_cell = cell.xy;
    vec2 moved_frac = frac.xy;
    _gn_export_drift(moved_cell, moved_frac, t);
    cell.xy = moved_cell;
    frac.xy = moved_frac;
}
