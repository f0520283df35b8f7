// The per-cell random stream: draw k of a cell is pcg(LCG^k(h)), h = the cell seed.
// Twin of designer/prng.py (lcg_jump, to_unit_float); docs/ALGORITHM.md.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   uint  _gn_stream_next(inout uint state)       next 32-bit draw; advances the state
//   float _gn_stream_float(inout uint state)      next draw as a float in [0, 1)
//   float _gn_unit_float(uint u)                  float(u >> 8) * 2^-24 (exact in float32)
//   void  _gn_stream_jump(inout uint state, uint multiplier, uint increment)
//                                                 skip m draws: state = A_m * state + C_m,
//                                                 with (A_m, C_m) = GN_JUMP<m>_MUL / _ADD
//                                                 (designer.prng.lcg_jump_constants(m))
//   float _gn_stream_float_at(uint state, uint multiplier, uint increment)
//                                                 the m-th next draw as a float, without
//                                                 advancing: independent of the draws before
//                                                 it, so several draws of an impulse do not
//                                                 wait on each other (a serial LCG chain is
//                                                 latency-bound on CPUs and GPUs alike)

#include "lib/hash.glsl"

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

// pcg(state) starts with the same LCG step that advances the stream, so one step serves both.
uint _gn_stream_next(inout uint state) {
    state = state * GN_LCG_MUL + GN_LCG_ADD;
    return _gn_pcg_output(state);
}

float _gn_unit_float(uint u) {
    return float(u >> 8u) * (1.0 / 16777216.0);
}

float _gn_stream_float(inout uint state) {
    return _gn_unit_float(_gn_stream_next(state));
}

void _gn_stream_jump(inout uint state, uint multiplier, uint increment) {
    state = state * multiplier + increment;
}

float _gn_stream_float_at(uint state, uint multiplier, uint increment) {
    return _gn_unit_float(_gn_pcg_output(state * multiplier + increment));
}
