// The per-cell random stream: draw k of a cell is pcg(LCG^k(h)), h = the cell seed.
// Twin of designer/prng.py (lcg_jump, to_unit_float); docs/ALGORITHM.md.
//
// Public:
//   uint  gn_stream_next(inout uint state)        next 32-bit draw; advances the state
//   float gn_stream_float(inout uint state)       next draw as a float in [0, 1)
//   float gn_unit_float(uint u)                   float(u >> 8) * 2^-24 (exact in float32)
//   void  gn_stream_jump(inout uint state, uint multiplier, uint increment)
//                                                 skip m draws: state = A_m * state + C_m,
//                                                 with (A_m, C_m) = GN_JUMP<m>_MUL / _ADD
//                                                 (designer.prng.lcg_jump_constants(m))
//   float gn_stream_float_at(uint state, uint multiplier, uint increment)
//                                                 the m-th next draw as a float, without
//                                                 advancing: independent of the draws before
//                                                 it, so several draws of an impulse do not
//                                                 wait on each other (a serial LCG chain is
//                                                 latency-bound on CPUs and GPUs alike)

#include "lib/hash.glsl"

// pcg(state) starts with the same LCG step that advances the stream, so one step serves both.
uint gn_stream_next(inout uint state) {
    state = state * GN_LCG_MUL + GN_LCG_ADD;
    return gn_pcg_output(state);
}

float gn_unit_float(uint u) {
    return float(u >> 8u) * (1.0 / 16777216.0);
}

float gn_stream_float(inout uint state) {
    return gn_unit_float(gn_stream_next(state));
}

void gn_stream_jump(inout uint state, uint multiplier, uint increment) {
    state = state * multiplier + increment;
}

float gn_stream_float_at(uint state, uint multiplier, uint increment) {
    return gn_unit_float(gn_pcg_output(state * multiplier + increment));
}
