// Fields over the plane (spec version 4, GN_VARIATION): rotation, frequency scale and region
// masks read at each impulse's position, where the impulse is generated. Twin of
// designer/fields.py (FieldSampler.sample, sample_bilinear) and designer/reference.py
// (_varied_draws); docs/variation.md.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   block GnFields (std140, binding GN_BINDING_FIELDS = 2), GN_MAX_FIELDS = 2 + GN_MAX_REGIONS
//   fields: 0 rotation, 1 frequency scale, 2 + j the mask of region j:
//       ivec4 _gn_field_info[GN_MAX_FIELDS];   (kind, wrap, atlas offset, image width)
//                                              kind 0 none (identity), 1 constant, 2 linear,
//                                              3 radial, 4 vortex, 5 image; wrap 1 = repeat
//       vec4  _gn_field_ramp[GN_MAX_FIELDS];   (v0, v1, start.x, start.y): values (radians for
//                                              rotation), the ramp's start or the centre
//       vec4  _gn_field_shape[GN_MAX_FIELDS];  linear (dir.x, dir.y) = (to - from) / |to - from|^2;
//                                              radial (1 / R); image (x0, y1, W / (x1 - x0),
//                                              H / (y1 - y0))
//       ivec4 _gn_field_extent[GN_MAX_FIELDS]; image: (height, 0, 0, 0)
//       repeating image fields, at exact pixel coordinates far out (_gn_field_cell_pixel):
//       vec4  _gn_field_step[GN_MAX_FIELDS];   (k_x, k_y, u0, v0): pixels per cell along x and
//                                              y, the pixel coordinates of the origin
//                                              (u = x W / (x1 - x0) + u0, v = v0 - y H / (y1 - y0))
//       ivec4 _gn_field_cell_factor[2 * GN_MAX_FIELDS];  per field and axis (2 field + axis):
//                                              (factor, modulus) of the cell's high 16 bits, then
//                                              of its low 16 bits
//       vec4  _gn_field_cell_scale[2 * GN_MAX_FIELDS];   (scale, rest) of the high, then low half
//                                              (cell k mod N = sum over halves of
//                                              (half factor mod modulus) scale + half rest)
//       vec4  _gn_variation_info;              (c = 2 pi^2 / q, sigma_ratio, 1 / sum w,
//                                              the constant gain of a rotation alone)
//       vec4  _gn_variation_weight[GN_MAX_REGIONS / 4];  region weights w_j, 4 per vec4
//   uniform sampler2D u_field_atlas;  (lib/field_images.glsl) RG32F texels of every image
//                                     field, row-major from its atlas offset,
//                                     GN_FIELD_ATLAS_WIDTH texels per atlas row (rotation:
//                                     (cos 2 phi, sin 2 phi); others: (value, 0))
//   uniform vec2 u_field_cell_side;   cell side along x and y, noise units (P / k when periodic)
//   vec2  _gn_impulse_position(ivec2 cell, vec2 p)   noise-unit position of an impulse (cell
//                                                   taken modulo k for periodic noise)
//   vec2  _gn_varied_frequency2(ivec2 cell, vec2 p, float u_region, float u_f, float u_theta,
//                               inout float weight)
//        the impulse's frequency vector (cycles per cell), its weight multiplied by the frozen
//        design's sigma / sigma(x_i) (0 where every weighted mask is 0)
//
// Compile-time switches: GN_VARY_ROTATION, GN_VARY_SCALE, GN_VARY_MASKS (each set when that
// field is given and not the identity constant); GN_FIELD_REPEAT (a field is a repeating image:
// its exact pixel coordinates are computed); GN_PROCEDURAL_FIELDS (exported shaders only:
// no field is an image, so no atlas is declared or read).

#include "lib/trig.glsl"

#ifndef GN_BINDING_FIELDS
#define GN_BINDING_FIELDS 2
#endif
#define GN_MAX_FIELDS (2 + GN_MAX_REGIONS)

layout(std140, binding = GN_BINDING_FIELDS) uniform GnFields {
    ivec4 _gn_field_info[GN_MAX_FIELDS];
    vec4 _gn_field_ramp[GN_MAX_FIELDS];
    vec4 _gn_field_shape[GN_MAX_FIELDS];
    ivec4 _gn_field_extent[GN_MAX_FIELDS];
    vec4 _gn_field_step[GN_MAX_FIELDS];
    ivec4 _gn_field_cell_factor[2 * GN_MAX_FIELDS];
    vec4 _gn_field_cell_scale[2 * GN_MAX_FIELDS];
    vec4 _gn_variation_info;
    vec4 _gn_variation_weight[GN_MAX_REGIONS / 4];
};

uniform vec2 u_field_cell_side;

// Image fields: the atlas and its bilinear reads (lib/field_images.glsl). An exported shader
// without image fields defines GN_PROCEDURAL_FIELDS and leaves that file out: no texture.
#if !defined GN_PROCEDURAL_FIELDS
#include "lib/field_images.glsl"
#endif

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

