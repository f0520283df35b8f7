"""What the app shows of one design, A (the design being edited) or B (the one held): its
preview image and the figures made from it.

A and B are two :class:`DesignView` objects, filled by the same steps
(:func:`designer.gui.frame.update_view`): the image shown with its spec, window and pixel
filter, its measured Welch spectrum beside the spectrum expected for the spec, their fidelity,
and the canvas heat map; each view has its own textures (:meth:`DesignView.texture`).

Pure: no imgui, no GL.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from designer.spec import NoiseSpec

__all__ = ["TEXTURES", "DesignView", "Spectrum", "SpectrumKey", "Window", "pixel_spacing"]

Window = tuple[float, float, float, float]
SpectrumKey = tuple[NoiseSpec, tuple[float, float], tuple[float, float] | None]
"""A preview's spectrum identity: (spec, pixel spacing, pixel filter or None)."""
Spectrum = tuple[NoiseSpec, tuple[float, float], tuple[float, float] | None, NDArray[np.float64]]
"""A spectrum of the FFT panel: its :data:`SpectrumKey` and the (FFT_SEGMENT^2) values."""

TEXTURES = ("preview", "fft_measured", "fft_analytic", "heat")
"""The textures of a view: its preview image, measured and expected spectra, heat map."""


@dataclass
class DesignView:
    """The image shown of one design and what was measured of it.

    Attributes
    ----------
    suffix : str
        Appended to the names of its textures: ``""`` for A, ``"_b"`` for B.
    image : (H, W) float32 array or None
        The noise values shown in the preview (before the colormap).
    spec : NoiseSpec or None
        The design that image was rendered from.
    window : (x0, y0, x1, y1) or None
        The noise window of that image, noise units.
    filter : (sigma_x, sigma_y) or None
        Its pixel filter, noise units (None: unfiltered samples).
    serial : int
        Counts the images shown (what the measured heat map was made from).
    error : str or None
        Why the last render failed (shown in the panel).
    seconds : float
        What the last render took.
    measured, expected : Spectrum or None
        The Welch estimate of the image, the expectation for its spec (same spacing and
        filter when they belong together).
    fidelity : float or None
        Their total-variation distance, when they are of the same image.
    heat_key : tuple or None
        What the canvas heat map (texture ``heat`` + suffix) was made from.
    heat_bounds : (fx0, fy0, fx1, fy1) or None
        Frequencies of that texture's edges, cycles per unit.
    key : tuple or None
        What the image was rendered from: (spec, window, side in pixels, anti-aliased).
    measure_pending : bool
        A new image waits for its Welch spectrum.
    expected_wanted, expected_requested : SpectrumKey or None
        The expectation the last measured spectrum wants, and the one last asked for (once A
        is still).
    stamps : list of float
        When the last measured spectra arrived (``time.perf_counter`` seconds).
    """

    suffix: str = ""
    image: NDArray[np.float32] | None = None
    spec: NoiseSpec | None = None
    window: Window | None = None
    filter: tuple[float, float] | None = None
    serial: int = 0
    error: str | None = None
    seconds: float = 0.0
    measured: Spectrum | None = None
    expected: Spectrum | None = None
    fidelity: float | None = None
    heat_key: tuple[Any, ...] | None = None
    heat_bounds: Window | None = None
    key: tuple[Any, ...] | None = None
    measure_pending: bool = False
    expected_wanted: SpectrumKey | None = None
    expected_requested: SpectrumKey | None = None
    stamps: list[float] = field(default_factory=list)

    def texture(self, name: str) -> str:
        """The GL texture name of this view's ``name`` (one of :data:`TEXTURES`)."""
        if name not in TEXTURES:
            raise ValueError(f"texture {name!r}; a view has {', '.join(TEXTURES)}")
        return name + self.suffix

    def spectrum_key(self) -> SpectrumKey | None:
        """The spectrum identity of the image shown (None: no image)."""
        if self.image is None or self.spec is None or self.window is None:
            return None
        return (self.spec, pixel_spacing(self.image, self.window), self.filter)

    def score(self) -> float | None:
        """TV distance of :attr:`measured` and :attr:`expected` when they are of the same
        design, spacing and pixel filter; else None."""
        if self.measured is None or self.expected is None:
            return None
        *measured_key, m_values = self.measured
        *expected_key, e_values = self.expected
        if measured_key != expected_key or m_values.shape != e_values.shape:
            return None
        from designer.spectrum import fidelity

        try:
            return fidelity(m_values, e_values)
        except ValueError:
            return None


def pixel_spacing(image: NDArray[Any], window: Window) -> tuple[float, float]:
    """The pixel spacing (dx, dy) of ``image`` rendered over ``window``, noise units."""
    x0, y0, x1, y1 = window
    return (x1 - x0) / image.shape[1], (y1 - y0) / image.shape[0]
