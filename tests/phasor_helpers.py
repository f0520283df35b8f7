"""The CPU/GPU parity rule of phasor values (not a test module; see tests/gpu/test_gpu_phasor.py).

The GPU sums ``Z`` in float32, so ``Z / sigma`` agrees with the reference to an absolute
``eps`` per component; that moves ``arg Z`` by at most ``eps / |Z / sigma|``. A continuous
profile's value then moves by at most its slope (:data:`SLOPE`) times that angle; square and
sawtooth jump (:data:`JUMPS`), so their values are compared only where the reference's
``arg Z`` is farther than twice that angle from every jump.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

SLOPE = {"sine": 1.0, "square": 0.0, "triangle": 2 / math.pi, "sawtooth": 1 / math.pi}
"""Largest |d value / d arg Z| of each profile away from its jumps."""

JUMPS = {"sine": (), "square": (0.0, math.pi), "triangle": (), "sawtooth": (math.pi,)}
"""Angles (radians, modulo 2 pi) where each profile jumps."""


def _jump_distance(angle: NDArray[np.float64], jumps: tuple[float, ...]) -> NDArray[np.float64]:
    """Circular distance (radians) from ``angle`` to the nearest of ``jumps`` (inf if none)."""
    distance = np.full(angle.shape, np.inf)
    for jump in jumps:
        distance = np.minimum(distance, np.abs(np.angle(np.exp(1j * (angle - jump)))))
    return distance


def check_value_parity(
    value: NDArray[np.float32],
    reference_value: NDArray[np.float32],
    reference_phase: NDArray[np.float32],
    reference_intensity: NDArray[np.float32],
    profile: str,
    eps: float,
) -> float:
    """Assert the parity rule for phasor values; return the fraction of points compared.

    Parameters
    ----------
    value : ndarray of float32
        The values under test (the GPU's).
    reference_value, reference_phase, reference_intensity : ndarray of float32, same shape
        The reference's value, phase and intensity channels.
    profile : str
    eps : float
        The bound of the error of ``Z / sigma`` per component.
    """
    intensity = reference_intensity.astype(np.float64)
    allowed = eps / np.maximum(intensity, 1e-30)  # radians
    angle = 2 * math.pi * (reference_phase.astype(np.float64) - 0.5)
    comparable = _jump_distance(angle, JUMPS[profile]) > 2 * allowed
    error = np.abs(value.astype(np.float64) - reference_value.astype(np.float64))
    excess = error - (SLOPE[profile] * allowed + 1e-6)
    worst = float(np.max(excess[comparable], initial=-np.inf))
    assert worst <= 0.0, f"{profile}: values differ by {worst:.3g} beyond the bound"
    return float(np.mean(comparable))
