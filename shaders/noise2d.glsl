// Program: 2D Gabor noise, one fragment per pixel, each evaluated alone (_gn_gabor2d_cell).
// Output: R32F, the normalised noise n; with GN_COMPLEX (phasor outputs, phase and intensity
// channels) RGBA32F, lib/phasor.glsl's channels of Z. Uniforms: see lib/gabor.glsl and
// lib/pixel.glsl.

#if defined VERTEX_SHADER

#include "lib/fullscreen.glsl"

#elif defined FRAGMENT_SHADER

#if defined GN_ANIMATED
#include "lib/animation.glsl"
#endif
#include "lib/gabor.glsl"
#include "lib/pixel.glsl"

#if defined GN_COMPLEX
#include "lib/phasor.glsl"
layout(location = 0) out vec4 f_noise;
#else
layout(location = 0) out float f_noise;
#endif

void main() {
    ivec2 cell;
    vec2 frac;
    _gn_pixel_position(cell, frac);
#if defined GN_COMPLEX
    f_noise = _gn_phasor_channels(_gn_gabor2d_cell(cell, frac));
#else
    f_noise = _gn_gabor2d_cell(cell, frac);
#endif
}

#endif
