r"""Temporal correlation of animated noise (spec version 4, ``animation``): the theory.

With phase speeds ``nu_i = v u_i`` (``u_i ~ U[-1, 1]``, independent of everything else) the
frames ``t`` and ``t + tau`` of the noise at a fixed point have the correlation

.. math:: \rho(\tau) = E[\cos(2 \pi \nu \tau)] \, R(-\mathrm{drift}\,\tau),

up to the ``exp(-2 pi F^2 / a^2)`` term of the autocorrelation (the product of the two kernels'
"cross" terms, whose phase also turns with ``nu``; ``docs/ALGORITHM.md``, "Animation"), where
``R`` is the normalised spatial autocorrelation
(:func:`~designer.spectrum.analytic_autocorrelation`)
at the drift's displacement. Without a loop ``E[cos(2 pi nu tau)] = sin(2 pi v tau) / (2 pi v
tau)``; with ``loop = T`` each ``nu_i`` is ``k_i / T`` with ``k_i = floor(v T u_i + 1/2)``, so
the expectation is ``sum_k P(k) cos(2 pi k tau / T)``, ``P(k)`` the length of ``{u in [-1, 1):
floor(v T u + 1/2) = k}`` over 2 (``1 / (2 v T)`` inside, less at the two ends), which is
periodic in ``tau`` with period ``T``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..animation import motion_of
from .correlation import analytic_autocorrelation

if TYPE_CHECKING:
    from ..spec import NoiseSpec

__all__ = ["frame_correlation", "loop_speed_distribution", "phase_correlation"]


def loop_speed_distribution(
    phase_speed: float, loop: float
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """The distribution of the rounded speeds ``k_i = floor(v T u_i + 1/2)`` of a loop.

    Parameters
    ----------
    phase_speed : float
        ``v`` >= 0, cycles per second.
    loop : float
        ``T`` > 0, seconds.

    Returns
    -------
    k : ndarray of int64, shape (K,)
        Every integer the rounding can give, increasing (``nu = k / T``).
    probability : ndarray of float64, shape (K,)
        ``P(k)`` for ``u ~ U[-1, 1)``; sums to 1.
    """
    if not (math.isfinite(phase_speed) and phase_speed >= 0):
        raise ValueError(f"phase_speed: {phase_speed} is out of range; allowed: >= 0")
    if not (math.isfinite(loop) and loop > 0):
        raise ValueError(f"loop: {loop} is out of range; allowed: > 0")
    cycles = float(np.float32(phase_speed * loop))  # as designer.animation rounds it
    if cycles == 0.0:
        return np.zeros(1, dtype=np.int64), np.ones(1)
    low = math.floor(-cycles + 0.5)
    high = math.floor(cycles + 0.5)
    k = np.arange(low, high + 1, dtype=np.int64)
    start = np.maximum((k - 0.5) / cycles, -1.0)
    end = np.minimum((k + 0.5) / cycles, 1.0)
    probability = np.maximum(end - start, 0.0) / 2.0
    keep = probability > 0
    return k[keep], probability[keep]


def phase_correlation(
    phase_speed: float, lags: ArrayLike, loop: float | None = None
) -> NDArray[np.float64]:
    """``E[cos(2 pi nu tau)]``: the correlation the phase speeds alone give frames ``tau`` apart.

    Parameters
    ----------
    phase_speed : float
        ``v`` >= 0, cycles per second.
    lags : array_like of float
        ``tau``, seconds.
    loop : float, optional
        ``T``, seconds: the rounded speeds of a loop (:func:`loop_speed_distribution`).

    Returns
    -------
    rho : ndarray of float64, same shape as ``lags``
        ``sin(2 pi v tau) / (2 pi v tau)`` (1 at ``tau = 0`` or ``v = 0``), or with a loop
        ``sum_k P(k) cos(2 pi k tau / T)`` (periodic with period ``T``).
    """
    tau = np.asarray(lags, dtype=np.float64)
    if loop is not None:
        k, probability = loop_speed_distribution(phase_speed, loop)
        angle = 2.0 * math.pi * tau[..., None] * k / loop
        return np.asarray(np.cos(angle) @ probability, dtype=np.float64)
    if not (math.isfinite(phase_speed) and phase_speed >= 0):
        raise ValueError(f"phase_speed: {phase_speed} is out of range; allowed: >= 0")
    return np.asarray(np.sinc(2.0 * phase_speed * tau), dtype=np.float64)


def frame_correlation(spec: NoiseSpec, lags: ArrayLike) -> NDArray[np.float64]:
    """The theory's ``E[n(x, t) n(x, t + tau)]`` of a spec, up to the ``exp(-2 pi F^2/a^2)``
    term: :func:`phase_correlation` times the spatial autocorrelation at the drift.

    Parameters
    ----------
    spec : NoiseSpec
        Its ``animation`` (a still spec gives 1 at every lag) and, for the drift, its design
        (:func:`~designer.spectrum.analytic_autocorrelation`, normalised).
    lags : array_like of float, shape (L,)
        ``tau``, seconds.

    Returns
    -------
    rho : ndarray of float64, shape (L,)
    """
    tau = np.asarray(lags, dtype=np.float64).ravel()
    period = spec.view.period if spec.view.periodic else None
    motion = motion_of(spec, period)
    if motion is None:
        return np.ones(len(tau))
    rho = phase_correlation(motion.phase_speed, tau, motion.loop)
    if motion.drift != (0.0, 0.0):
        spatial = np.array(
            [
                analytic_autocorrelation(spec, [-motion.drift[0] * lag], [-motion.drift[1] * lag])[
                    0, 0
                ]
                for lag in tau
            ]
        )
        rho = rho * spatial
    return np.asarray(rho, dtype=np.float64)
