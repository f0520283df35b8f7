"""sigma's kernel-energy quadrature (``designer.normalization``): exact enough, and cheap when
the design changes a little every frame (a GUI drag)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special

from designer.normalization import gauss_legendre, kernel_energy


def _energy_dense(frequency: float, bandwidth: float, truncation: float) -> float:
    """``integral of g^2`` over the truncated disc by a 2000-node rule (2D), for reference
    (scipy's Legendre roots: a method independent of the one under test)."""
    radius = math.sqrt(-math.log(truncation) / math.pi) / bandwidth
    nodes, weights = special.roots_legendre(2000)
    rho = 0.5 * radius * (nodes + 1.0)
    weights = 0.5 * radius * weights
    shell = 2 * math.pi * rho * np.exp(-2 * math.pi * bandwidth**2 * rho**2)
    bessel = special.j0(4 * math.pi * frequency * rho)
    return float(0.5 * np.sum(weights * shell * (1.0 + bessel)))


def test_kernel_energy_matches_a_dense_rule() -> None:
    """Tolerance 1e-12 relative: the rule resolves the J0 oscillations with >= 24 nodes each,
    so it is exact to rounding; a wrong node count or scaling would miss by far more."""
    frequencies = np.array([0.0, 3.0, 24.0, 31.7, 45.0])
    computed = kernel_energy(frequencies, 16.0, 0.05, 2)
    expected = [_energy_dense(float(f), 16.0, 0.05) for f in frequencies]
    np.testing.assert_allclose(computed, expected, rtol=1e-12, atol=0.0)


def test_nearby_frequencies_share_one_cached_rule() -> None:
    """A drag moves F by a little every frame; each new node count cost a new Gauss-Legendre
    solve (~10-30 ms, the drag's slowest frames). Sweeping F over 24 .. 40 in 161 steps (a
    = 16) must need at most 3 rules (the count is rounded up to a multiple of 64; unrounded it
    needed 46)."""
    gauss_legendre.cache_clear()
    for frequency in np.linspace(24.0, 40.0, 161):
        kernel_energy(np.array([frequency]), 16.0, 0.05, 2)
    assert gauss_legendre.cache_info().misses <= 3


def _band_dense(
    f_min: float, f_max: float, bandwidth: float, truncation: float, dims: int
) -> float:
    """``E_F[integral g^2]`` for ``F^2 ~ U[f_min^2, f_max^2]`` by a 200 x 1000 product rule
    (scipy's Legendre roots in ``F^2`` and in ``rho``): the double integral done the slow way."""
    radius = math.sqrt(-math.log(truncation) / math.pi) / bandwidth
    nodes, weights = special.roots_legendre(1000)
    rho = 0.5 * radius * (nodes + 1.0)
    radial = 0.5 * radius * weights * np.exp(-2 * math.pi * bandwidth**2 * rho**2)
    radial *= 2 * math.pi * rho if dims == 2 else 4 * math.pi * rho**2
    f_nodes, f_weights = special.roots_legendre(200)
    frequency = np.sqrt(f_min**2 + 0.5 * (f_nodes + 1.0) * (f_max**2 - f_min**2))
    argument = 4 * math.pi * frequency[:, None] * rho[None, :]
    factor = special.j0(argument) if dims == 2 else np.sinc(argument / math.pi)
    energy = 0.5 * (radial.sum() + (factor * radial[None, :]).sum(axis=1))
    return float(np.sum(0.5 * f_weights * energy))


def test_band_average_closed_form_matches_a_double_quadrature() -> None:
    """The F-average of the Bessel (2D) / sinc (3D) factor is done in closed form; against the
    product rule it must agree to 1e-12 relative for wide, narrow (the 2D form falls back to
    a rule there), zero-based and single-frequency bands. A wrong antiderivative or a missing
    factor 2 misses by percent."""
    from designer.normalization import _band_energy

    for dims in (2, 3):
        for f_min, f_max in ((24.0, 32.0), (0.0, 40.0), (10.0, 10.004), (5.0, 5.0), (1.0, 60.0)):
            computed = _band_energy(f_min, f_max, 16.0, 0.05, dims)
            expected = _band_dense(f_min, f_max, 16.0, 0.05, dims)
            assert computed == pytest.approx(expected, rel=1e-12, abs=0.0), (dims, f_min, f_max)
