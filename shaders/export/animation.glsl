// Exported animation (spec version 4, "animation"; designer.export): the time argument of the
// public functions. Included before the library by animated exports only. The library's phase
// term (lib/animation.glsl) reads _gn_anim_time, which the timed functions set from their
// time argument and reset to 0 (the still noise) before they return.
//
// Public:
//   const float GN_PHASE_SPEED      v, cycles per second (the largest phase speed of an impulse)
//   const vec2  GN_DRIFT            drift, noise units per second
//   const float GN_LOOP             loop length T, seconds (1 without a loop: unused then)
//   const float GN_LOOP_CYCLES      float32(v T): the rounded speeds are k / T, |k| <= it
//   const vec2  GN_DRIFT_CELLS      D = drift / side, cells per second (float32; x, y)
//   const vec2  GN_DRIFT_CELLS_HI, GN_DRIFT_CELLS_MID, GN_DRIFT_CELLS_LO
//                                   D in pieces: 12 and 12 significant bits and the rest
//                                   (designer.export.uniforms.drift_cell_pieces, from float64)
//
// Precision: the time is a float, so the phase term nu_i t is exact to about |nu_i t| * 6e-8
// cycles (1e-3 of a cycle at |v t| ~ 1.6e4); with a loop, t is first reduced to fract(t / T),
// so every frame of a loop is as exact as the first. The drift's shift D t is exact to ~1e-7
// cells at any frame (|t| < 2^24 s, |D t| < 2^24 cells): export/animated.glsl takes its whole
// cells out of exact float32 products before anything is rounded.

uniform float u_phase_speed;
uniform vec2 u_drift;
uniform vec2 u_drift_cells;
uniform vec2 u_drift_cells_hi;
uniform vec2 u_drift_cells_mid;
uniform vec2 u_drift_cells_lo;
uniform float u_loop;
uniform float u_loop_cycles;

vec4 _gn_anim_time = vec4(0.0);
#define GN_TIME_SOURCE _gn_anim_time

#include "lib/animation.glsl"

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

// _gn_anim_time of the frame t (designer.animation.time_uniform, in float32).
void _gn_export_set_time(float t) {
#if defined GN_ANIM_LOOP
    float turns = t / u_loop;
    _gn_anim_time = vec4(u_loop_cycles, turns - floor(turns), 0.0, 0.0);
#else
    float s = u_phase_speed * t;
    _gn_anim_time = vec4(fract(s * (1.0 / 128.0)), fract(s * (1.0 / 32768.0)),
                         fract(s * (1.0 / 8388608.0)), fract(s));
#endif
}
