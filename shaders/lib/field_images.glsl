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
//   vec2 _gn_field_image(int field, vec2 at)   the field's texel value at the noise-unit
//                                              position `at` (bilinear; wrap: clamp/repeat)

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

// Bilinear between pixel centres (designer.fields.sample_bilinear).
vec2 _gn_field_image(int field, vec2 at) {
    vec4 shape = _gn_field_shape[field];
    int width = _gn_field_info[field].w;
    int height = _gn_field_extent[field].x;
    float u = (at.x - shape.x) * shape.z - 0.5;
    float v = (shape.y - at.y) * shape.w - 0.5;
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
