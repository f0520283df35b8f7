"""Background jobs of the GUI: plain functions of picklable jobs (run in worker processes).

Nothing here touches GL or imgui, so the functions can run in a ``ProcessPoolExecutor``
(spawned processes import only this module and the numerical code).
"""

from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from designer.gui import files
from designer.gui.preview import PreviewRequest, rgba8, spectrum_axis, spectrum_rgba
from designer.spec import NoiseSpec

if TYPE_CHECKING:
    from designer.fit import FitResult

__all__ = [
    "FFT_SEGMENT",
    "THUMB_SIZE",
    "BakeJob",
    "FitJob",
    "HeatJob",
    "MeasureJob",
    "MeasuredHeatJob",
    "PreviewJob",
    "bake_texture_set",
    "expected_spectrum",
    "fit_exemplar",
    "heat_map",
    "measure",
    "measure_coloured",
    "measured_heat",
    "measured_heat_segment",
    "render_preview",
    "thumbnails",
    "watch_parent",
]

Window = tuple[float, float, float, float]

FFT_SEGMENT = 64
"""Welch segment side of the FFT estimate, pixels."""

THUMB_SIZE = 48
"""Side of preset thumbnails, pixels."""


@dataclass(frozen=True, eq=False)
class PreviewJob:
    """A preview render on the CPU worker."""

    request: PreviewRequest
    spec: NoiseSpec
    window: Window
    antialias: bool = False
    time: float = 0.0


@dataclass(frozen=True, eq=False)
class HeatJob:
    """The analytic spectrum on a grid over the visible canvas."""

    spec: NoiseSpec
    bounds: Window
    grid: int
    decades: float


@dataclass(frozen=True, eq=False)
class MeasuredHeatJob:
    """The measured spectrum of a preview image, for the canvas heat map."""

    image: NDArray[np.float32]
    spacing: tuple[float, float]
    segment: int
    decades: float


@dataclass(frozen=True, eq=False)
class MeasureJob:
    """The Welch spectrum of a preview image."""

    spec: NoiseSpec
    image: NDArray[np.float32]
    spacing: tuple[float, float]
    pixel_filter: tuple[float, float] | None = None
    """The image's anti-aliasing filter (sigma_x, sigma_y), noise units; None: unfiltered."""
    decades: float = 4.0
    """Dynamic range of the panel's image (:func:`measure_coloured`), decades."""


@dataclass(frozen=True)
class BakeJob:
    """File > Export Texture Set: bake ``spec`` into ``directory`` at ``size`` x ``size``."""

    spec: NoiseSpec
    directory: str
    size: int


@dataclass(frozen=True)
class FitJob:
    """File > Import from image: fit a design to the exemplar at ``path`` (``designer.fit``)."""

    path: str
    regions: int = 8
    seed: int = 0


def fit_exemplar(job: FitJob) -> FitResult:
    """Fit a spec to an exemplar image (in a worker process): the whole
    :class:`designer.fit.FitResult`, exemplar pixels and spectra included."""
    from designer.fit import fit

    return fit(job.path, regions=job.regions, seed=job.seed)


def bake_texture_set(job: BakeJob) -> tuple[str, ...]:
    """Bake the texture set and glTF (``designer.bake``, tileable, CPU or GPU as "auto" picks
    in the worker process); the paths written."""
    from designer.baking import bake

    result = bake(job.spec, job.directory, job.size)
    return tuple(str(path) for path in result.files.values())


def render_preview(job: PreviewJob) -> NDArray[np.float32]:
    """Render the preview with the CPU reference: float32 (size, size) of ``n``."""
    from designer.api import render

    size = job.request.size
    return render(
        job.spec, size, size, job.window, backend="cpu", antialias=job.antialias, time=job.time
    )


