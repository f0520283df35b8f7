"""Continuous refinement (step 5 of :mod:`designer.fit`), merging neighbours and simplifying
(step 6): region bounds, weights and bandwidth by least squares on root spectra."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import optimize

from .exemplar import FloatArray
from .model import Design, SectorModel, Target, linear_weights

_MERGE_TOLERANCE = 0.02  # a merge may raise the refined objective by at most this share
_MERGE_SCREEN = 0.25  # ... and is not refitted if it raises it by more before refitting
_ISOTROPIC_SPAN = 170.0  # degrees: a wider sector becomes isotropic
_POINT_WIDTHS = 2.5  # sides narrower than this many kernel widths are tried as single values
_MIN_SHARE = 0.01  # regions below this share of the weight are dropped
_REFINE_TOLERANCE = 1e-4  # least_squares stops when the cost or the step changes less


# -- continuous refinement ---------------------------------------------------------------------


def _masked(model: SectorModel, sectors: FloatArray, target: Any) -> FloatArray:
    """Spectra of sectors on the fit's bins, (K, P) float64, computed in float32 (the
    refinement's differences are >= 1e-4 of the values; float32 resolves 6e-8) and only on
    the rows the mask uses."""
    rows = np.flatnonzero(target.mask.any(axis=1))
    partial = model.spectra(sectors, np.float32, rows)
    return np.asarray(partial[:, target.mask[rows]], dtype=np.float64)


def boundary_derivatives(
    model: SectorModel, target: Target, sectors: FloatArray, values: FloatArray
) -> FloatArray:
    r"""Derivatives of masked sector spectra with respect to their four bounds.

    A sector's spectrum is the area average ``S = (1/A) \int_sector K dA`` of the node
    spectrum ``K``, so moving a bound adds or removes a boundary strip:

    - ``dS/dF_max = 2 F_max / (F_max^2 - F_min^2) (K_arc(F_max) - S)``,
      ``dS/dF_min = -2 F_min / (F_max^2 - F_min^2) (K_arc(F_min) - S)``,
    - ``dS/dtheta_max = (K_ray(theta_max) - S) / (theta_max - theta_min)``, and minus the
      same at ``theta_min``,

    where ``K_arc(F)`` is the spectrum of the arc ``[F, F] x [theta_min, theta_max]`` and
    ``K_ray(theta)`` that of the ray ``[F_min, F_max] x [theta, theta]`` (area-uniform: density
    ``2F / (F_max^2 - F_min^2)``), both again sectors, each with one quadrature axis only.
    A degenerate side (width zero) has no strip; its derivatives come out as 0 here and the
    caller takes a finite difference instead.

    Returns
    -------
    ndarray, shape (R, 4, P)
        ``d values[r] / d (F_min, F_max, theta_min, theta_max)`` (theta in degrees).
    """
    count = len(sectors)
    boundaries = []
    for f_lo, f_hi, t_lo, t_hi in sectors:
        boundaries += [
            (f_lo, f_lo, t_lo, t_hi),
            (f_hi, f_hi, t_lo, t_hi),
            (f_lo, f_hi, t_lo, t_lo),
            (f_lo, f_hi, t_hi, t_hi),
        ]
    strips = _masked(model, np.array(boundaries), target).reshape(count, 4, -1)
    out = np.zeros_like(strips)
    for region, (f_lo, f_hi, t_lo, t_hi) in enumerate(sectors):
        ring = f_hi * f_hi - f_lo * f_lo
        if ring > 0:
            out[region, 0] = -2.0 * f_lo / ring * (strips[region, 0] - values[region])
            out[region, 1] = 2.0 * f_hi / ring * (strips[region, 1] - values[region])
        span = t_hi - t_lo
        if span > 0:
            out[region, 2] = -(strips[region, 2] - values[region]) / span
            out[region, 3] = (strips[region, 3] - values[region]) / span
    return out


def refine_design(target: Target, design: Design, max_evaluations: int = 30) -> Design:
    """Refine bounds, weights and bandwidth of a design (square-root least squares).

    Parameters per region: ``F_min``, ``F_max - F_min`` (>= 0), and unless isotropic the
    orientation centre and half-width (0 to 90 degrees); its weight (>= 0); then ``log a``.
    Jacobian: the boundary integrals of :func:`boundary_derivatives` (finite differences
    for degenerate sides and for ``a``).
    """
    step_f = 1e-3 * target.bin_width
    top = math.sqrt(2.0) * target.nyquist  # the corners of the frequency grid
    layout: list[tuple[str, int]] = []
    start: list[float] = []
    lower: list[float] = []
    upper: list[float] = []

    def add(kind: str, region: int, value: float, low: float, high: float) -> None:
        layout.append((kind, region))
        start.append(min(max(value, low), high))
        lower.append(low)
        upper.append(high)

    for region, (f_lo, f_hi, t_lo, t_hi) in enumerate(design.sectors):
        single_f, single_t = design.point(region)
        add("f", region, f_lo, 0.0, top)
        if not single_f:
            add("w", region, f_hi - f_lo, 0.0, top)
        if not design.isotropic[region]:
            add("c", region, 0.5 * (t_lo + t_hi), -math.inf, math.inf)
            if not single_t:
                add("h", region, 0.5 * (t_hi - t_lo), 0.0, 90.0)
    for region, weight in enumerate(design.weights):
        add("rho", region, float(weight), 0.0, math.inf)
    log_a = math.log(design.bandwidth)
    low_a = math.log(0.5 * target.bin_width)
    add("a", 0, log_a, min(low_a, log_a), max(math.log(top), log_a))
    count = len(design.weights)

    def unpack(x: FloatArray) -> tuple[FloatArray, FloatArray, float]:
        sectors = np.array(design.sectors, dtype=np.float64)
        weights = np.zeros(count)
        centres = np.zeros(count)
        bandwidth = design.bandwidth
        for (kind, region), value in zip(layout, x, strict=True):
            if kind == "f":
                sectors[region, 0] = value
                if design.point(region)[0]:
                    sectors[region, 1] = value
            elif kind == "w":
                sectors[region, 1] = sectors[region, 0] + value
            elif kind == "c":
                centres[region] = value
                if design.point(region)[1]:
                    sectors[region, 2] = sectors[region, 3] = value
            elif kind == "h":
                sectors[region, 2] = centres[region] - value
                sectors[region, 3] = centres[region] + value
            elif kind == "rho":
                weights[region] = value
            else:
                bandwidth = math.exp(value)
        return sectors, weights, bandwidth

    cache: dict[bytes, tuple[FloatArray, SectorModel]] = {}

    def spectra(x: FloatArray) -> tuple[FloatArray, SectorModel]:
        key = x.tobytes()
        if key not in cache:
            sectors, _, bandwidth = unpack(x)
            model = target.model(bandwidth)
            cache.clear()
            cache[key] = (_masked(model, sectors, target), model)
        return cache[key]

    def root(values: FloatArray) -> FloatArray:
        return np.sqrt(np.maximum(values, 0.0) + target.floor)

    def residuals(x: FloatArray) -> FloatArray:
        values, _ = spectra(x)
        _, weights, _ = unpack(x)
        return root(weights @ values) - target.root

    def jacobian(x: FloatArray) -> FloatArray:
        values, model = spectra(x)
        sectors, weights, bandwidth = unpack(x)
        mixture = weights @ values
        bounds = boundary_derivatives(model, target, sectors, values)
        columns = np.zeros((len(target.values), len(x)))
        degenerate: list[tuple[int, int, float]] = []
        for column, (kind, region) in enumerate(layout):
            lo, hi = bounds[region, 0], bounds[region, 1]
            if kind == "rho":
                columns[:, column] = values[region]
            elif kind in ("f", "w"):
                if sectors[region, 1] <= sectors[region, 0]:  # a single F: no boundary strip
                    degenerate.append((column, region, step_f))
                elif kind == "f":
                    columns[:, column] = weights[region] * (lo + hi)
                else:
                    columns[:, column] = weights[region] * hi
            elif kind in ("c", "h"):
                t_lo, t_hi = bounds[region, 2], bounds[region, 3]
                if sectors[region, 3] <= sectors[region, 2]:  # a single direction
                    degenerate.append((column, region, 0.02))
                elif kind == "c":
                    columns[:, column] = weights[region] * (t_lo + t_hi)
                else:
                    columns[:, column] = weights[region] * (t_hi - t_lo)
        if degenerate:  # sides of width 0: one-sided finite differences
            moved_sectors = []
            for column, region, step in degenerate:
                moved = x.copy()
                moved[column] += step
                moved_sectors.append(unpack(moved)[0][region])
            moved_values = _masked(model, np.array(moved_sectors), target)
            for (column, region, step), row in zip(degenerate, moved_values, strict=True):
                columns[:, column] = weights[region] * (row - values[region]) / step
        step_a = 1e-3
        moved_model = target.model(bandwidth * math.exp(step_a))
        moved_mixture = weights @ _masked(moved_model, sectors, target)
        columns[:, -1] = (moved_mixture - mixture) / step_a
        return columns / (2.0 * root(mixture))[:, None]

    result = optimize.least_squares(
        residuals,
        np.array(start),
        jac=jacobian,
        bounds=(np.array(lower), np.array(upper)),
        method="trf",
        x_scale="jac",
        max_nfev=max_evaluations,
        ftol=_REFINE_TOLERANCE,
        xtol=_REFINE_TOLERANCE,
    )
    sectors, weights, bandwidth = unpack(result.x)
    return Design(sectors, weights, bandwidth, design.isotropic, float(np.sum(result.fun**2)))


# -- merging, snapping, pruning ----------------------------------------------------------------


def _arc(sector: FloatArray) -> tuple[float, float]:
    """``(start, length)`` of a sector's orientation arc on the 180-degree circle."""
    length = min(float(sector[3] - sector[2]), 180.0)
    return float(sector[2]) % 180.0, length


