"""The fidelity score, the spectrum report of an image against its spec and the extents
spectra are shown with (see :mod:`designer.spectrum`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .analytic import FloatArray
from .profiles import dominant_orientation, mean_radial_frequency, spectral_anisotropy
from .welch import DEFAULT_SEGMENT, expected_welch_spectrum, measured_spectrum

if TYPE_CHECKING:
    from ..spec import NoiseSpec

PHASOR_NOTE = "phasor output: no verdict (the analytic spectrum is the Gabor noise's, Re Z)"
"""What a spectrum report of a phasor output says instead of a verdict."""

FIDELITY_THRESHOLD = 0.15
"""Largest :func:`fidelity` score (TV distance) for which a measured spectrum "matches theory".

Calibration (``python tests/test_statistics.py`` reproduces it): Welch spectra with 64-pixel
segments of renders of 7 specs (isotropic band, one direction, two-region mixture, low-pass
band, isotropic solid slice, solid slice of a sector and elevation band, Lagae's 2009 demo),
20 seeds each, scored against :func:`expected_welch_spectrum` of the right and of wrong specs:

==================  ======================  ======================
theory              256 x 256               512 x 512
==================  ======================  ======================
correct             0.032 - 0.086           0.016 - 0.052
frequency x 1.3     0.36 - 0.81 (a)         0.36 - 0.80 (a)
rotated 30 degrees  0.27 - 0.97 (b)         0.26 - 0.97 (b)
bandwidth x 2       0.11 - 0.46             0.10 - 0.46
==================  ======================  ======================

(a) except the low-pass band [0, 4] with a = 8, whose shape hardly changes: 0.08 - 0.14.
(b) anisotropic specs only.

The worst correct score at 256 x 256 (0.086, Lagae's demo, whose seed-to-seed spread is 0.017;
the other specs spread by <= 0.008) is ~4 of its standard deviations below 0.15, and the gross
mismatches score >= 0.26, so 0.15 separates them for images of 256 x 256 or more.
"""


def fidelity(measured: ArrayLike, analytic: ArrayLike) -> float:
    """Total-variation distance between two spectra on the same grid.

    Parameters
    ----------
    measured, analytic : array_like of float, same shape
        Non-negative spectra (any scale); each is normalised to sum 1.

    Returns
    -------
    distance : float
        ``0.5 * sum |p - q|`` in [0, 1]: 0 for identical shapes, 1 for disjoint supports.
        Compare with :data:`FIDELITY_THRESHOLD`.
    """
    p = np.asarray(measured, dtype=np.float64)
    q = np.asarray(analytic, dtype=np.float64)
    if p.shape != q.shape:
        raise ValueError(f"spectra have different shapes: {p.shape} and {q.shape}")
    if np.any(p < 0) or np.any(q < 0) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(q))):
        raise ValueError("spectra must be finite and non-negative")
    sum_p, sum_q = float(p.sum()), float(q.sum())
    if sum_p <= 0 or sum_q <= 0:
        raise ValueError("spectra must have positive total power")
    return float(0.5 * np.sum(np.abs(p / sum_p - q / sum_q)))


@dataclass(frozen=True)
class SpectrumReport:
    """Measured vs analytic spectrum of one image (see :func:`spectrum_report`).

    Attributes
    ----------
    fx : ndarray of float64, shape (Mx,)
    fy : ndarray of float64, shape (My,)
        Frequency axes of the Welch segment, cycles per noise unit.
    measured : ndarray of float64, shape (My, Mx)
        Welch estimate of the image's spectrum.
    analytic : ndarray of float64, shape (My, Mx)
        Its expectation under the spec (:func:`expected_welch_spectrum`).
    fidelity : float
        TV distance between the two (:func:`fidelity`).
    measured_mean_frequency, analytic_mean_frequency : float
        Power-weighted mean ``|f|``, cycles per noise unit.
    measured_orientation, analytic_orientation : float
        Dominant orientations, degrees in [0, 180).
    measured_anisotropy, analytic_anisotropy : float
        Second-moment coherence in [0, 1]; orientations mean little below ~0.1.
    segment : (My, Mx)
        Welch segment shape used, pixels.
    comparable : bool
        Whether the analytic spectrum is the image's theory: False for a phasor output
        (``spec.output.mode == "phasor"``), whose spectrum is not the Gabor noise's; the
        analytic spectrum is then that of ``Re Z``, shown for reference, and there is no
        verdict (:attr:`matches` is False, :attr:`verdict` says so).
    """

    fx: FloatArray
    fy: FloatArray
    measured: FloatArray
    analytic: FloatArray
    fidelity: float
    measured_mean_frequency: float
    analytic_mean_frequency: float
    measured_orientation: float
    analytic_orientation: float
    measured_anisotropy: float
    analytic_anisotropy: float
    segment: tuple[int, int]
    comparable: bool = True

    @property
    def matches(self) -> bool:
        """Whether the measured spectrum matches theory (``fidelity < FIDELITY_THRESHOLD``);
        always False when the theory does not apply (:attr:`comparable`)."""
        return self.comparable and self.fidelity < FIDELITY_THRESHOLD

    @property
    def verdict(self) -> str:
        """``"matches theory"``, ``"does not match theory"`` or, for a phasor output,
        :data:`PHASOR_NOTE`."""
        if not self.comparable:
            return PHASOR_NOTE
        return "matches theory" if self.matches else "does not match theory"


def spectrum_report(
    spec: NoiseSpec,
    image: ArrayLike,
    spacing: float | Sequence[float],
    segment: int | None = DEFAULT_SEGMENT,
    pixel_filter: Sequence[float] | None = None,
) -> SpectrumReport:
    """Compare the measured spectrum of ``image`` with the theory of ``spec``.

    Parameters
    ----------
    spec : NoiseSpec
        "2d", "solid" or "surface" (the image is then a planar slice).
    image : array_like of float, shape (H, W)
        A render of ``spec`` (row 0 at the top), e.g. ``designer.render(spec, W, H)``.
    spacing : float or (dx, dy)
        Pixel spacing, noise units: ``((x1 - x0) / W, (y1 - y0) / H)`` for the window.
    segment : int or None
        Welch segment side, pixels (see :func:`measured_spectrum`).
    pixel_filter : (sigma_x, sigma_y), optional
        The image is an anti-aliased render with this filter (noise units): compare with the
        filtered theory.

    Returns
    -------
    report : SpectrumReport
    """
    fx, fy, measured = measured_spectrum(image, spacing, segment)
    _, _, expected = expected_welch_spectrum(
        spec, (len(fy), len(fx)), spacing, pixel_filter=pixel_filter
    )
    return SpectrumReport(
        fx=fx,
        fy=fy,
        measured=measured,
        analytic=expected,
        fidelity=fidelity(measured, expected),
        measured_mean_frequency=mean_radial_frequency(fx, fy, measured),
        analytic_mean_frequency=mean_radial_frequency(fx, fy, expected),
        measured_orientation=dominant_orientation(fx, fy, measured),
        analytic_orientation=dominant_orientation(fx, fy, expected),
        measured_anisotropy=spectral_anisotropy(fx, fy, measured),
        analytic_anisotropy=spectral_anisotropy(fx, fy, expected),
        segment=(len(fy), len(fx)),
        comparable=not _phasor_output(spec),
    )


def _phasor_output(spec: NoiseSpec) -> bool:
    output = getattr(spec, "output", None)
    return bool(output is not None and getattr(output, "phasor", False))


def display_extent(
    fx: NDArray[np.float64], fy: NDArray[np.float64]
) -> tuple[float, float, float, float]:
    """``imshow`` extent (left, right, bottom, top) of a spectrum on the grid ``fx``, ``fy``.

    Pixel edges, half a frequency step beyond the first and last centres (cycles per unit).

    Parameters
    ----------
    fx, fy : ndarray of float64, shape (W,) and (H,)
        The grid's frequencies, cycles per noise unit (:func:`frequency_grid`).

    Returns
    -------
    tuple of float
        ``(left, right, bottom, top)``, cycles per noise unit.
    """
    step_x = float(fx[1] - fx[0]) if len(fx) > 1 else 1.0
    step_y = float(fy[1] - fy[0]) if len(fy) > 1 else 1.0
    return (
        float(fx[0]) - 0.5 * step_x,
        float(fx[-1]) + 0.5 * step_x,
        float(fy[0]) - 0.5 * step_y,
        float(fy[-1]) + 0.5 * step_y,
    )


def display_limits(
    fx: NDArray[np.float64], fy: NDArray[np.float64], analytic: NDArray[np.float64]
) -> tuple[float, float]:
    """Half-widths (cycles per unit) of a zoomed spectrum view: where ``analytic`` has power.

    The view reaches 1.25 times the farthest frequency holding at least 1e-3 of the peak,
    plus two grid steps, and never beyond the grid.

    Parameters
    ----------
    fx, fy : ndarray of float64, shape (W,) and (H,)
        The grid's frequencies, cycles per noise unit.
    analytic : ndarray of float64, shape (H, W)
        The analytic spectrum on that grid.

    Returns
    -------
    tuple of float
        Half-widths along f_x and f_y, cycles per noise unit.
    """
    step_x = float(fx[1] - fx[0]) if len(fx) > 1 else 1.0
    step_y = float(fy[1] - fy[0]) if len(fy) > 1 else 1.0
    full_x = float(np.max(np.abs(fx))) + 0.5 * step_x
    full_y = float(np.max(np.abs(fy))) + 0.5 * step_y
    peak = float(np.max(analytic))
    if not peak > 0:
        return full_x, full_y
    gx, gy = np.meshgrid(fx, fy)
    strong = analytic >= peak * 1e-3
    reach = max(float(np.max(np.abs(gx[strong]))), float(np.max(np.abs(gy[strong]))))
    limit = 1.25 * reach + 2.0 * max(step_x, step_y)
    return min(full_x, limit), min(full_y, limit)
