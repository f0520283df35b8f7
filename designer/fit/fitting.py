"""The entry point :func:`fit` and its result: the whole fit (steps 1-8 of :mod:`designer.fit`)
and the fitted design written as a spec."""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..spec import CURRENT_VERSION, MAX_REGIONS, NoiseSpec, parse_spec, replace
from ..spectrum import expected_welch_spectrum, fidelity, measured_spectrum
from .colormap import exemplar_colormap
from .exemplar import (
    DEFAULT_SIZE,
    Exemplar,
    FitError,
    FloatArray,
    Window,
    load_exemplar,
    segment_for,
)
from .model import Design, Target
from .pursuit import Grid, candidate_grid, coarse_bandwidths, coarse_fit
from .refine import merge_neighbours, refine_design, simplify, tidy

DEFAULT_REGIONS = 8
"""Default most regions of a fitted spec (the spec allows 1 to 16)."""
_REFINED_CANDIDATES = 2


# -- the spec ----------------------------------------------------------------------------------


def _significant(value: float, digits: int = 4) -> float:
    return float(f"{value:.{digits}g}")


def _region_dict(sector: FloatArray, isotropic: bool, weight: float) -> dict[str, Any]:
    f_lo = max(0.0, _significant(float(sector[0])))
    f_hi = max(f_lo, _significant(float(sector[1])))
    if isotropic:
        orientation = [0.0, 360.0]
    else:
        centre = (0.5 * (float(sector[2]) + float(sector[3]))) % 180.0
        half = 0.5 * (float(sector[3]) - float(sector[2]))
        low, high = round(centre - half, 2), round(centre + half, 2)
        if low < 0.0:  # the same spectrum half a turn on: keep theta_min >= 0
            low, high = round(low + 180.0, 2), round(high + 180.0, 2)
        orientation = [low, max(low, high)]
    return {"frequency": [f_lo, f_hi], "orientation": orientation, "weight": weight}


def _design_spec(
    design: Design,
    name: str,
    description: str,
    colormap: Sequence[tuple[float, str]],
    window: Window,
    seed: int,
) -> NoiseSpec:
    order = np.argsort(-design.weights, kind="stable")
    total = float(design.weights.sum())
    regions = [
        _region_dict(
            design.sectors[i], design.isotropic[i], round(float(design.weights[i]) / total, 4)
        )
        for i in order
    ]
    if not any(region["weight"] > 0 for region in regions):
        regions[0]["weight"] = 1.0
    return parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": CURRENT_VERSION,
            "name": name,
            "description": description,
            "seed": seed,
            "kernel": {"bandwidth": _significant(design.bandwidth)},
            "regions": regions,
            "colormap": {"stops": [[p, c] for p, c in colormap]},
            "view": {"window": list(window)},
        }
    )


# -- the public entry point ------------------------------------------------------------------


@dataclass(frozen=True)
class FitResult:
    """A spec fitted to an exemplar, with the fit's figures (see :func:`fit`).

    Attributes
    ----------
    spec : NoiseSpec
        The fitted design: at most ``regions`` regions, the fitted bandwidth, the colormap of
        :func:`exemplar_colormap`, ``view.window`` = the exemplar's window.
    fidelity : float
        TV distance between the exemplar's Welch spectrum and the spec's expected Welch
        spectrum (:func:`designer.spectrum.fidelity`, 0 = identical shapes).
    baseline : NoiseSpec
        The best single isotropic band (same kernel fit, same colormap and window).
    baseline_fidelity : float
        Its TV distance, the figure ``fidelity`` is to beat.
    exemplar : Exemplar
    fx, fy : ndarray of float64, shape (M,)
        Frequency axes of the spectra, cycles per unit.
    exemplar_spectrum : ndarray of float64, shape (M, M)
        The exemplar's Welch spectrum (``[i, j]`` at ``(fx[j], fy[i])``, f_y up).
    fitted_spectrum, baseline_spectrum : ndarray of float64, shape (M, M)
        Expected Welch spectra of ``spec`` and ``baseline``.
    segment : int
        Welch segment side ``M``, pixels.
    seconds : float
        Wall time of the fit (reading the file included).
    """

    spec: NoiseSpec
    fidelity: float
    baseline: NoiseSpec
    baseline_fidelity: float
    exemplar: Exemplar
    fx: FloatArray
    fy: FloatArray
    exemplar_spectrum: FloatArray
    fitted_spectrum: FloatArray
    baseline_spectrum: FloatArray
    segment: int
    seconds: float