def heat_map(job: HeatJob) -> bytes:
    """The analytic spectrum over ``job.bounds`` as RGBA8 (grid x grid, highest f_y first)."""
    from designer.spectrum import analytic_spectrum

    fx0, fy0, fx1, fy1 = job.bounds
    fx = spectrum_axis(fx0, fx1, job.grid)
    fy = spectrum_axis(fy0, fy1, job.grid)
    spectrum = analytic_spectrum(job.spec, fx, fy, normalised=True, alias=False)
    return spectrum_rgba(spectrum, job.decades)


def measure(job: MeasureJob) -> NDArray[np.float64]:
    """Welch spectrum of the preview image, (FFT_SEGMENT, FFT_SEGMENT), f_y up."""
    from designer.spectrum import measured_spectrum

    _, _, spectrum = measured_spectrum(job.image, job.spacing, segment=FFT_SEGMENT)
    return spectrum


def measure_coloured(job: MeasureJob) -> tuple[NDArray[np.float64], bytes]:
    """:func:`measure` and the FFT panel's RGBA8 image of it (``job.decades``), both made in
    the worker process: the frame only uploads the image."""
    spectrum = measure(job)
    return spectrum, spectrum_rgba(spectrum, job.decades)


def measured_heat_segment(size: int) -> int:
    """Welch segment side (pixels) of the measured heat map of a ``size`` x ``size`` preview.

    Half the preview's side (at most 256): the frequency step is then 2 / (window width) for
    the 128^2 draft and the 512^2 preview alike, and each estimate averages 3 x 3
    half-overlapping segments.
    """
    return max(8, min(256, size // 2))


def measured_heat(job: MeasuredHeatJob) -> tuple[bytes, int, int, Window]:
    """Welch spectrum of a preview image as RGBA8 for the canvas, with its frequency bounds.

    Returns
    -------
    rgba : bytes
        Rows from the highest f_y down, ``width * height * 4`` bytes.
    width, height : int
        Texture size (the segment's shape).
    bounds : (fx0, fy0, fx1, fy1)
        Frequencies of the texture's edges, cycles per unit.
    """
    from designer.spectrum import display_extent, measured_spectrum

    fx, fy, spectrum = measured_spectrum(job.image, job.spacing, segment=job.segment)
    left, right, bottom, top = display_extent(fx, fy)
    height, width = spectrum.shape
    return spectrum_rgba(spectrum, job.decades), width, height, (left, bottom, right, top)


def expected_spectrum(
    key: tuple[NoiseSpec, tuple[float, float], tuple[float, float] | None],
) -> NDArray[np.float64]:
    """Expected Welch spectrum of ``spec`` at pixel ``spacing`` (filtered by ``pixel_filter``
    when not None), on the same grid as :func:`measure`."""
    from designer.spectrum import expected_welch_spectrum

    spec, spacing, pixel_filter = key
    _, _, spectrum = expected_welch_spectrum(
        spec, (FFT_SEGMENT, FFT_SEGMENT), spacing, pixel_filter=pixel_filter
    )
    return spectrum


def thumbnails(presets: tuple[files.Preset, ...]) -> dict[str, bytes]:
    """RGBA8 thumbnails (THUMB_SIZE^2, colormapped) of the valid presets, by path."""
    from designer.api import render
    from designer.colormap import apply_colormap

    out: dict[str, bytes] = {}
    for preset in presets:
        if preset.spec is None:
            continue
        try:
            n = render(preset.spec, THUMB_SIZE, THUMB_SIZE, backend="cpu")
        except Exception:  # a preset that fails to render gets no thumbnail (it is listed)
            continue
        stops, span = preset.spec.colormap.resolved_stops(), preset.spec.output.display_span
        out[str(preset.path)] = rgba8(apply_colormap(n, stops, span))
    return out


def watch_parent(parent_pid: int) -> None:
    """Pool initializer: end this worker process as soon as the app's process is gone.

    A crashed or killed app would otherwise leave its worker processes behind.
    """

    def watch() -> None:
        while True:
            if os.getppid() != parent_pid:
                os._exit(0)
            time.sleep(0.5)

    threading.Thread(target=watch, name="watch-parent", daemon=True).start()
