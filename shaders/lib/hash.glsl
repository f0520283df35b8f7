// Counter-based hash: the twin of designer/prng.py (pcg, cell_seed). docs/ALGORITHM.md, "Hash
// and random stream". All arithmetic is 32-bit uint and wraps, exactly as numpy.uint32.
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   uint _gn_pcg(uint v)                         PCG-RXS-M-XS hash (Jarzynski & Olano 2020)
//   uint _gn_pcg_output(uint state)              its output permutation alone (state already
//                                                advanced by the LCG)
//   uint _gn_cell_seed2(uint seed, ivec2 cell)   stream seed of a 2D cell
//   uint _gn_cell_seed3(uint seed, ivec3 cell)   stream seed of a 3D cell
//   uint _gn_cell_seed2_hashed(uint seed_hash, ivec2 cell)  same, with seed_hash = _gn_pcg(seed)
//   uint _gn_cell_seed3_hashed(uint seed_hash, ivec3 cell)  precomputed (one hash less per cell)
//
// Periodic noise (GN_PERIODIC defined; docs/ALGORITHM.md, "Periodic noise"):
//   uniform ivec2 u_period_cells;   k = (k_x, k_y), cells per period along x and y
//   the cell seeds then hash (cell.x mod k_x, cell.y mod k_y); cell.xy must be >= 0 (the
//   CPU's pixel tables, designer.gpu.blocks.axis_table, shift the cells by a multiple of k
//   to make sure of it; a shader that forms cells itself wraps them with _gn_periodic_cells)
//   ivec2 _gn_periodic_cells(ivec2 cell)
//       cell mod k + a multiple of k (k * ceil((2R + 1) / k)) for every int32 cell, so that
//       every neighbour cell of the result (offsets -R .. R) is >= 0 and hashes as cell mod k

#ifndef GN_CELLS_PER_RADIUS
#error "designer shader library: compile through designer.gpu.shaderlib (library_defines())"
#endif

const uint GN_LCG_MUL = 747796405u;
const uint GN_LCG_ADD = 2891336453u;
const uint GN_PCG_OUT_MUL = 277803737u;

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

uint _gn_pcg_output(uint state) {
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * GN_PCG_OUT_MUL;
    return (word >> 22u) ^ word;
}

uint _gn_pcg(uint v) {
    return _gn_pcg_output(v * GN_LCG_MUL + GN_LCG_ADD);
}

#if defined GN_PERIODIC
uniform ivec2 u_period_cells;

// cell mod k in [0, k) for every int32 cell (GLSL's % is undefined for negative operands)
int _gn_wrap_cell(int cell, int k) {
    if (cell >= 0) {
        return int(uint(cell) % uint(k));
    }
    return k - 1 - int(uint(-(cell + 1)) % uint(k));
}

ivec2 _gn_periodic_cells(ivec2 cell) {
    ivec2 k = u_period_cells;
    const int reach = 2 * GN_CELLS_PER_RADIUS + 1;
    ivec2 shift = k * ((reach + k - 1) / k);  // k * ceil((2R + 1) / k), all positive
    return ivec2(_gn_wrap_cell(cell.x, k.x), _gn_wrap_cell(cell.y, k.y)) + shift;
}
#endif

// uint(int) keeps the bit pattern, so a negative cell index hashes as its two's complement.
uint _gn_cell_seed2_hashed(uint seed_hash, ivec2 cell) {
#if defined GN_PERIODIC
    uvec2 wrapped = uvec2(cell) % uvec2(u_period_cells);
    return _gn_pcg(_gn_pcg(seed_hash + wrapped.x) + wrapped.y);
#else
    return _gn_pcg(_gn_pcg(seed_hash + uint(cell.x)) + uint(cell.y));
#endif
}

uint _gn_cell_seed3_hashed(uint seed_hash, ivec3 cell) {
    return _gn_pcg(_gn_cell_seed2_hashed(seed_hash, cell.xy) + uint(cell.z));
}

uint _gn_cell_seed2(uint seed, ivec2 cell) {
    return _gn_cell_seed2_hashed(_gn_pcg(seed), cell);
}

uint _gn_cell_seed3(uint seed, ivec3 cell) {
    return _gn_cell_seed3_hashed(_gn_pcg(seed), cell);
}
