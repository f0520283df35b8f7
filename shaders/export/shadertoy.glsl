// ShaderToy image pass of an exported shader (designer.export): the colormapped noise over the
// spec's view window, fitted to iResolution (the whole window visible and centred, aspect kept:
// a wider canvas shows more noise beside it, never a stretched one).

// View window size in cell units, (x1 - x0, y1 - y0) / GN_CELL_SIZE.
uniform vec2 u_view_span;

// Slow pan: view widths per second along +x (0: a still image of the spec's window).
const float GN_PAN_SPEED = 0.0;

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    float cells_per_pixel = max(u_view_span.x / iResolution.x, u_view_span.y / iResolution.y);
    vec2 offset = (fragCoord - 0.5 * iResolution.xy) * cells_per_pixel;
    offset.x += mod(iTime * GN_PAN_SPEED, 4096.0) * u_view_span.x;
    fragColor = vec4(gn_view_color(offset), 1.0);
}
