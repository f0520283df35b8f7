// The truncated Gabor kernel in cell units (docs/ALGORITHM.md, "Derived constants" and
// "Truncation test"). A point at offset d (cell units) from an impulse of weight w and
// frequency vector f (cycles per cell) receives w * exp(-q |d|^2) * cos(2 pi <f, d>) when the
// float32 d2 = dx*dx + dy*dy [+ dz*dz] (computed `precise`, left to right) is < R^2.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   uniform float u_envelope_rate;          q = -ln(t) / R^2 (d2 in cell units)
//   const   float GN_RADIUS2;               R^2 = CELLS_PER_RADIUS^2 (exactly 4.0)
//   const   float GN_CULL_MARGIN2;          slack added to R^2 when culling whole cells/bins
//   bool  _gn_kernel_inside(float d2)       the truncation test, d2 < R^2
//   float _gn_kernel(float d2, float phase) exp(-q d2) * cos(2 pi phase), phase = <f, d> (cycles)
//   vec2  _gn_kernel_complex(float d2, float phase)
//                                           exp(-q d2) * exp(i 2 pi phase) as (re, im): the
//                                           complex kernel of phasor outputs (re = _gn_kernel)
//   GN_SUM_T, GN_TERM(d2, phase), GN_WAVE(phase)
//                                           the sum's type and one kernel term: float,
//                                           _gn_kernel and _gn_cos_cycles; with GN_COMPLEX
//                                           defined (phasor outputs, phase and intensity
//                                           channels) vec2 (Re Z, Im Z), _gn_kernel_complex
//                                           and _gn_cis_cycles
//   GN_TERM_AT(d2, phase, half_slope, wave), GN_VALUE(sum), GN_HALF_SLOPE(d)
//                                           GN_TERM that also knows the offset and frequency;
//                                           with GN_GRADIENT defined GN_SUM_T is vec4 (value,
//                                           gradient with respect to d, cell units) and
//                                           GN_VALUE(sum) its value (sum.x); else GN_TERM
//   float _gn_axis_gap(float frac, int offset)
//                                           distance along one axis from frac in [0, 1) to the
//                                           cell [offset, offset + 1), cell units (>= 0)
//   GN_PERIODIC only:
//   uniform vec2 u_cell_scale;              periodic cell sides in units of the nominal side
//                                           (>= 1): cell-unit offsets are multiplied by it
//                                           (float32, `precise`) before the truncation test,
//                                           so d2 stays in nominal cell units; the culling
//                                           below stays conservative since the scale is >= 1
//   ivec2 _gn_cell_range(float frac, float reach2)
//                                           (lo, hi) of the cell offsets in [-R, R] along an
//                                           axis whose gap is below sqrt(reach2) (+ margin);
//                                           lo > hi when none
//   GN_ANTIALIAS only (designer.params.PixelFilter; docs/ALGORITHM.md, "Anti-aliasing"):
//   uniform vec2  u_filter_shrink;          m = 1 / (1 + 2 q sigma^2) along x and y (float32,
//                                           the CPU's bits): the filtered kernel's envelope
//                                           rate and frequency are multiplied by it, and its
//                                           truncation test is m_x dx^2 + m_y dy^2 [+ dz^2]
//                                           < R^2 (computed `precise`, left to right)
//   uniform ivec2 u_filter_reach;           cell offsets visited along x and y
//   uniform vec2  u_filter_damping;         pi^2 (1 - m) / q along x and y
//   uniform float u_filter_gain;            sqrt(m_x m_y)
//   float _gn_filter_amplitude(vec2 f)      sqrt(m_x m_y) exp(-pi^2 sum (1 - m) f^2 / q) of a
//                                           kernel of frequency f (x, y; cycles per cell)
//   ivec2 _gn_cell_range_to(float frac, float reach2, int limit)
//                                           _gn_cell_range with the offsets in [-limit, limit]

#include "lib/trig.glsl"

uniform float u_envelope_rate;
#if defined GN_PERIODIC
uniform vec2 u_cell_scale;
#endif
#if defined GN_ANTIALIAS
uniform vec2 u_filter_shrink;
uniform ivec2 u_filter_reach;
uniform vec2 u_filter_damping;
uniform float u_filter_gain;
#endif

