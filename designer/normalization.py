r"""Analytic variance of sparse Gabor noise, so every output has unit variance.

For the kernel :math:`g(x) = e^{-\pi a^2 |x|^2} \cos(2\pi F \langle x, \omega\rangle)` and a
Poisson process of density :math:`\lambda` with weights :math:`w \sim U[-1, 1]`
(:math:`E[w^2] = 1/3`), Campbell's theorem gives

.. math:: \sigma^2 = \frac{\lambda}{3} E_{F,\omega}\left[\int g(x)^2 \, dx\right].

Writing :math:`\cos^2 u = (1 + \cos 2u) / 2`,

.. math:: \int g^2 = \tfrac12 \int e^{-2\pi a^2 |x|^2} dx
                     + \tfrac12 \int e^{-2\pi a^2 |x|^2} \cos(4\pi F \langle x,\omega\rangle) dx.

Untruncated (the contract's formula), both integrals are Gaussian Fourier transforms:
2D :math:`(1 + e^{-2\pi F^2/a^2}) / (4 a^2)`, 3D :math:`(1 + e^{-2\pi F^2/a^2}) / (4\sqrt2 a^3)`.

Truncated at radius :math:`r` (what is actually rendered), with :math:`e^{-2\pi a^2 r^2} = t^2`:

- first term: 2D :math:`(1 - t^2) / (4 a^2)`; 3D :math:`\frac12 \int_0^r e^{-2\pi a^2\rho^2}
  4\pi\rho^2 d\rho` (closed form with erf);
- second term: 2D :math:`\frac12 \int_0^r e^{-2\pi a^2 \rho^2} J_0(4\pi F\rho) 2\pi\rho\,d\rho`,
  3D :math:`\frac12 \int_0^r e^{-2\pi a^2 \rho^2} \frac{\sin(4\pi F\rho)}{4\pi F\rho}
  4\pi\rho^2 d\rho` (the angular average of the cosine), by Gauss-Legendre quadrature with
  enough nodes per oscillation that the result is exact to ~1e-12 relative.

The expectation over F runs over the region mixture: region i with probability
``weight_i / sum(weights)`` and :math:`F^2 \sim U[F_{min}^2, F_{max}^2]` (area-uniform); the
direction does not enter (the integrals are rotation invariant). Over a band the average of
the oscillating factor has a closed form (``_band_energy``), so the truncated second term is
one radial quadrature per region.

Surface noise (setup-free, Lagae et al. 2009, section 5): the impulses are the solid noise's 3D
Poisson process; at a shaded point with unit normal :math:`n` each kernel keeps its 3D envelope
:math:`e^{-\pi a^2 |d|^2}` (:math:`|d| < r`) and oscillates along its direction projected into
the tangent plane and renormalised, :math:`u = (\omega - \langle\omega,n\rangle n) /
|\omega - \langle\omega,n\rangle n|`, with the same frequency F. For a fixed point and
normal, Campbell's theorem gives :math:`\sigma^2 = \lambda_{3D} E[w^2] E[\int_{|d|<r}
e^{-2\pi a^2|d|^2} \cos^2(2\pi F\langle d, u\rangle) d^3d]`, and because :math:`u` is a unit
vector and the integral is rotation invariant, it equals the solid-noise kernel energy for
every impulse whatever :math:`n` is. So surface noise has *exactly* the solid-noise variance,
on any surface (sphere, plane, mesh), with no scale factor; the tests measure it on a plane
and a sphere.

We normalise by the *truncated* variance (exact for what is rendered); the contract's
untruncated value is ``contract_variance`` and differs by well under 1 % at t = 0.05.
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy import special

if TYPE_CHECKING:
    from .spec import NoiseSpec

__all__ = [
    "contract_variance",
    "gauss_legendre",
    "impulse_density",
    "kernel_energy",
    "kernel_radius",
    "noise_sigma",
    "noise_variance",
]

_F_NODES = 48
_MAX_PERIODS = 160.0  # kernel_energy: past this many periods across 2 r, the closed form
_RHO_NODE_STEP = 64  # the radial rule of kernel_energy has a multiple of this many nodes


@functools.lru_cache(maxsize=64)
def gauss_legendre(count: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Gauss-Legendre nodes and weights on [-1, 1] (cached: solving them costs ~1 ms each).

    Parameters
    ----------
    count : int
        Number of nodes.

    Returns
    -------
    nodes, weights : ndarray of float64, shape (count,)
    """
    nodes, weights = np.polynomial.legendre.leggauss(count)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def kernel_radius(bandwidth: float, truncation: float) -> float:
    """Truncation radius ``r = sqrt(-ln t / pi) / a`` in noise units.

    Parameters
    ----------
    bandwidth : float
        ``a``, per noise unit, > 0.
    truncation : float
        ``t`` in (0, 0.5]: the envelope value where the kernel is cut.

    Returns
    -------
    radius : float
        Noise units; the envelope ``exp(-pi a^2 r^2)`` equals ``t`` there.
    """
    return math.sqrt(-math.log(truncation) / math.pi) / bandwidth


