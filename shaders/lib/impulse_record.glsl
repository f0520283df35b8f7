// Packed impulse record of the binned renderer (impulse_bins.glsl writes, noise_binned.glsl
// reads): one RGBA32UI texel per impulse, so the per-pixel loop does a single image load.
//
//   x = (px24 << 8) | ((cell_x & 7) << 5) | (wq >> 12)
//   y = (py24 << 8) | ((wq >> 4) & 255)
//   z = (floatBitsToUint(fx) & ~3u) | ((wq >> 2) & 3)
//   w = (floatBitsToUint(fy) & ~3u) | (wq & 3)
//
// px24, py24: the top 24 bits of the position draws, so px = float(px24) * 2^-24 exactly as
// _gn_unit_float gives it; cell_x & 7: the impulse's cell column modulo 8 (a pixel only sees
// cells within +-2 of its own, so this recovers the exact offset); fx, fy: frequency in
// cycles per cell, the two lowest mantissa bits given up (relative change < 4e-7);
// wq = round((weight + 1) * 2^16) in [0, 2^17): the weight to 2^-17.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   uvec4 _gn_record_pack(uint px_draw, uint py_draw, int cell_x, float weight, vec2 frequency)
//   float _gn_record_px(uvec4 r), _gn_record_py(uvec4 r)   exact positions
//   int   _gn_record_offset(uvec4 r, int pixel_cell_x)     impulse cell - pixel cell (in -2..5)
//   float _gn_record_weight(uvec4 r)
//   vec2  _gn_record_frequency(uvec4 r)

const float GN_RECORD_UNIT = 1.0 / 16777216.0;

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

uvec4 _gn_record_pack(uint px_draw, uint py_draw, int cell_x, float weight, vec2 frequency) {
    uint wq = uint(clamp(round((weight + 1.0) * 65536.0), 0.0, 131071.0));
    return uvec4(((px_draw >> 8u) << 8u) | ((uint(cell_x) & 7u) << 5u) | (wq >> 12u),
                 ((py_draw >> 8u) << 8u) | ((wq >> 4u) & 255u),
                 (floatBitsToUint(frequency.x) & ~3u) | ((wq >> 2u) & 3u),
                 (floatBitsToUint(frequency.y) & ~3u) | (wq & 3u));
}

float _gn_record_px(uvec4 record) {
    return float(record.x >> 8u) * GN_RECORD_UNIT;
}

float _gn_record_py(uvec4 record) {
    return float(record.y >> 8u) * GN_RECORD_UNIT;
}

int _gn_record_offset(uvec4 record, int pixel_cell_x) {
    return ((int((record.x >> 5u) & 7u) - pixel_cell_x + 2) & 7) - 2;
}

float _gn_record_weight(uvec4 record) {
    uint wq = ((record.x & 31u) << 12u) | ((record.y & 255u) << 4u)
            | ((record.z & 3u) << 2u) | (record.w & 3u);
    return float(wq) * (1.0 / 65536.0) - 1.0;
}

vec2 _gn_record_frequency(uvec4 record) {
    return uintBitsToFloat(record.zw);
}
