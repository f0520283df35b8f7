// Impulse count of a cell from the float32 Poisson CDF table (designer.params.poisson_cdf_table).
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   block GnPoisson (std140, binding GN_BINDING_POISSON = 0)
//       ivec4 _gn_poisson_info;                         x: table size K
//       float _gn_poisson_cdf[GN_MAX_POISSON];          cdf[j] = P(N <= j); padded with 2.0
//       ivec4 _gn_poisson_guide[GN_POISSON_GUIDE / 4];  guide[m] = #{ j : cdf[j] <= m / 64 },
//                                                       4 per ivec4
//   int _gn_poisson_count(float u)                      #{ j : cdf[j] <= u } for u in [0, 1)
//
// The guide table (Chen & Asau 1974) starts the search at the count of the level m / 64 just
// below u; from there a short forward scan (usually zero or one step) finds the exact count.
// On llvmpipe this is a little faster than a binary search (fewer gathers from the block).

#define GN_POISSON_GUIDE 64

#ifndef GN_BINDING_POISSON
#define GN_BINDING_POISSON 0
#endif

layout(std140, binding = GN_BINDING_POISSON) uniform GnPoisson {
    ivec4 _gn_poisson_info;
    float _gn_poisson_cdf[GN_MAX_POISSON];
    ivec4 _gn_poisson_guide[GN_POISSON_GUIDE / 4];
};

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

int _gn_poisson_count(float u) {
    int level = int(u * float(GN_POISSON_GUIDE));  // exact: a power-of-two scale, then floor
    int count = _gn_poisson_guide[level >> 2][level & 3];
    // terminates: cdf[K - 1] = 1.0 > u
    while (_gn_poisson_cdf[count] <= u) {
        ++count;
    }
    return count;
}
