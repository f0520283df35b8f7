// Program: 2D Gabor noise, one fragment per pixel, each evaluated alone (gn_gabor2d_cell).
// Output: R32F, the normalised noise n. Uniforms: see lib/gabor.glsl and lib/pixel.glsl.

#if defined VERTEX_SHADER

#include "lib/fullscreen.glsl"

#elif defined FRAGMENT_SHADER

#include "lib/gabor.glsl"
#include "lib/pixel.glsl"

layout(location = 0) out float f_noise;

void main() {
    ivec2 cell;
    vec2 frac;
    gn_pixel_position(cell, frac);
    f_noise = gn_gabor2d_cell(cell, frac);
}

#endif
