// Noise in time (spec version 4, "animation"): the phase term 2 pi nu_i t of each impulse,
// in cycles. Twin of designer/animation.py (time_phases, time_uniform); docs/ALGORITHM.md,
// "Animation". Compiled in only when GN_ANIMATED is defined (the renderer defines it when the
// term is not zero for every impulse, so t = 0 uses the still program, bit for bit).
//
// nu_i = v u_i, u_i = 2 U - 1, U = _gn_unit_float(_gn_pcg(h ^ GN_SPEED_SALT)), h the impulse's
// base state in its cell's stream (the state its first draw is read from): independent of
// every version-1 draw, which are pcg(LCG^k(h)).
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   uniform vec4 u_anim_time;        designer.animation.time_uniform (float32, from float64):
//                                    GN_ANIM_LOOP: (float32(v T), fmod(t, T) / T, 0, 0)
//                                    else (fract(s / 2^7), fract(s / 2^15), fract(s / 2^23),
//                                    fract(s)) with s = v t
//   GN_TIME_SOURCE                   the vec4 read (default u_anim_time; an exported shader
//                                    defines it to a global it sets from its time argument)
//   float _gn_time_phase(uint state) nu_i t mod 1 (cycles, in [0, 1)) of the impulse whose
//                                    base state is `state`; with GN_ANIM_LOOP nu_i = k_i / T
//                                    with k_i = floor(v T u_i + 0.5), phase fract(k_i tau)

#include "lib/prng.glsl"

#ifndef GN_TIME_SOURCE
uniform vec4 u_anim_time;
#define GN_TIME_SOURCE u_anim_time
#endif

const uint GN_SPEED_SALT = 0x68E31DA4u;

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

float _gn_time_phase(uint state) {
    uint draw = _gn_pcg(state ^ GN_SPEED_SALT);
#if defined GN_ANIM_LOOP
    precise float signed_speed = 2.0 * _gn_unit_float(draw) - 1.0;
    precise float cycles = floor(GN_TIME_SOURCE.x * signed_speed + 0.5);
    precise float turns = cycles * GN_TIME_SOURCE.y;
    return turns - floor(turns);
#else
    uint mantissa = draw >> 8u;
    precise float high = float(mantissa >> 16u) * GN_TIME_SOURCE.x;
    precise float middle = float((mantissa >> 8u) & 255u) * GN_TIME_SOURCE.y;
    precise float low = float(mantissa & 255u) * GN_TIME_SOURCE.z;
    precise float total = (high - floor(high)) + (middle - floor(middle)) + (low - floor(low));
    total = total - GN_TIME_SOURCE.w;
    return total - floor(total);
#endif
}
