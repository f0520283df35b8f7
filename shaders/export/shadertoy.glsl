// ShaderToy image pass of an exported shader (designer.export): the colormapped noise over the
// spec's view window, fitted to iResolution (the whole window visible and centred, aspect kept:
// a wider canvas shows more noise beside it, never a stretched one).

// View window size in cell units along x and y, (x1 - x0, y1 - y0) / cell side (GN_CELL_SIZE;
// for periodic noise the periodic cell sides P / k, which may differ between x and y).
uniform vec2 u_view_span;
// Noise units per cell unit along y over those along x (1 unless periodic cells are not square).
uniform float u_view_cell_aspect;

// Slow pan: view widths per second along +x (0: a still image of the spec's window).
const float GN_PAN_SPEED = 0.0;

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    // the fit in x-cell units per pixel, then y offsets in y-cell units (square pixels)
    float cells_per_pixel = max(u_view_span.x / iResolution.x,
                                u_view_span.y * u_view_cell_aspect / iResolution.y);
    vec2 offset = (fragCoord - 0.5 * iResolution.xy) * cells_per_pixel;
    offset.y /= u_view_cell_aspect;
    offset.x += mod(iTime * GN_PAN_SPEED, 4096.0) * u_view_span.x;
    fragColor = vec4(_gn_view_color(offset, iTime), 1.0);  // an animated spec moves with iTime
}
