// Image fields of lib/fields.glsl (spec version 4): every image field's texels in one RG32F
// atlas, read texel by texel (texelFetch: the host's filtering and mipmaps do not matter) and
// interpolated here, bilinear between pixel centres, clamped or repeated. Twin of
// designer/fields.py (sample_bilinear); included by lib/fields.glsl after its GnFields block
// (an exported shader without image fields leaves this file out, GN_PROCEDURAL_FIELDS).
//
// Interface (library-internal: _gn_*):
//   uniform sampler2D u_field_atlas;  RG32F, GN_FIELD_ATLAS_WIDTH texels per row; image field
//                                     `field`'s texel (column, row) at the linear index
//                                     offset + row * width + column (_gn_field_info[field].zw)
//   float _gn_field_cell_pixel(int field, int axis, int cell, int size)   a repeating image's
//                                              pixel coordinate of the cell's origin, mod size
//   vec2 _gn_field_image(int field, vec2 uv)   the field's texel value at the pixel
//                                              coordinates `uv` (bilinear; wrap: clamp/repeat)

#ifndef GN_FIELD_ATLAS_WIDTH
#define GN_FIELD_ATLAS_WIDTH 4096
#endif

#if defined GL_ES
precision highp sampler2D;  // float texels at full precision (ES defaults samplers to lowp)
#endif

uniform sampler2D u_field_atlas;

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

vec2 _gn_field_texel(int field, int column, int row) {
    int index = _gn_field_info[field].z + row * _gn_field_info[field].w + column;
    return texelFetch(u_field_atlas,
                      ivec2(index % GN_FIELD_ATLAS_WIDTH, index / GN_FIELD_ATLAS_WIDTH), 0).xy;
}

// index mod size in [0, size) (GLSL's % is undefined for negative operands)
int _gn_field_wrap(int index, int size) {
    if (index >= 0) {
        return int(uint(index) % uint(size));
    }
    return size - 1 - int(uint(-(index + 1)) % uint(size));
}

// x mod m in [0, m) for |x| < 2^31, 0 < m < 2^30 and |x / m| < 2^20, without an integer
// division (scalarised on SIMD CPUs such as llvmpipe; measured 2x slower in the direct path):
// the float32 quotient is off by at most one, which the two steps correct (int32 arithmetic
// wraps, and the true remainder before them lies in (-m, 2m)).
int _gn_field_mod(int x, int m) {
    int r = x - int(floor(float(x) / float(m))) * m;
    r += r < 0 ? m : 0;
    r -= r >= m ? m : 0;
    return r;
}

// The pixel coordinate of a cell's origin along one axis of a repeating image, modulo its size
// `size` (pixels; up to a multiple of it), exact to float32 rounding at any int32 cell: cell k mod N from the cell's
// 16-bit halves times 15-bit pieces of k (int32 products, exact; designer.gpu.blocks
// cell_pixel_terms). The float32 position (cell + p) side resolves only ~1e-2 noise units at
// |x| ~ 1e5, where a repeating image still varies.
float _gn_field_cell_pixel(int field, int axis, int cell, int size) {
    ivec4 factor = _gn_field_cell_factor[2 * field + axis];
    vec4 scale = _gn_field_cell_scale[2 * field + axis];
    int high = cell >> 16;  // sign-extending: cell = high 2^16 + low
    int low = cell & 0xffff;
    float total = float(_gn_field_mod(low * factor.z, factor.w)) * scale.z + float(low) * scale.w;
    if (high != 0) {  // |cell| >= 2^16 only: skipped near the origin
        total += float(_gn_field_mod(high * factor.x, factor.y)) * scale.x
            + float(high) * scale.y;
    }
    return total;  // in [0, 2 size + 1): _gn_field_image wraps the texel indices
}

// Bilinear between pixel centres (designer.fields.sample_bilinear), at the pixel coordinates
// `uv` (0 at the image's left / top edge; pixel centres at integers + 0.5).
vec2 _gn_field_image(int field, vec2 uv) {
    int width = _gn_field_info[field].w;
    int height = _gn_field_extent[field].x;
    float u = uv.x - 0.5;
    float v = uv.y - 0.5;
    float column = floor(u);
    float row = floor(v);
    float fu = u - column;
    float fv = v - row;
    int c0 = int(column);
    int r0 = int(row);
    int c1, r1;
    if (_gn_field_info[field].y == 1) {
        c0 = _gn_field_wrap(c0, width);
        r0 = _gn_field_wrap(r0, height);
        c1 = c0 + 1 == width ? 0 : c0 + 1;
        r1 = r0 + 1 == height ? 0 : r0 + 1;
    } else {
        c1 = clamp(c0 + 1, 0, width - 1);
        r1 = clamp(r0 + 1, 0, height - 1);
        c0 = clamp(c0, 0, width - 1);
        r0 = clamp(r0, 0, height - 1);
    }
    vec2 top = _gn_field_texel(field, c0, r0) * (1.0 - fu) + _gn_field_texel(field, c1, r0) * fu;
    vec2 bottom = _gn_field_texel(field, c0, r1) * (1.0 - fu) + _gn_field_texel(field, c1, r1) * fu;
    return top * (1.0 - fv) + bottom * fv;
}
