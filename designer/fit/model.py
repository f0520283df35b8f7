"""The spectral model of sector regions (step 3 of :mod:`designer.fit`): expected Welch spectra
of annular sectors, the fit's target and designs, and their linear weights."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize

from ..normalization import gauss_legendre
from ..spectrum.welch import hann_window
from .exemplar import FloatArray

_SQRT_FLOOR = 1e-3  # of the target's peak, added under the square roots of the objective
_NODES_PER_WIDTH = 0.8  # quadrature nodes per kernel width along a sector's extent


# --------------------------------------------------------------------------------------------
# The spectral model of sector regions


class SectorModel:
    r"""Expected Welch spectra of annular-sector regions, for one bandwidth and segment grid.

    For the contract's kernel the autocorrelation of a region is
    ``R(d) = C0 exp(-pi a^2 |d|^2 / 2) (E[cos(2 pi <v, d>)] + E[exp(-2 pi F^2 / a^2)])``
    (:func:`designer.spectrum.analytic_autocorrelation`, ``v = F (cos theta, sin theta)``),
    and the expected Welch periodogram at bin ``k`` is the DFT over the segment's lags of ``R``
    times the Hann window's autocorrelation ``c_w``, both separable in x and y. So each
    quadrature node ``v`` contributes ``G_x(k_x / M - v_x dx) G_y(k_y / M - v_y dy)`` (and its
    mirror ``-v``), where ``G(nu) = sum_tau exp(-pi a^2 (tau d)^2 / 2) c_w(tau) e^{-2 pi i nu
    tau}`` is tabulated once per axis (64 M points per period, linear interpolation). The
    cross term is a node at ``v = 0``. This is :func:`designer.spectrum.expected_welch_spectrum`
    up to the per-segment mean removal, which changes only the 3 x 3 bins around DC (the Hann
    window's DFT vanishes elsewhere), and the constant ``C0`` (common to every region of one
    bandwidth), which is left out.

    Parameters
    ----------
    segment : int
        Welch segment side ``M``, pixels.
    spacing : (dx, dy)
        Pixel spacing, noise units.
    bandwidth : float
        Kernel bandwidth ``a``, per noise unit.
    nodes_per_width : float
        Quadrature nodes per kernel width (the std of ``G`` in cycles per unit) along a
        sector's radial and angular extents (plus 2).
    """

    def __init__(
        self,
        segment: int,
        spacing: tuple[float, float],
        bandwidth: float,
        nodes_per_width: float = _NODES_PER_WIDTH,
    ) -> None:
        self.segment = size = int(segment)
        self.dx, self.dy = float(spacing[0]), float(spacing[1])
        self.bandwidth = a = float(bandwidth)
        self.nodes_per_width = float(nodes_per_width)
        self._points = 64 * size
        self._nu = np.fft.fftshift(np.fft.fftfreq(size))  # cycles per sample of each bin
        # table steps of the bins, offset by half a period (see _shifted)
        self._bin_steps = np.round(self._nu * self._points).astype(np.int64) + self._points // 2
        window = hann_window(size)
        window_corr = np.correlate(window, window, "full")
        lags = np.arange(-(size - 1), size)
        self._tables: list[FloatArray] = []
        self._extended: list[FloatArray] = []
        for step in (self.dx, self.dy):
            lagged = np.exp(-0.5 * math.pi * a * a * (lags * step) ** 2) * window_corr
            buffer = np.zeros(self._points)
            buffer[np.mod(lags, self._points)] += lagged
            table = np.fft.fft(buffer).real
            self._tables.append(np.append(table, table[:1]))  # one period and its wrap
            half = self._points // 2
            self._extended.append(np.concatenate([table[half:], table, table[: half + 2]]))
        self._extended32 = [table.astype(np.float32) for table in self._extended]
        self._scale = self.dx * self.dy / float(np.sum(window * window)) ** 2
        self._mirror = (size - np.arange(size)) % size
        bin_width = max(1.0 / (size * self.dx), 1.0 / (size * self.dy))
        self.width = math.hypot(a / (2.0 * math.sqrt(math.pi)), 0.45 * bin_width)
        """Kernel width (std of a node's spectral blob after leakage), cycles per unit."""
        self._dc = np.outer(self._lookup(1, self._nu), self._lookup(0, self._nu))

    def _lookup(self, axis: int, nu: FloatArray) -> FloatArray:
        """``G(nu)`` by linear interpolation in the table (period 1)."""
        table = self._tables[axis]
        position = np.mod(nu * self._points, self._points)
        index = np.minimum(position.astype(np.int64), self._points - 1)
        fraction = position - index
        low = table[index]
        return low + fraction * (table[index + 1] - low)

    def _shifted(self, axis: int, shifts: FloatArray, dtype: type = np.float64) -> NDArray[Any]:
        """``G(k / M - shift)`` at every bin ``k`` for an array of shifts (cycles per sample):
        shape ``shifts.shape + (M,)``. The bins are whole table steps apart (64 each), so the
        interpolation fraction is one number per shift, and the indices need no wrapping in
        the table extended by half a period on each side."""
        table = self._extended[axis] if dtype == np.float64 else self._extended32[axis]
        points = self._points
        scaled = -np.asarray(shifts, dtype=np.float64) * points
        whole = np.floor(scaled)
        fraction: NDArray[Any] = (scaled - whole)[..., None].astype(dtype)
        start = np.mod(whole.astype(np.int64), points)[..., None]
        index = start + self._bin_steps  # in [0, 2 points)
        low = table[index]
        return low + fraction * (table[index + 1] - low)

    def node_counts(self, sectors: FloatArray) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Radial and angular quadrature nodes per sector (1 for a degenerate side)."""
        radial = sectors[:, 1] - sectors[:, 0]
        arc = sectors[:, 1] * np.radians(sectors[:, 3] - sectors[:, 2])
        per_width = self.nodes_per_width / self.width
        n_f = np.where(radial > 0, 2 + np.ceil(per_width * radial), 1)
        n_t = np.where(arc > 0, 2 + np.ceil(per_width * arc), 1)
        return np.minimum(n_f, 32).astype(np.int64), np.minimum(n_t, 64).astype(np.int64)

    def spectra(
        self, sectors: ArrayLike, dtype: type = np.float64, rows: ArrayLike | None = None
    ) -> NDArray[Any]:
        """Expected Welch spectra of sectors, per unit impulse probability (``C0`` left out).

        Parameters
        ----------
        sectors : array_like, shape (K, 4)
            ``(F_min, F_max, theta_min, theta_max)``, cycles per unit and degrees, sampled
            area-uniformly (``theta_max - theta_min >= 180`` is isotropic).
        dtype : numpy float type
            Of the result (float32 halves the time of large batches).
        rows : array_like of int, optional
            Only these rows (``f_y`` indices); default all.

        Returns
        -------
        ndarray, shape (K, M, M) or (K, len(rows), M)
            Fftshifted, ``[k, i, j]`` at ``(fx[j], fy[i])`` of
            :func:`designer.spectrum.frequency_grid`.
        """
        boxes = np.atleast_2d(np.asarray(sectors, dtype=np.float64))
        n_f, n_t = self.node_counts(boxes)
        chosen = np.arange(self.segment) if rows is None else np.asarray(rows, dtype=np.int64)
        out: NDArray[Any] = np.empty((len(boxes), len(chosen), self.segment), dtype=dtype)
        dc: NDArray[Any] = self._dc[chosen].astype(dtype)
        groups: dict[tuple[int, int], list[int]] = {}
        for index, key in enumerate(zip(n_f.tolist(), n_t.tolist(), strict=True)):
            groups.setdefault(key, []).append(index)
        rate = 2.0 * math.pi / (self.bandwidth * self.bandwidth)
        for (count_f, count_t), members in groups.items():
            group = boxes[members]
            f_lo, f_hi = group[:, :1], group[:, 1:2]
            t_lo, t_hi = np.radians(group[:, 2:3]), np.radians(group[:, 3:4])
            if count_f > 1:
                x, w = gauss_legendre(count_f)
                freq = f_lo + 0.5 * (f_hi - f_lo) * (x[None, :] + 1.0)
                # area-uniform: density 2F / (F_max^2 - F_min^2) on [F_min, F_max]
                w_f = (f_hi - f_lo) * w[None, :] * freq / (f_hi * f_hi - f_lo * f_lo)
            else:
                freq, w_f = f_hi, np.ones_like(f_hi)
            if count_t > 1:
                x, w = gauss_legendre(count_t)
                theta = t_lo + 0.5 * (t_hi - t_lo) * (x[None, :] + 1.0)
                w_t = np.broadcast_to(0.5 * w[None, :], theta.shape)
            else:
                theta, w_t = 0.5 * (t_lo + t_hi), np.ones_like(t_lo)
            radius = np.repeat(freq, theta.shape[1], axis=1)
            angle = np.tile(theta, (1, freq.shape[1]))
            weight = (w_f[:, :, None] * w_t[:, None, :]).reshape(len(members), -1)
            cross = np.sum(weight * np.exp(-rate * radius * radius), axis=1)
            along_x = self._shifted(0, radius * np.cos(angle) * self.dx, dtype)  # (K, q, M)
            along_y = self._shifted(1, radius * np.sin(angle) * self.dy, dtype)
            along_y *= (0.5 * weight[:, :, None]).astype(dtype)
            # the mirror node -v: G is even, so its lookups are those of v at bins -k
            both_x = np.concatenate([along_x, along_x[:, :, self._mirror]], axis=1)
            both_y = np.concatenate(
                [along_y[:, :, chosen], along_y[:, :, self._mirror[chosen]]], axis=1
            )
            power = np.matmul(np.swapaxes(both_y, 1, 2), both_x)  # (K, rows, M): f_y, f_x
            power += cross[:, None, None].astype(dtype) * dc[None]
            out[members] = power * dtype(self._scale)
        return out


# --------------------------------------------------------------------------------------------
# The fit's target and designs


def fit_mask(size: int) -> NDArray[np.bool_]:
    """Bins the fit uses: the upper half plane (spectra are point-symmetric) without the 3 x 3
    bins around DC (changed by the per-segment mean removal and the detrending)."""
    mask = np.zeros((size, size), dtype=bool)
    centre = size // 2
    mask[centre:, :] = True
    mask[0, :] = True  # the f_y = -Nyquist row is its own mirror
    mask[centre - 1 : centre + 2, centre - 1 : centre + 2] = False
    return mask


@dataclass(frozen=True)
class Target:
    """The measured spectrum the fit matches, on the fit's bins."""

    spectrum: FloatArray  # (M, M), masked bins summing to 1
    mask: NDArray[np.bool_]
    segment: int
    spacing: tuple[float, float]
    values: FloatArray = field(repr=False)  # spectrum[mask]
    floor: float  # added under the square roots
    root: FloatArray = field(repr=False)  # sqrt(values + floor)

    @classmethod
    def of(cls, spectrum: FloatArray, segment: int, spacing: tuple[float, float]) -> Target:
        mask = fit_mask(segment)
        total = float(spectrum[mask].sum())
        normalised = spectrum / total
        values = normalised[mask]
        floor = _SQRT_FLOOR * float(values.max())
        return cls(normalised, mask, segment, spacing, values, floor, np.sqrt(values + floor))

    @property
    def bin_width(self) -> float:
        """The coarser axis's frequency step, cycles per unit."""
        return max(1.0 / (self.segment * s) for s in self.spacing)

    @property
    def nyquist(self) -> float:
        """Radius of the largest circle inside the frequency grid, cycles per unit."""
        return 0.5 / max(self.spacing)

    def model(self, bandwidth: float, nodes_per_width: float = _NODES_PER_WIDTH) -> SectorModel:
        return SectorModel(self.segment, self.spacing, bandwidth, nodes_per_width)

    def objective(self, model_values: FloatArray) -> float:
        """Sum of squared differences of the square roots (what the refinement minimises)."""
        root = np.sqrt(np.maximum(model_values, 0.0) + self.floor)
        return float(np.sum((root - self.root) ** 2))


@dataclass(frozen=True)
class Design:
    """Regions (sectors with raw weights) and a bandwidth.

    ``sectors[r] = (F_min, F_max, theta_min, theta_max)``; isotropic regions have
    ``theta = (0, 180)`` and ``isotropic[r]``. The model is ``sum_r weights[r] B_r``.
    """

    sectors: FloatArray
    weights: FloatArray
    bandwidth: float
    isotropic: tuple[bool, ...]
    objective: float = math.inf
    points: tuple[tuple[bool, bool], ...] | None = None
    """Per region, whether its frequency and its orientation are single values (kept so by the
    refinement); None: neither, for every region."""

    def __len__(self) -> int:
        return len(self.weights)

    def point(self, region: int) -> tuple[bool, bool]:
        return (False, False) if self.points is None else self.points[region]

    def subset(self, keep: Sequence[int]) -> Design:
        keep = list(keep)
        return Design(
            self.sectors[keep],
            self.weights[keep],
            self.bandwidth,
            tuple(self.isotropic[i] for i in keep),
            points=tuple(self.point(i) for i in keep),
        )


def nnls_gram(gram: FloatArray, rhs: FloatArray) -> FloatArray:
    """``argmin_{c >= 0} c^T G c - 2 rhs^T c`` (NNLS on the Cholesky factor of ``G``)."""
    count = len(rhs)
    ridge = 1e-10 * float(np.trace(gram)) / max(count, 1) + 1e-300
    factor = np.linalg.cholesky(gram + ridge * np.eye(count))
    solution, _ = optimize.nnls(factor.T, np.linalg.solve(factor, rhs), maxiter=50 * count + 50)
    return np.asarray(solution, dtype=np.float64)


def linear_weights(target: Target, values: FloatArray) -> FloatArray:
    """Non-negative least-squares weights of model spectra (R, P) against the target."""
    return nnls_gram(values @ values.T, values @ target.values)
