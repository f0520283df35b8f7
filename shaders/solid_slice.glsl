// Program: solid (3D) Gabor noise on the slice z = view.z, one fragment per pixel
// (_gn_gabor3d_cell); with GN_SURFACE_PLANE defined, setup-free surface noise on that plane
// with normal +z (_gn_surface3d_cell). Output: R32F, the normalised noise n; with GN_COMPLEX
// (phasor outputs, phase and intensity channels) RGBA32F, lib/phasor.glsl's channels of Z.
//
// Uniforms (besides lib/gabor.glsl and lib/pixel.glsl):
//   int   u_depth_cell;   cell of the slice depth   } designer.params.split_coordinates of z
//   float u_depth_frac;   its frac in [0, 1)        }

#if defined VERTEX_SHADER

#include "lib/fullscreen.glsl"

#elif defined FRAGMENT_SHADER

#if defined GN_ANIMATED
#include "lib/animation.glsl"
#endif
#if defined GN_SURFACE_PLANE
#include "lib/surface.glsl"
#else
#include "lib/gabor.glsl"
#endif
#include "lib/pixel.glsl"

uniform int u_depth_cell;
uniform float u_depth_frac;

#if defined GN_COMPLEX
#include "lib/phasor.glsl"
layout(location = 0) out vec4 f_noise;
#define GN_OUTPUT(z) _gn_phasor_channels(z)
#else
layout(location = 0) out float f_noise;
#define GN_OUTPUT(n) (n)
#endif

void main() {
    ivec2 cell;
    vec2 frac;
    _gn_pixel_position(cell, frac);
#if defined GN_SURFACE_PLANE
    f_noise = GN_OUTPUT(_gn_surface3d_cell(ivec3(cell, u_depth_cell), vec3(frac, u_depth_frac),
                                          vec3(0.0, 0.0, 1.0)));
#else
    f_noise = GN_OUTPUT(_gn_gabor3d_cell(ivec3(cell, u_depth_cell), vec3(frac, u_depth_frac)));
#endif
}

#endif
