"""The sparse non-negative fit over candidate sectors (step 4 of :mod:`designer.fit`): the polar
candidate grid, its dictionary of sectors and the matching pursuit."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .exemplar import FloatArray
from .model import Design, Target, nnls_gram

ANGULAR_CELLS = 18
"""Cells of the candidate grid per half turn (10 degrees each; spectra are point-symmetric)."""

_MAX_RINGS = 20
_MIN_RINGS = 6
_RING_BINS = 1.25  # nominal ring width of the candidate grid, in frequency bins
_POWER_REACH = 0.99  # the candidate grid reaches the radius holding this share of the power
_PURSUIT_GAIN = 0.03  # a new region must cut the residual by at least this share
_COARSE_BANDWIDTHS = 4
_PURSUIT_FLOOR = 1e-2  # of the peak, in the pursuit's weights 1 / (target + floor)
_CELL_NODES_PER_WIDTH = 0.75  # the same for the candidate cells (ranking only)


# -- the candidate grid and its dictionary of sectors -----------------------------------------


@dataclass(frozen=True)
class Grid:
    """A polar grid of cells: rings ``edges[i] .. edges[i + 1]`` times arcs of 180 / n degrees."""

    edges: FloatArray
    arcs: int = ANGULAR_CELLS

    @property
    def rings(self) -> int:
        return len(self.edges) - 1

    def cells(self) -> FloatArray:
        step = 180.0 / self.arcs
        ring = np.repeat(np.arange(self.rings), self.arcs)
        arc = np.tile(np.arange(self.arcs), self.rings)
        return np.stack(
            [self.edges[ring], self.edges[ring + 1], arc * step, (arc + 1) * step], axis=1
        )

    def areas(self) -> FloatArray:
        """Cell areas (any common unit): the share of a sector's impulses in each cell."""
        ring = self.edges[1:] ** 2 - self.edges[:-1] ** 2
        return np.repeat(ring, self.arcs) / self.arcs


def candidate_grid(target: Target) -> Grid:
    """Rings up to the radius holding :data:`_POWER_REACH` of the target's power."""
    size = target.segment
    fx = np.fft.fftshift(np.fft.fftfreq(size, target.spacing[0]))
    fy = np.fft.fftshift(np.fft.fftfreq(size, target.spacing[1]))
    radius = np.hypot(fx[None, :], fy[:, None])[target.mask]
    order = np.argsort(radius)
    cumulative = np.cumsum(target.values[order])
    position = min(int(np.searchsorted(cumulative, _POWER_REACH)), len(order) - 1)
    reach = float(radius[order][position])
    step = target.bin_width
    top = min(target.nyquist, 1.15 * reach + 2.0 * step)
    rings = int(np.clip(math.ceil(top / (_RING_BINS * step)), _MIN_RINGS, _MAX_RINGS))
    return Grid(np.linspace(0.0, top, rings + 1))