// The impulse's cell, taken modulo k for periodic noise.
ivec2 _gn_impulse_cell(ivec2 cell) {
#if defined GN_PERIODIC
    return ivec2(uvec2(cell) % uvec2(u_period_cells));
#else
    return cell;
#endif
}

vec2 _gn_impulse_position(ivec2 cell, vec2 p) {
    return (vec2(_gn_impulse_cell(cell)) + p) * u_field_cell_side;
}

// A field's value at `at` (radians for rotation, whose images hold doubled-angle vectors);
// `cell` and `p`, the impulse's cell and its position in it, place repeating images exactly.
float _gn_field_value(int field, vec2 at, ivec2 cell, vec2 p) {
    int kind = _gn_field_info[field].x;
    vec4 ramp = _gn_field_ramp[field];
    if (kind == 1) {
        return ramp.x;
    }
    vec2 d = at - ramp.zw;
    if (kind == 4) {
        return atan(d.y, d.x);
    }
#if !defined GN_PROCEDURAL_FIELDS
    if (kind == 5) {
        vec4 shape = _gn_field_shape[field];
        vec2 uv = vec2((at.x - shape.x) * shape.z, (shape.y - at.y) * shape.w);
#if defined GN_FIELD_REPEAT
        if (_gn_field_info[field].y == 1) {  // repeat: exact pixel coordinates
            vec4 exact = _gn_field_step[field];
            uv = vec2(_gn_field_cell_pixel(field, 0, cell.x, _gn_field_info[field].w)
                          + p.x * exact.x + exact.z,
                      exact.w - (_gn_field_cell_pixel(field, 1, cell.y, _gn_field_extent[field].x)
                                + p.y * exact.y));
        }
#endif
        vec2 texel = _gn_field_image(field, uv);
        return field == 0 ? 0.5 * atan(texel.y, texel.x) : texel.x;
    }
#endif
    vec4 shape = _gn_field_shape[field];
    float t = kind == 2 ? d.x * shape.x + d.y * shape.y : length(d) * shape.x;
    return ramp.x + clamp(t, 0.0, 1.0) * (ramp.y - ramp.x);
}

// X = E[exp(-r Fc^2)] over the band (designer.fields.band_oscillation), r = c s^2.
float _gn_band_oscillation(int region, float rate) {
    vec4 table = _gn_region_frequency[region];
    float low = rate * table.x;
    float width = rate * table.y;
    float spread = width < 1.0e-2
        ? 1.0 - width * (0.5 - width * (1.0 / 6.0 - width * (1.0 / 24.0)))
        : (1.0 - exp(-width)) / width;
    return exp(-low) * spread;
}

vec2 _gn_varied_frequency2(ivec2 cell, vec2 p, float u_region, float u_f, float u_theta,
                           inout float weight) {
    ivec2 wrapped = _gn_impulse_cell(cell);
    vec2 at = (vec2(wrapped) + p) * u_field_cell_side;
    float turn = 0.0;
    float scale = 1.0;
#if defined GN_VARY_ROTATION
    turn = _gn_field_value(0, at, wrapped, p);
#endif
#if defined GN_VARY_SCALE
    scale = _gn_field_value(1, at, wrapped, p);
#endif
    float rate = _gn_variation_info.x * scale * scale;
    int count = _gn_region_info.x;
    int region;
    float energy = 0.0;
#if defined GN_VARY_MASKS
    float masked[GN_MAX_REGIONS];
    float total = 0.0;
    int last = 0;
    for (int j = 0; j < count; ++j) {
        float m = _gn_field_info[2 + j].x == 0 ? 1.0 : _gn_field_value(2 + j, at, wrapped, p);
        masked[j] = m * _gn_variation_weight[j >> 2][j & 3];
        total += masked[j];
        if (masked[j] > 0.0) {
            last = j;
        }
    }
    float threshold = u_region * total;
    float running = 0.0;
    region = 0;
    for (int j = 0; j < count; ++j) {
        running += masked[j];
        region += running <= threshold ? 1 : 0;
        energy += masked[j] * (1.0 + _gn_band_oscillation(j, rate));
    }
    region = min(region, last);
    energy = total > 0.0 ? energy / total : 0.0;
#elif defined GN_VARY_SCALE
    region = _gn_region_choose(u_region);
    for (int j = 0; j < count; ++j) {
        float probability = _gn_variation_weight[j >> 2][j & 3] * _gn_variation_info.z;
        energy += probability * (1.0 + _gn_band_oscillation(j, rate));
    }
#else
    region = _gn_region_choose(u_region);
#endif
#if defined GN_VARY_SCALE || defined GN_VARY_MASKS
    weight *= energy > 0.0 ? _gn_variation_info.y * inversesqrt(energy) : 0.0;
#else
    weight *= _gn_variation_info.w;  // a rotation alone: the gain is constant
#endif
    vec4 table = _gn_region_frequency[region];
    float magnitude = scale * sqrt(table.x + u_f * table.y);
    float turns = table.z + u_theta * table.w + turn * (1.0 / 6.283185307179586);
    return magnitude * vec2(_gn_cos_cycles(turns), _gn_sin_cycles(turns));
}
