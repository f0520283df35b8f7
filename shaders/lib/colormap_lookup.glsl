// The colormap rule of lib/colormap.glsl without its storage: the twin of designer/colormap.py,
// u = clamp(0.5 + n / 6, 0, 1) (+-3 sigma to [0, 1]), then a piecewise-linear lookup in the
// stops, in the stored (sRGB-encoded) values. The includer defines where the stops live:
// lib/colormap.glsl reads them from a texture, exported shaders (designer.export) from a
// const array.
//
// Public:
//   uniform int u_colormap_size;         S >= 1
//   vec4  _gn_colormap_stop(int index)   stop `index` as (r, g, b, position), positions
//                                        non-decreasing; declared here, defined by the includer
//   float gn_display_unit(float n)       clamp(0.5 + n / 6, 0, 1); NaN -> 0
//   vec3  gn_colormap(float u)           colour at u: before the first stop the first colour,
//                                        after the last the last; between stops i and i + 1
//                                        (p_i < p_{i+1}) c_i + (u - p_i) / (p_{i+1} - p_i) *
//                                        (c_{i+1} - c_i); at a repeated position the last
//                                        stop there wins from u == p on

uniform int u_colormap_size;

vec4 _gn_colormap_stop(int index);

float gn_display_unit(float n) {
    return isnan(n) ? 0.0 : clamp(0.5 + n / 6.0, 0.0, 1.0);
}

vec3 gn_colormap(float u) {
    // count of stops with position <= u (binary search), so `index` is the last such stop
    int low = 0;
    int high = u_colormap_size;
    while (low < high) {
        int middle = (low + high) / 2;
        if (_gn_colormap_stop(middle).w <= u) {
            low = middle + 1;
        } else {
            high = middle;
        }
    }
    int index = low - 1;
    int last = u_colormap_size - 1;
    vec4 a = _gn_colormap_stop(clamp(index, 0, last));
    vec4 b = _gn_colormap_stop(clamp(index + 1, 0, last));
    float span = b.w - a.w;
    float t = span > 0.0 ? clamp((u - a.w) / span, 0.0, 1.0) : 0.0;
    return a.rgb + t * (b.rgb - a.rgb);
}