@functools.lru_cache(maxsize=8)
def _sector_indices(
    rings: int, arcs: int
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """``(i0, i1, j0, j1)`` of every grid-aligned sector: rings ``i0 .. i1 - 1``, arcs
    ``j0 .. j1 - 1`` (past the last arc they wrap), one full half turn per ring range."""
    low, high = np.triu_indices(rings + 1, 1)
    start, length = np.meshgrid(np.arange(arcs), np.arange(1, arcs + 1), indexing="ij")
    keep = (length < arcs) | (start == 0)
    start, length = start[keep], length[keep]
    i0 = np.repeat(low, len(start))
    i1 = np.repeat(high, len(start))
    j0 = np.tile(start, len(low))
    j1 = j0 + np.tile(length, len(low))
    for array in (i0, i1, j0, j1):
        array.setflags(write=False)
    return i0, i1, j0, j1


class _Dictionary:
    """Every grid-aligned sector of a :class:`Grid`, scored against a residual in one pass.

    A sector is rings ``i0 .. i1 - 1`` times arcs ``j0 .. j1 - 1`` (indices past the last arc
    wrap around; a full half turn is one sector, isotropic). Its spectrum is the area-weighted
    mean of its cells' spectra, so its inner products are sums over the cells of the
    area-weighted Gram matrix, read from 2-D and 4-D prefix sums.
    """

    def __init__(self, gram: FloatArray, rhs: FloatArray, grid: Grid) -> None:
        rings, arcs = grid.rings, grid.arcs
        self.grid, self.gram, self.rhs = grid, gram, rhs
        self.areas = grid.areas()
        weighted = (gram * np.outer(self.areas, self.areas)).reshape(rings, arcs, rings, arcs)
        weighted = np.concatenate([weighted, weighted], axis=1)
        weighted = np.concatenate([weighted, weighted], axis=3)
        prefix = np.zeros((rings + 1, 2 * arcs + 1, rings + 1, 2 * arcs + 1))
        prefix[1:, 1:, 1:, 1:] = weighted.cumsum(0).cumsum(1).cumsum(2).cumsum(3)
        self.i0, self.i1, self.j0, self.j1 = _sector_indices(rings, arcs)
        # sum over (k, l) in sector x sector of the weighted Gram: inclusion-exclusion in 4-D
        total = np.zeros(len(self.i0))
        for sign_k, rk, ak in (
            (1, self.i1, self.j1),
            (-1, self.i0, self.j1),
            (-1, self.i1, self.j0),
            (1, self.i0, self.j0),
        ):
            for sign_l, rl, al in (
                (1, self.i1, self.j1),
                (-1, self.i0, self.j1),
                (-1, self.i1, self.j0),
                (1, self.i0, self.j0),
            ):
                total += (sign_k * sign_l) * prefix[rk, ak, rl, al]
        self.norms = total

    def _sector_sums(self, values: FloatArray) -> FloatArray:
        """For every sector, ``sum_k area_k values_k`` over its cells."""
        rings, arcs = self.grid.rings, self.grid.arcs
        weighted = (self.areas * values).reshape(rings, arcs)
        weighted = np.concatenate([weighted, weighted], axis=1)
        prefix = np.zeros((rings + 1, 2 * arcs + 1))
        prefix[1:, 1:] = weighted.cumsum(0).cumsum(1)
        a, b, c, d = self.i0, self.i1, self.j0, self.j1
        return prefix[b, d] - prefix[a, d] - prefix[b, c] + prefix[a, c]

    def unit(self, index: int) -> FloatArray:
        """Cell coefficients of sector ``index`` for unit total weight."""
        rings, arcs = self.grid.rings, self.grid.arcs
        mask = np.zeros((rings, arcs))
        for arc in range(int(self.j0[index]), int(self.j1[index])):
            mask[int(self.i0[index]) : int(self.i1[index]), arc % arcs] = 1.0
        coefficients = mask.ravel() * self.areas
        return coefficients / coefficients.sum()

    def best(self, coefficients: FloatArray, isotropic_only: bool = False) -> tuple[int, float]:
        """The sector that most reduces the residual of ``coefficients`` (others fixed), with
        that reduction (``t^2 / Q``, ``t`` its inner product with the residual, ``Q`` its
        squared norm, both area-weighted sums)."""
        residual = self.rhs - self.gram @ coefficients
        inner = self._sector_sums(residual)
        gains = np.where(inner > 0, inner * inner / np.maximum(self.norms, 1e-300), 0.0)
        if isotropic_only:
            gains = np.where(self.j1 - self.j0 >= self.grid.arcs, gains, 0.0)
        index = int(np.argmax(gains))
        return index, float(gains[index])

    def sector(self, index: int) -> tuple[float, float, float, float]:
        step = 180.0 / self.grid.arcs
        edges = self.grid.edges
        return (
            float(edges[self.i0[index]]),
            float(edges[self.i1[index]]),
            float(self.j0[index] * step),
            float(self.j1[index] * step),
        )

    def is_isotropic(self, index: int) -> bool:
        return bool(self.j1[index] - self.j0[index] >= self.grid.arcs)


def _pursuit(dictionary: _Dictionary, max_regions: int) -> tuple[list[int], FloatArray, float]:
    """Non-negative orthogonal matching pursuit with one exchange pass.

    Returns the chosen sectors, their NNLS weights and the residual ``c^T G c - 2 b^T c``.
    """
    gram, rhs = dictionary.gram, dictionary.rhs

    def solve(chosen: list[int]) -> tuple[FloatArray, FloatArray, float]:
        units = np.stack([dictionary.unit(s) for s in chosen], axis=1)
        small = units.T @ gram @ units
        right = units.T @ rhs
        weights = nnls_gram(small, right)
        return units, weights, float(weights @ small @ weights - 2.0 * right @ weights)

    chosen: list[int] = []
    units = np.zeros((len(rhs), 0))
    weights = np.zeros(0)
    residual = 0.0
    while len(chosen) < max_regions:
        index, gain = dictionary.best(units @ weights)
        if gain <= 0.0 or index in chosen:
            break
        trial = [*chosen, index]
        t_units, t_weights, t_residual = solve(trial)
        if chosen and residual - t_residual < _PURSUIT_GAIN * abs(residual):
            break
        keep = [i for i, w in enumerate(t_weights) if w > 0]
        chosen = [trial[i] for i in keep]
        units, weights, residual = (
            solve(chosen) if len(keep) < len(trial) else (t_units, t_weights, t_residual)
        )
    for position in range(len(chosen)):  # exchange: each region for the best given the others
        others = chosen[:position] + chosen[position + 1 :]
        base = np.zeros(len(rhs))
        if others:
            o_units, o_weights, _ = solve(others)
            base = o_units @ o_weights
        index, _ = dictionary.best(base)
        if index in chosen:
            continue
        trial = [*others[:position], index, *others[position:]]
        t_units, t_weights, t_residual = solve(trial)
        if t_residual < residual:
            chosen, units, weights, residual = trial, t_units, t_weights, t_residual
    return chosen, weights, residual


def coarse_bandwidths(target: Target, grid: Grid) -> FloatArray:
    """Bandwidths of the coarse search: geometric from 1.5 bins (a blob narrower than that is
    mostly the window's leakage) to 0.6 times the grid's reach (at least 3 times that)."""
    low = 1.5 * target.bin_width
    high = max(3.0 * low, 0.6 * float(grid.edges[-1]))
    return np.geomspace(low, high, _COARSE_BANDWIDTHS)


@dataclass(frozen=True)
class _Coarse:
    bandwidth: float
    design: Design
    residual: float
    baseline: Design
    baseline_residual: float


def coarse_fit(target: Target, grid: Grid, bandwidth: float, max_regions: int) -> _Coarse:
    """Pursuit over the grid's sectors at one bandwidth, and the best single isotropic band."""
    cells = target.model(bandwidth, _CELL_NODES_PER_WIDTH).spectra(grid.cells(), np.float32)
    # least squares weighted by 1 / (target + floor): (x - y)^2 / y ~ 4 (sqrt(x) - sqrt(y))^2,
    # the square-root objective of the refinement, kept linear in the weights
    scale = 1.0 / np.sqrt(target.values + _PURSUIT_FLOOR * float(target.values.max()))
    basis = cells[:, target.mask] * scale.astype(np.float32)  # (K, P): the Gram by one sgemm
    gram = (basis @ basis.T).astype(np.float64)
    rhs = basis.astype(np.float64) @ (target.values * scale)
    dictionary = _Dictionary(gram, rhs, grid)
    chosen, weights, residual = _pursuit(dictionary, max_regions)
    design = Design(
        np.array([dictionary.sector(s) for s in chosen]),
        weights,
        bandwidth,
        tuple(dictionary.is_isotropic(s) for s in chosen),
    )
    band, gain = dictionary.best(np.zeros(len(rhs)), isotropic_only=True)
    unit = dictionary.unit(band)
    norm = float(unit @ gram @ unit)
    baseline = Design(
        np.array([dictionary.sector(band)]),
        np.array([max(float(unit @ rhs), 0.0) / max(norm, 1e-300)]),
        bandwidth,
        (True,),
    )
    return _Coarse(bandwidth, design, residual, baseline, -gain)