def _dims(spec: NoiseSpec) -> int:
    if spec.dimension == "2d":
        return 2
    return 3  # solid and surface noise share the 3D impulse process and kernel energy


def impulse_density(spec: NoiseSpec) -> float:
    """Poisson density ``lambda``: ``n / (pi r^2)`` in 2D, ``n / (4/3 pi r^3)`` in 3D.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    density : float
        Impulses per square (2D) or cubic (3D) noise unit.
    """
    radius = kernel_radius(spec.kernel.bandwidth, spec.kernel.truncation)
    impulses = spec.kernel.impulses_per_kernel
    if _dims(spec) == 2:
        return impulses / (math.pi * radius**2)
    return impulses / (4.0 / 3.0 * math.pi * radius**3)


def kernel_energy(
    frequency: NDArray[np.float64], bandwidth: float, truncation: float | None, dims: int
) -> NDArray[np.float64]:
    """``integral of g(x)^2 dx`` for kernels of the given frequencies.

    Parameters
    ----------
    frequency : ndarray of float, shape (M,)
        Kernel frequencies F, cycles per noise unit.
    bandwidth : float
        ``a``, per noise unit.
    truncation : float or None
        ``t``; None means the untruncated kernel.
    dims : {2, 3}

    Returns
    -------
    energy : ndarray of float64, shape (M,)
        Noise units^dims.
    """
    frequency = np.asarray(frequency, dtype=np.float64)
    a = bandwidth
    gauss = 1.0 / (2 * a**2) if dims == 2 else 1.0 / (2 * a**2) ** 1.5
    if truncation is None:
        return 0.5 * gauss * (1.0 + np.exp(-2 * math.pi * frequency**2 / a**2))
    # Kernels of many periods across their radius: the oscillating half of the integrand
    # needs ~24 nodes per period, so past _MAX_PERIODS it takes the untruncated closed form
    # (exp(-2 pi F^2 / a^2) / (2 a^2)^(d/2), below e^-400 there); the truncation changes it by
    # at most ~t^2 / (pi F r) of the first half, under 1e-5 at t = 0.05.
    radius = math.sqrt(-math.log(truncation) / math.pi) / a
    many = 2.0 * frequency * radius > _MAX_PERIODS
    if np.any(many):
        energy = np.empty_like(frequency)
        few = ~many
        if np.any(few):
            energy[few] = kernel_energy(frequency[few], a, truncation, dims)
        first = float(np.sum(_radial_rule(0.0, a, truncation, dims)[1]))  # no oscillation
        energy[many] = 0.5 * (first + gauss * np.exp(-2 * math.pi * frequency[many] ** 2 / a**2))
        return energy
    rho, radial = _radial_rule(float(np.max(frequency, initial=0.0)), a, truncation, dims)
    argument = 4 * math.pi * frequency[:, None] * rho[None, :]
    if dims == 2:
        oscillation = special.j0(argument)
    else:
        oscillation = np.sinc(argument / math.pi)
    first = float(np.sum(radial))
    second = (oscillation * radial[None, :]).sum(axis=1)
    return 0.5 * (first + second)


