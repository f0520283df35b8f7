// Fragment stage of the WebGL page of an exported shader (designer.export): the colormapped
// noise; the page's script sets the view (pan and zoom) through the uniforms below, which stay
// uniforms (everything else is baked).
//
//   uniform ivec2 u_view_center_cell, vec2 u_view_center_frac   (export/view.glsl)
//   uniform vec2 u_resolution;          canvas size, pixels
//   uniform vec2 u_cells_per_pixel;     zoom: cell units per pixel along x and y
//   uniform float u_time;               the frame of an animated spec, seconds (play/pause)

uniform vec2 u_resolution;
uniform vec2 u_cells_per_pixel;
uniform float u_time;

out vec4 f_color;

void main() {
    vec2 offset = (gl_FragCoord.xy - 0.5 * u_resolution) * u_cells_per_pixel;
    f_color = vec4(_gn_view_color(offset, u_time), 1.0);
}
