// Phasor outputs (Tricard et al. 2019, "Procedural Phasor Noise"): the output channels of the
// normalised complex sum z = Z / sigma = (Re Z, Im Z) / sigma, the float32 twin of
// designer/phasor.py (which documents the formulas). The noise programs include this file when
// GN_COMPLEX is defined, and then write _gn_phasor_channels into an RGBA32F target.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   GN_PROFILE (define, default 0)   0: mode "gabor", the value is Re z = n; 1, 2, 3, 4: the
//                                    phasor profiles sine, square, triangle, sawtooth
//                                    (designer.phasor.PROFILES, designer.phasor.profile_index)
//   float _gn_phasor_angle(vec2 z)   arg z = atan2(Im z, Re z) in [-pi, pi]; 0 for z = 0
//   float _gn_phasor_value(vec2 z)   the value: Re z, or the profile of arg z in [-1, 1]
//   vec4  _gn_phasor_channels(vec2 z) (value, phase, intensity, 0) with phase =
//                                    arg z / (2 pi) + 0.5 in [0, 1] and intensity = |z|

#ifndef GN_PROFILE
#define GN_PROFILE 0
#endif

const float GN_PI = 3.141592653589793;

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

float _gn_phasor_angle(vec2 z) {
    // GLSL's atan(y, x) is undefined at (0, 0)
    return (z.x == 0.0 && z.y == 0.0) ? 0.0 : atan(z.y, z.x);
}

float _gn_phasor_value(vec2 z) {
#if GN_PROFILE == 0
    return z.x;
#elif GN_PROFILE == 1
    // sin(arg z) = Im z / |z|
    float modulus = length(z);
    return modulus > 0.0 ? clamp(z.y / modulus, -1.0, 1.0) : 0.0;
#elif GN_PROFILE == 2
    // +1 where Im z >= 0 (arg z in [0, pi]), else -1
    return z.y >= 0.0 ? 1.0 : -1.0;
#elif GN_PROFILE == 3
    // (2 / pi) asin(sin(arg z)) = (2 / pi) atan2(Im z, |Re z|)
    float angle = (z.x == 0.0 && z.y == 0.0) ? 0.0 : atan(z.y, abs(z.x));
    return clamp(angle * (2.0 / GN_PI), -1.0, 1.0);
#else
    // arg z / pi
    return clamp(_gn_phasor_angle(z) * (1.0 / GN_PI), -1.0, 1.0);
#endif
}

vec4 _gn_phasor_channels(vec2 z) {
    float phase = clamp(_gn_phasor_angle(z) * (0.5 / GN_PI) + 0.5, 0.0, 1.0);
    return vec4(_gn_phasor_value(z), phase, length(z), 0.0);
}
