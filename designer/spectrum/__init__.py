r"""Power spectra of Gabor noise: analytic (from a spec) and measured (from an image).

Conventions
-----------
- Frequencies are in **cycles per noise unit**. An image of shape ``(H, W)`` sampled with pixel
  spacing ``(dx, dy)`` noise units has the fftshifted axes ``fx = fftfreq(W, dx)`` and
  ``fy = fftfreq(H, dy)`` (:func:`frequency_grid`), both increasing.
- A spectrum array ``S`` has shape ``(len(fy), len(fx))`` and ``S[i, j]`` is the power at
  ``(fx[j], fy[i])``: **fy increases with the row index** (show it with ``origin="lower"``).
  Image rows run *down* (contract: row 0 is the top, ``y = y1 - (r + 0.5) dy``), so
  :func:`measured_spectrum` flips the rows before transforming; a noise whose impulses all have
  orientation ``theta`` (counter-clockwise from +x) then peaks at ``(F cos theta, F sin theta)``
  and ``-(F cos theta, F sin theta)``.
- Spectra are power spectral *densities*: noise-unit² per (cycle/unit)², so that
  ``S.sum() * dfx * dfy`` is the variance (~1 for the normalised noise).

Analytic spectrum
-----------------
For the contract's kernel (K = 1) and a Poisson process of density ``lambda`` with weights
``w ~ U[-1, 1]``, the spectrum is ``S(f) = lambda (1/3) E[|G(f)|^2]`` with
``G(f) = (exp(-pi |f - F w|^2 / a^2) + exp(-pi |f + F w|^2 / a^2)) / (2 a^2)``, i.e.

.. math:: S(f) = \frac{\lambda}{3} \frac{c_D}{a^2}
          E\left[e^{-2\pi|f - v|^2/a^2} + e^{-2\pi|f + v|^2/a^2}
          + 2 e^{-2\pi(|f|^2 + F^2)/a^2}\right],
          \qquad c_D = \tfrac12 (2a^2)^{-D/2},

where ``v = F w`` (2D). For a 2D slice of solid noise (D = 3) the slice spectrum is the
projection of the 3D spectrum along ``f_z``, which has the same form with ``v = F w_perp``, the
direction projected onto the slice plane (``w_perp = cos(phi) (cos theta, sin theta)``), while
the cross term keeps the full ``F``. The expectation runs over the region mixture, ``(F, theta
[, phi])`` area-uniform in each region, by quadrature (:func:`_quadrature`). The matching
autocorrelation (the inverse transform) is

.. math:: R(d) = \frac{\lambda}{3} c_D e^{-\pi a^2 |d|^2 / 2}
          E\left[\cos(2\pi \langle v, d\rangle) + e^{-2\pi F^2/a^2}\right].

Both use the untruncated kernel; truncation at ``t = 0.05`` changes the spectrum by well under
1 % of its mass (the ``t^2`` envelope tail).

Measured spectrum and the fidelity score
----------------------------------------
:func:`measured_spectrum` is a Welch estimate: Hann-windowed segments (default 64 x 64 pixels,
50 % overlap on both axes, mean removed per segment), averaged periodograms. Its *expectation*
is not the analytic spectrum itself but the spectrum smoothed by the window's spectral kernel
(leakage), periodised by sampling (aliasing) and depressed at DC by the mean removal.
:func:`expected_welch_spectrum` computes that expectation exactly (up to the kernel
truncation) in the lag domain, from the analytic autocorrelation: the sampled autocorrelation
carries the aliasing, the window's autocorrelation the leakage, and the mean removal is a
linear operator whose effect on the second moments is computed in closed form. A correct noise
therefore differs from it only by the estimator's random error.

:func:`fidelity` is the total-variation distance between two spectra, each normalised to sum 1
over the grid: ``0.5 * sum |p - q|``, 0 for identical shapes, 1 for disjoint supports. It
compares shape only (not scale). :func:`spectrum_report` scores a render against its own spec;
read the score as follows (default 64-pixel segments; measured over 20 seeds of each of 7
specs, see :data:`FIDELITY_THRESHOLD`):

- a *correct* noise scores about 0.06 at 256 x 256 (range 0.03 - 0.09), 0.03 at 512 x 512
  (0.016 - 0.052), 0.015 - 0.03 at 1024 x 1024: the Welch estimate's relative error per bin is
  ~``1 / sqrt(K)`` for ``K`` segments, and the score is a power-weighted mean of it, so it
  depends on the image size much more than on the spec;
- a *wrong* theory scores far higher: 0.36 - 0.81 for frequencies off by a factor 1.3, 0.26 -
  0.97 for an orientation off by 30 degrees, 0.10 - 0.46 for a bandwidth off by a factor 2;
  small errors (F x 1.1, 10 degrees, a x 1.3) give 0.03 - 0.56, i.e. are caught only where they
  move the spectrum by more than its width;
- below :data:`FIDELITY_THRESHOLD` (0.15) the spectrum "matches theory".

The verdict needs at least 256 x 256 pixels with 64-pixel segments: at 128 x 128 a correct
noise scores 0.09 - 0.19 (pass ``segment=32`` there: 0.02 - 0.08). Changes that barely alter the
spectrum's shape cannot be seen: scaling the frequencies of a low-pass band ``[0, F]`` with
``F < a`` (0.08 - 0.14), or the bandwidth of an isotropic solid slice, whose spectrum is already
a broad disc (0.10 - 0.12 for a x 2).

Modules
-------
:mod:`~designer.spectrum.analytic` (frequency grids, the quadrature over the regions, the
analytic spectrum), :mod:`~designer.spectrum.correlation` (autocorrelation, filtered
variance), :mod:`~designer.spectrum.welch` (expected and measured Welch spectra),
:mod:`~designer.spectrum.profiles` (radial and angular profiles, orientation, anisotropy) and
:mod:`~designer.spectrum.report` (the fidelity score, the spectrum report, display extents).
The public names are re-exported here: ``from designer.spectrum import fidelity``.
"""