def _radial_rule(
    max_frequency: float, bandwidth: float, truncation: float, dims: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Nodes ``rho`` on ``[0, r]`` and weights times ``e^{-2 pi a^2 rho^2}`` times the shell.

    24 nodes per oscillation of the Bessel/sinc factor at ``max_frequency``, the count rounded
    up to a multiple of ``_RHO_NODE_STEP`` so that specs of nearby frequencies (every frame of
    a GUI drag) share one cached rule instead of solving a new one each (~10-30 ms for a few
    hundred nodes); more nodes only make the integral more exact.
    """
    a = bandwidth
    radius = math.sqrt(-math.log(truncation) / math.pi) / a
    periods = 2.0 * max_frequency * radius
    count = int(96 + 24 * periods)
    nodes, quad_weights = gauss_legendre(-(-count // _RHO_NODE_STEP) * _RHO_NODE_STEP)
    rho = 0.5 * radius * (nodes + 1.0)
    shell = 2 * math.pi * rho if dims == 2 else 4 * math.pi * rho**2
    radial = 0.5 * radius * quad_weights * np.exp(-2 * math.pi * a**2 * rho**2) * shell
    return rho, radial


@functools.lru_cache(maxsize=256)
def _band_energy(
    f_min: float, f_max: float, bandwidth: float, truncation: float | None, dims: int
) -> float:
    """``E_F[integral g^2]`` for ``F^2 ~ U[f_min^2, f_max^2]`` (``F = f_min`` when equal).

    Truncated, the average over F of the oscillation factor has a closed form (``F^2``
    uniform is ``F dF`` on ``[f_min, f_max]``): with ``k = 4 pi rho``,

    - 2D: ``E[J0(k F)] = 2 (f_max J1(k f_max) - f_min J1(k f_min)) / (k (f_max^2 - f_min^2))``
      (``x J1(x)`` is the antiderivative of ``x J0(x)``);
    - 3D: ``E[sin(k F) / (k F)] = 4 sin(k (f_max + f_min) / 2) sin(k (f_max - f_min) / 2)
      / (k^2 (f_max^2 - f_min^2))`` (``cos a - cos b`` as a product: no cancellation),

    so one radial rule does the whole band (a Gauss-Legendre rule in ``F^2`` needed 48 Bessel
    rows). For a band narrower than ``1e-3 f_max`` the 2D difference would cancel, and there
    (as for the untruncated kernel) the ``F^2`` rule is used. Cached: a drag that turns a
    region, or edits one of several, recomputes only what changed.
    """
    narrow = f_max - f_min <= 1e-3 * f_max
    if truncation is not None and not narrow:
        # past _MAX_PERIODS across 2 r the oscillating half takes the closed form (see
        # kernel_energy): split the band there, by its share of the F^2 measure
        radius = math.sqrt(-math.log(truncation) / math.pi) / bandwidth
        f_cut = _MAX_PERIODS / (2.0 * radius)
        if f_max > f_cut:
            if f_min >= f_cut:
                nodes, quad_weights = gauss_legendre(_F_NODES)
                frequencies = np.sqrt(f_min**2 + 0.5 * (nodes + 1.0) * (f_max**2 - f_min**2))
                energy = kernel_energy(frequencies, bandwidth, truncation, dims)
                return float(np.sum(0.5 * quad_weights * energy))
            low = (f_cut**2 - f_min**2) / (f_max**2 - f_min**2)
            return low * _band_energy(f_min, f_cut, bandwidth, truncation, dims) + (
                1.0 - low
            ) * _band_energy(f_cut, f_max, bandwidth, truncation, dims)
    if truncation is None or narrow:
        if f_min == f_max:
            frequencies = np.array([f_min], dtype=np.float64)
            node_weights = np.array([1.0])
        else:  # F^2 uniform on [f_min^2, f_max^2]: Gauss-Legendre in F^2
            nodes, quad_weights = gauss_legendre(_F_NODES)
            f2 = f_min**2 + 0.5 * (nodes + 1.0) * (f_max**2 - f_min**2)
            frequencies = np.sqrt(f2)
            node_weights = 0.5 * quad_weights
        energy = kernel_energy(frequencies, bandwidth, truncation, dims)
        return float(np.sum(node_weights * energy))
    rho, radial = _radial_rule(f_max, bandwidth, truncation, dims)
    k = 4 * math.pi * rho
    band = f_max**2 - f_min**2
    if dims == 2:
        mean = 2 * (f_max * special.j1(k * f_max) - f_min * special.j1(k * f_min)) / (k * band)
    else:
        mean = 4 * np.sin(0.5 * k * (f_max + f_min)) * np.sin(0.5 * k * (f_max - f_min))
        mean /= k**2 * band
    return 0.5 * float(np.sum(radial) + np.sum(radial * mean))


def _mixture_energy(spec: NoiseSpec, truncated: bool) -> float:
    """``E_F[integral g^2]`` over the region mixture."""
    dims = _dims(spec)
    kernel = spec.kernel
    weights = np.array([region.weight for region in spec.regions], dtype=np.float64)
    probabilities = weights / weights.sum()
    truncation = kernel.truncation if truncated else None
    total = 0.0
    for probability, region in zip(probabilities, spec.regions, strict=True):
        if probability == 0.0:
            continue
        f_min, f_max = (float(f) for f in region.frequency)
        energy = _band_energy(f_min, f_max, float(kernel.bandwidth), truncation, dims)
        total += probability * energy
    return total


def noise_variance(spec: NoiseSpec) -> float:
    """Variance of the un-normalised noise ``N`` with the truncated kernel (what is rendered).

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    variance : float
    """
    return impulse_density(spec) / 3.0 * _mixture_energy(spec, truncated=True)


def contract_variance(spec: NoiseSpec) -> float:
    """The contract's untruncated closed form of ``sigma^2`` (for comparison).

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    float
        ``sigma^2`` of the untruncated kernel (dimensionless).
    """
    return impulse_density(spec) / 3.0 * _mixture_energy(spec, truncated=False)


def noise_sigma(spec: NoiseSpec) -> float:
    """``sigma`` such that ``N / sigma`` has unit variance.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    float
        The square root of :func:`noise_variance`.
    """
    return math.sqrt(noise_variance(spec))
