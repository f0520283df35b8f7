"""Counter-based hash and per-cell random stream, in 32-bit unsigned arithmetic.

Every function here has a line-for-line GLSL twin in ``shaders/lib/hash.glsl`` and
``shaders/lib/prng.glsl``; ``docs/ALGORITHM.md`` is the normative description. All arithmetic
is on ``numpy.uint32`` arrays, which wrap modulo 2**32 exactly as GLSL ``uint`` does. The hash
is PCG-RXS-M-XS as recommended for GPUs by Jarzynski and Olano [1]_, from O'Neill's PCG
family [2]_.

References
----------
.. [1] M. Jarzynski and M. Olano, "Hash Functions for GPU Rendering", JCGT 9(3), 2020
       (the ``pcg`` hash).
.. [2] M. E. O'Neill, "PCG: A Family of Simple Fast Space-Efficient Statistically Good
       Algorithms for Random Number Generation", 2014.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "LCG_INCREMENT",
    "LCG_MULTIPLIER",
    "cell_seed",
    "lcg_jump",
    "lcg_jump_constants",
    "pcg",
    "to_unit_float",
]

U32 = NDArray[np.uint32]

LCG_MULTIPLIER = 747796405
"""Multiplier of the LCG inside ``pcg`` (and of the cell stream)."""
LCG_INCREMENT = 2891336453
"""Increment of the LCG inside ``pcg`` (and of the cell stream)."""
_PCG_OUTPUT_MULTIPLIER = 277803737
_MASK32 = 0xFFFFFFFF


def _u32(values: ArrayLike) -> U32:
    """Return ``values`` as a uint32 array of at least one dimension (arrays wrap silently)."""
    array = np.asarray(values)
    if array.dtype != np.uint32:
        array = (array.astype(np.int64) & _MASK32).astype(np.uint32)
    return np.atleast_1d(array)


def pcg(values: ArrayLike) -> U32:
    """PCG-RXS-M-XS hash of 32-bit unsigned integers.

    Parameters
    ----------
    values : array_like of int
        Inputs; negative or wide integers are reduced modulo 2**32 first.

    Returns
    -------
    hashed : ndarray of uint32, same shape as ``values`` (at least 1-D)
    """
    state = _u32(values) * np.uint32(LCG_MULTIPLIER) + np.uint32(LCG_INCREMENT)
    shift = (state >> np.uint32(28)) + np.uint32(4)
    word = ((state >> shift) ^ state) * np.uint32(_PCG_OUTPUT_MULTIPLIER)
    return (word >> np.uint32(22)) ^ word


def cell_seed(seed: int, cells: ArrayLike) -> U32:
    """Seed of the random stream of each cell.

    Parameters
    ----------
    seed : int
        The spec's ``seed`` (uint32).
    cells : array_like of int, shape (N, D)
        Integer cell coordinates, D = 2 or 3.

    Returns
    -------
    seeds : ndarray of uint32, shape (N,)
        ``h = pcg(seed); h = pcg(h + uint(ix)); h = pcg(h + uint(iy)) [; h = pcg(h + uint(iz))]``.
    """
    cell_array = np.asarray(cells, dtype=np.int64)
    if cell_array.ndim != 2 or cell_array.shape[1] not in (2, 3):
        raise ValueError(f"cells: expected shape (N, 2) or (N, 3), got {cell_array.shape}")
    hashed = np.full(cell_array.shape[0], pcg(seed)[0], dtype=np.uint32)
    for axis in range(cell_array.shape[1]):
        hashed = pcg(hashed + _u32(cell_array[:, axis]))
    return hashed


def lcg_jump_constants(steps: int) -> tuple[int, int]:
    """Multiplier and increment of ``steps`` LCG steps at once.

    Parameters
    ----------
    steps : int
        Number of steps, >= 0.

    Returns
    -------
    multiplier, increment : int
        ``LCG^steps(s) = multiplier * s + increment (mod 2**32)``.
    """
    if steps < 0:
        raise ValueError(f"steps: {steps} is out of range; allowed: >= 0")
    multiplier, increment = 1, 0
    for _ in range(steps):
        multiplier = (multiplier * LCG_MULTIPLIER) & _MASK32
        increment = (increment * LCG_MULTIPLIER + LCG_INCREMENT) & _MASK32
    return multiplier, increment


def lcg_jump(states: ArrayLike, steps: ArrayLike) -> U32:
    """Advance LCG states by a per-element number of steps.

    Parameters
    ----------
    states : array_like of uint32, shape (N,)
    steps : array_like of int, shape (N,) or scalar
        Non-negative step counts.

    Returns
    -------
    advanced : ndarray of uint32, shape (N,)

    Notes
    -----
    Uses binary exponentiation of the affine map, so the cost is ``O(log max(steps))`` vector
    operations.
    """
    state = _u32(states).copy()
    remaining = np.broadcast_to(np.asarray(steps, dtype=np.int64), state.shape).copy()
    if np.any(remaining < 0):
        raise ValueError("steps: negative step counts are not allowed")
    multiplier = np.uint32(LCG_MULTIPLIER)
    increment = np.uint32(LCG_INCREMENT)
    while np.any(remaining):
        odd = (remaining & 1).astype(bool)
        state[odd] = state[odd] * multiplier + increment
        # compose the affine map with itself: (m, c) -> (m*m, c*m + c)
        increment = np.uint32((int(increment) * (int(multiplier) + 1)) & _MASK32)
        multiplier = np.uint32((int(multiplier) * int(multiplier)) & _MASK32)
        remaining >>= 1
    return state


def to_unit_float(draws: ArrayLike) -> NDArray[np.float32]:
    """Map 32-bit draws to float32 in [0, 1) as ``float(u >> 8) * 2**-24`` (exact).

    Parameters
    ----------
    draws : array_like of uint32

    Returns
    -------
    unit : ndarray of float32, same shape
    """
    top_bits = _u32(draws) >> np.uint32(8)
    return top_bits.astype(np.float32) * np.float32(2.0**-24)