from __future__ import annotations

from .analytic import analytic_spectrum, frequency_grid
from .correlation import analytic_autocorrelation, filtered_variance
from .local import (
    LOCAL_PIXELS,
    LOCAL_POINTS,
    LocalCheck,
    calm_windows,
    local_check,
    local_fidelity,
    render_window,
    window_spread,
)
from .profiles import (
    angular_profile,
    dominant_orientation,
    mean_radial_frequency,
    radial_profile,
    spectral_anisotropy,
)
from .report import (
    FIDELITY_THRESHOLD,
    PHASOR_NOTE,
    SpectrumReport,
    display_extent,
    display_limits,
    fidelity,
    spectrum_report,
)
from .temporal import frame_correlation, loop_speed_distribution, phase_correlation
from .welch import DEFAULT_SEGMENT, expected_welch_spectrum, measured_spectrum

__all__ = [
    "DEFAULT_SEGMENT",
    "FIDELITY_THRESHOLD",
    "LOCAL_PIXELS",
    "LOCAL_POINTS",
    "PHASOR_NOTE",
    "LocalCheck",
    "SpectrumReport",
    "analytic_autocorrelation",
    "analytic_spectrum",
    "angular_profile",
    "calm_windows",
    "display_extent",
    "display_limits",
    "dominant_orientation",
    "expected_welch_spectrum",
    "fidelity",
    "filtered_variance",
    "frame_correlation",
    "frequency_grid",
    "local_check",
    "local_fidelity",
    "loop_speed_distribution",
    "mean_radial_frequency",
    "measured_spectrum",
    "phase_correlation",
    "radial_profile",
    "render_window",
    "spectral_anisotropy",
    "spectrum_report",
    "window_spread",
]
