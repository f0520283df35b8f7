// Program: colormapped display of a noise texture (for the GUI): n from an R32F texture,
// mapped by gn_display_unit and gn_colormap (lib/colormap.glsl). Output: RGBA, alpha 1.
//
// Uniforms (besides lib/colormap.glsl):
//   sampler2D u_noise;   R32F noise image, rows top first (as GpuRenderer.render returns
//                        them); sampled at the fragment's uv, flipped so row 0 shows at the top
//
// Vertex stage: the fullscreen triangle of lib/fullscreen.glsl.

#if defined VERTEX_SHADER

#include "lib/fullscreen.glsl"

#elif defined FRAGMENT_SHADER

#include "lib/colormap.glsl"

#ifndef GN_BINDING_NOISE
#define GN_BINDING_NOISE 0
#endif

layout(binding = GN_BINDING_NOISE) uniform sampler2D u_noise;

in vec2 v_uv;
layout(location = 0) out vec4 f_colour;

void main() {
    float n = texture(u_noise, vec2(v_uv.x, 1.0 - v_uv.y)).r;
    f_colour = vec4(gn_colormap(gn_display_unit(n)), 1.0);
}

#endif