def _arc_union(first: tuple[float, float], second: tuple[float, float]) -> tuple[float, float]:
    """The shortest arc (start, length) of the 180-degree circle covering two arcs."""
    best = (0.0, 180.0)
    for start, _ in (first, second):
        length = max((s - start) % 180.0 + n for s, n in (first, second))
        if length < best[1]:
            best = (start, length)
    return best


def _touch(first: FloatArray, second: FloatArray, iso: tuple[bool, bool], gap_f: float) -> bool:
    """Whether two regions are neighbours: frequency ranges within ``gap_f`` and arcs within
    20 degrees of each other (or one of them isotropic)."""
    if first[0] > second[1] + gap_f or second[0] > first[1] + gap_f:
        return False
    if iso[0] or iso[1]:
        return True
    one, two = _arc(first), _arc(second)
    _, length = _arc_union(one, two)
    return length <= one[1] + two[1] + 20.0


def _merged(design: Design, first: int, second: int) -> Design:
    """``design`` with regions ``first`` and ``second`` replaced by their bounding sector."""
    a, b = design.sectors[first], design.sectors[second]
    isotropic = design.isotropic[first] or design.isotropic[second]
    start, length = (0.0, 180.0) if isotropic else _arc_union(_arc(a), _arc(b))
    if length >= 180.0:
        isotropic, start, length = True, 0.0, 180.0
    sector = np.array([min(a[0], b[0]), max(a[1], b[1]), start, start + length])
    keep = [i for i in range(len(design)) if i not in (first, second)]
    return Design(
        np.vstack([design.sectors[keep], sector[None]]),
        np.append(design.weights[keep], design.weights[first] + design.weights[second]),
        design.bandwidth,
        (*(design.isotropic[i] for i in keep), isotropic),
    )