def _fit_designs(
    exemplar: Exemplar, target: Target, grid: Grid, regions: int
) -> tuple[Design, Design]:
    """The fitted design and the best single isotropic band (steps 4-6 of the module doc).

    The coarse pursuit runs on a Welch spectrum with half the segment side (4 times fewer
    bins, less noise); the refinement on the full one. The two best coarse designs get a
    short refinement, the better one a full one.
    """
    coarse_segment = max(8, target.segment // 2)
    _, _, coarse_spectrum = measured_spectrum(exemplar.grey, target.spacing, coarse_segment)
    coarse_target = Target.of(coarse_spectrum, coarse_segment, target.spacing)
    coarse = [
        coarse_fit(coarse_target, grid, a, regions) for a in coarse_bandwidths(coarse_target, grid)
    ]
    coarse.sort(key=lambda c: c.residual)
    starts = [
        refine_design(target, c.design, max_evaluations=8) for c in coarse[:_REFINED_CANDIDATES]
    ]
    design = refine_design(target, min(starts, key=lambda d: d.objective), max_evaluations=30)
    gap = 2.0 * float(grid.edges[1] - grid.edges[0])
    design = merge_neighbours(target, design, regions, gap)
    design = tidy(target, design)
    design = simplify(target, design)
    best_band = min(coarse, key=lambda c: c.baseline_residual)
    band = refine_design(target, best_band.baseline, max_evaluations=20)
    if band.objective < design.objective:  # the band is a design too: never return worse
        design = band
    return design, band


def _check_regions(regions: int, source: str) -> int:
    if isinstance(regions, bool) or not isinstance(regions, int | np.integer):
        raise FitError(
            f"{source}: regions: {regions!r} is not an integer; allowed: 1 to {MAX_REGIONS}"
        )
    if not 1 <= int(regions) <= MAX_REGIONS:
        raise FitError(f"{source}: regions: {regions} is out of range; allowed: 1 to {MAX_REGIONS}")
    return int(regions)


def _name_for(source: str) -> str:
    if source == "<array>":
        return "exemplar"
    stem = Path(source).stem.strip()
    return stem or "exemplar"


def fit(
    image: str | os.PathLike[str] | ArrayLike | Exemplar,
    regions: int = DEFAULT_REGIONS,
    window: ArrayLike | None = None,
    size: int = DEFAULT_SIZE,
    *,
    name: str | None = None,
    seed: int = 0,
) -> FitResult:
    """Fit a spec (regions, bandwidth and colormap) to an exemplar image.

    Parameters
    ----------
    image : str, path-like, array_like or Exemplar
        The exemplar: a file OpenImageIO reads, pixels of shape (H, W) or (H, W, C), or an
        :class:`Exemplar` already loaded (``window`` and ``size`` are then ignored).
    regions : int
        Most regions of the result, 1 to 16.
    window : (x0, y0, x1, y1), optional
        Noise-unit window the exemplar covers; default :func:`default_window` (the longer
        side is one unit). It becomes the spec's ``view.window``, so the spec renders
        the exemplar's look over it.
    size : int
        Analysis size, pixels: the exemplar's longer side is resampled to at most this.
    name : str, optional
        The spec's name; default the file's stem.
    seed : int
        The spec's seed.

    Returns
    -------
    FitResult

    Raises
    ------
    FitError
        A bad option, or an image that is too small, constant or not finite (one line naming
        the file, the field and the allowed range).
    designer.imageio.ImageIOError
        The file cannot be read.

    Notes
    -----
    About 2-3 s of CPU for a 512 x 512 exemplar (``bench/bench_fit.py``), on one BLAS thread
    (threadpoolctl). The method is in the module docstring.
    """
    from threadpoolctl import threadpool_limits

    # Small matrix products: a second BLAS thread gains nothing, and on a busy machine its
    # spinning made the fit 3 times slower (bench/bench_fit.py).
    with threadpool_limits(limits=1, user_api="blas"):
        return _fit(image, regions, window, size, name, seed)


def _fit(
    image: str | os.PathLike[str] | ArrayLike | Exemplar,
    regions: int,
    window: ArrayLike | None,
    size: int,
    name: str | None,
    seed: int,
) -> FitResult:
    start = time.perf_counter()
    if isinstance(image, Exemplar):
        exemplar = image
    else:
        exemplar = load_exemplar(image, size=size, window=window)
    regions = _check_regions(regions, exemplar.source)
    segment = segment_for(exemplar.shape)
    spacing = exemplar.spacing
    fx, fy, measured = measured_spectrum(exemplar.grey, spacing, segment)
    target = Target.of(measured, segment, spacing)
    grid = candidate_grid(target)
    design, band = _fit_designs(exemplar, target, grid, regions)

    colormap = exemplar_colormap(exemplar)
    title = name or _name_for(exemplar.source)
    shown = os.path.basename(exemplar.source)
    spec = _design_spec(design, title, "", colormap, exemplar.window, seed)
    baseline = _design_spec(band, f"{title} (isotropic band)", "", colormap, exemplar.window, seed)
    shape = (segment, segment)
    _, _, fitted_spectrum = expected_welch_spectrum(spec, shape, spacing)
    _, _, baseline_spectrum = expected_welch_spectrum(baseline, shape, spacing)
    score = fidelity(measured, fitted_spectrum)
    baseline_score = fidelity(measured, baseline_spectrum)
    note = (
        f"Fitted to {shown} by gabor-designer fit: {len(spec.regions)} regions, spectrum TV "
        f"distance {score:.3f} (best isotropic band {baseline_score:.3f})."
    )
    spec = replace(spec, description=note)
    baseline = replace(
        baseline, description=f"Best single isotropic band for {shown}: TV {baseline_score:.3f}."
    )
    return FitResult(
        spec=spec,
        fidelity=score,
        baseline=baseline,
        baseline_fidelity=baseline_score,
        exemplar=exemplar,
        fx=fx,
        fy=fy,
        exemplar_spectrum=measured,
        fitted_spectrum=fitted_spectrum,
        baseline_spectrum=baseline_spectrum,
        segment=segment,
        seconds=time.perf_counter() - start,
    )
