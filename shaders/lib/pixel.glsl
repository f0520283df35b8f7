// Exact pixel positions: per-column and per-row (cell, frac) tables made on the CPU by
// designer.params.split_coordinates(designer.params.pixel_centers(...)), so the shader sees
// the same float32 fracs as the numpy reference (never recomputed in float32 here).
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   uniform isampler2D u_columns;   RG32I, W x 1: (cell, floatBitsToInt(frac)) of each column
//   uniform isampler2D u_rows;      RG32I, H x 1: the same for each image row (row 0 = top)
//   void _gn_pixel_position(out ivec2 cell, out vec2 frac)
//       position of this fragment; framebuffer row y holds image row y (so a plain readback
//       gives rows top first, as the CPU reference does)

#ifndef GN_BINDING_COLUMNS
#define GN_BINDING_COLUMNS 0
#endif
#ifndef GN_BINDING_ROWS
#define GN_BINDING_ROWS 1
#endif

layout(binding = GN_BINDING_COLUMNS) uniform isampler2D u_columns;
layout(binding = GN_BINDING_ROWS) uniform isampler2D u_rows;

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

void _gn_pixel_position(out ivec2 cell, out vec2 frac) {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 column = texelFetch(u_columns, ivec2(pixel.x, 0), 0).xy;
    ivec2 row = texelFetch(u_rows, ivec2(pixel.y, 0), 0).xy;
    cell = ivec2(column.x, row.x);
    frac = vec2(intBitsToFloat(column.y), intBitsToFloat(row.y));
}