def _with_linear_weights(target: Target, design: Design) -> Design:
    values = _masked(target.model(design.bandwidth), design.sectors, target)
    weights = linear_weights(target, values)
    return Design(
        design.sectors,
        weights,
        design.bandwidth,
        design.isotropic,
        target.objective(weights @ values),
    )


def merge_neighbours(target: Target, design: Design, max_regions: int, gap_f: float) -> Design:
    """Merge touching regions while it costs little (or while there are too many)."""
    while len(design) > 1:
        options = []
        for first in range(len(design)):
            for second in range(first + 1, len(design)):
                iso = (design.isotropic[first], design.isotropic[second])
                if len(design) > max_regions or _touch(
                    design.sectors[first], design.sectors[second], iso, gap_f
                ):
                    merged = _with_linear_weights(target, _merged(design, first, second))
                    options.append((merged.objective, first, second, merged))
        if not options:
            break
        options.sort(key=lambda option: option[0])
        forced = len(design) > max_regions
        if not forced and options[0][0] > design.objective * (1.0 + _MERGE_SCREEN):
            break  # even the best merge is far worse before refitting
        refined = refine_design(target, options[0][3], max_evaluations=12)
        if len(design) <= max_regions and refined.objective > design.objective * (
            1.0 + _MERGE_TOLERANCE
        ):
            break
        design = refined
    return design