const int GN_R = GN_CELLS_PER_RADIUS;
const float GN_RADIUS2 = float(GN_CELLS_PER_RADIUS * GN_CELLS_PER_RADIUS);
const float GN_TWO_PI = 6.283185307179586;
const float GN_LOG2E = 1.4426950408889634;
// Culling of whole cells is conservative: a cell is skipped only when its box is farther than
// sqrt(R^2 + GN_CULL_MARGIN2) + GN_CULL_MARGIN from the point, far beyond float32 rounding of
// the exact test (~1e-6), so no impulse with d2 < R^2 is ever skipped.
const float GN_CULL_MARGIN2 = 1.0e-2;
const float GN_CULL_MARGIN = 1.0e-3;

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

bool _gn_kernel_inside(float d2) {
    return d2 < GN_RADIUS2;
}

float _gn_kernel(float d2, float phase) {
    return exp2((-GN_LOG2E * u_envelope_rate) * d2) * _gn_cos_cycles(phase);
}

vec2 _gn_kernel_complex(float d2, float phase) {
    return exp2((-GN_LOG2E * u_envelope_rate) * d2) * _gn_cis_cycles(phase);
}

#if defined GN_GRADIENT
// The value and its gradient with respect to the offset d (nominal cell units) in one sum
// (designer.reference.evaluate_points(..., gradient=True)): vec4 (n, dn/dd), z 0 in 2D.
// `half_slope` is half the gradient of d2 with respect to d (d, or m * d anti-aliased) and
// `wave` the kernel's frequency vector (cycles per cell, filtered), both vec3.
#if defined GN_COMPLEX
#error "gradient programs have no phasor outputs (the CPU reference's gradient covers them)"
#endif
vec4 _gn_kernel_gradient(float d2, float phase, vec3 half_slope, vec3 wave) {
    float envelope = exp2((-GN_LOG2E * u_envelope_rate) * d2);
    vec2 cis = _gn_cis_cycles(phase);
    return envelope * vec4(cis.x, (-2.0 * u_envelope_rate * cis.x) * half_slope
                                  - (GN_TWO_PI * cis.y) * wave);
}
#define GN_SUM_T vec4
#define GN_TERM_AT(d2, phase, half_slope, wave) _gn_kernel_gradient(d2, phase, half_slope, wave)
#define GN_VALUE(sum) ((sum).x)
#else
#if defined GN_COMPLEX
#define GN_SUM_T vec2
#define GN_TERM(d2, phase) _gn_kernel_complex(d2, phase)
#define GN_WAVE(phase) _gn_cis_cycles(phase)
#else
#define GN_SUM_T float
#define GN_TERM(d2, phase) _gn_kernel(d2, phase)
#define GN_WAVE(phase) _gn_cos_cycles(phase)
#endif
#define GN_TERM_AT(d2, phase, half_slope, wave) GN_TERM(d2, phase)
#define GN_VALUE(sum) (sum)
#endif
// GN_HALF_SLOPE(d): half the gradient of the truncation test's d2 with respect to d (vec3)
#if defined GN_ANTIALIAS
#define GN_HALF_SLOPE(d) ((d) * vec3(u_filter_shrink, 1.0))
#else
#define GN_HALF_SLOPE(d) (d)
#endif

float _gn_axis_gap(float frac, int offset) {
    return max(max(float(offset) - frac, frac - float(offset + 1)), 0.0);
}

ivec2 _gn_cell_range(float frac, float reach2) {
    if (reach2 < 0.0) {
        return ivec2(1, 0);
    }
    float reach = sqrt(reach2) + GN_CULL_MARGIN;
    return ivec2(max(-GN_R, int(floor(frac - 1.0 - reach)) + 1),
                 min(GN_R, int(ceil(frac + reach)) - 1));
}

#if defined GN_ANTIALIAS
float _gn_filter_amplitude(vec2 f) {
    return u_filter_gain * exp(-dot(u_filter_damping, f * f));
}

ivec2 _gn_cell_range_to(float frac, float reach2, int limit) {
    if (reach2 < 0.0) {
        return ivec2(1, 0);
    }
    float reach = sqrt(reach2) + GN_CULL_MARGIN;
    return ivec2(max(-limit, int(floor(frac - 1.0 - reach)) + 1),
                 min(limit, int(ceil(frac + reach)) - 1));
}
#endif