def simplify(target: Target, design: Design) -> Design:
    """Collapse narrow sides to single values where that costs little.

    A region narrower than :data:`_POINT_WIDTHS` kernel widths along F (or along its arc) is
    tried as a single frequency (its mean F) or direction (its centre), refitted with that side
    kept single; it is kept so if the objective rises by at most :data:`_MERGE_TOLERANCE`. A
    blob of width ``w`` is equally a point seen through a kernel of width ``w`` or a small
    sector seen through a narrower kernel; the simpler description pins the bandwidth down.
    """
    for region in np.argsort(-design.weights, kind="stable"):
        f_lo, f_hi, t_lo, t_hi = design.sectors[region]
        width = target.model(design.bandwidth).width
        single_f, single_t = design.point(region)
        narrow_f = not single_f and f_hi - f_lo < _POINT_WIDTHS * width
        arc = f_hi * math.radians(t_hi - t_lo)
        narrow_t = not (single_t or design.isotropic[region]) and arc < _POINT_WIDTHS * width
        options = [(narrow_f, narrow_t)]
        if narrow_f and narrow_t:
            options += [(True, False), (False, True)]
        for collapse_f, collapse_t in options:
            if not (collapse_f or collapse_t):
                continue
            sectors = np.array(design.sectors)
            if collapse_f:
                mean = _area_mean_frequency(f_lo, f_hi)
                sectors[region, :2] = mean
            if collapse_t:
                sectors[region, 2:] = 0.5 * (t_lo + t_hi)
            points = [design.point(i) for i in range(len(design))]
            points[region] = (single_f or collapse_f, single_t or collapse_t)
            trial = refine_design(
                target,
                Design(
                    sectors,
                    design.weights,
                    design.bandwidth,
                    design.isotropic,
                    points=tuple(points),
                ),
                max_evaluations=12,
            )
            if trial.objective <= design.objective * (1.0 + _MERGE_TOLERANCE):
                design = trial
                break
    return design


def _area_mean_frequency(f_lo: float, f_hi: float) -> float:
    """Mean F of an area-uniform band: ``2/3 (b^3 - a^3) / (b^2 - a^2)``."""
    if f_hi <= f_lo:
        return float(f_hi)
    return float(2.0 / 3.0 * (f_hi**3 - f_lo**3) / (f_hi**2 - f_lo**2))


def tidy(target: Target, design: Design) -> Design:
    """Snap wide sectors to isotropic and tiny frequencies to 0 (a region within a quarter
    bin of DC is a blob at DC: ``[0, 0]``, isotropic), drop negligible regions, refit if
    anything changed."""
    changed = False
    sectors = np.array(design.sectors)
    isotropic = list(design.isotropic)
    bin_width = target.bin_width
    for region in range(len(design)):
        if sectors[region, 1] < 0.25 * bin_width and sectors[region, 1] > 0.0:
            sectors[region] = (0.0, 0.0, 0.0, 180.0)
            isotropic[region] = True
            changed = True
        elif 0.0 < sectors[region, 0] < 0.02 * bin_width:
            sectors[region, 0] = 0.0
            changed = True
        if not isotropic[region] and sectors[region, 3] - sectors[region, 2] >= _ISOTROPIC_SPAN:
            isotropic[region] = True
            sectors[region, 2:] = (0.0, 180.0)
            changed = True
    design = Design(sectors, design.weights, design.bandwidth, tuple(isotropic), design.objective)
    share = design.weights / max(float(design.weights.sum()), 1e-300)
    keep = [i for i in range(len(design)) if share[i] >= _MIN_SHARE]
    if len(keep) < len(design):
        design = design.subset(keep)
        changed = True
    if changed:
        design = refine_design(target, design, max_evaluations=12)
    return design
