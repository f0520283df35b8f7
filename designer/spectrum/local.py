"""The local spectral check of a varied design (spec version 4: variation fields, region masks).

A varied design has no stationary theory: its spectrum is checked locally (contract, "Variation
across the plane"). Over a few *calm* windows, where the fields move little, the Welch spectrum
of a render of the window, averaged over a few seeds, is compared with the expected Welch
spectrum of the design frozen at the window's centre (:func:`designer.fields.local_design`).

Windows: side :data:`LOCAL_FRACTION` of the view's, rendered at :data:`LOCAL_PIXELS` pixels a
side (64-pixel Welch segments, as the stationary check), the :data:`LOCAL_POINTS` calmest of a
:data:`CANDIDATES` x :data:`CANDIDATES` grid of candidates over the view, each within the calm
limits (:data:`CALM_TURN` degrees, :data:`CALM_SCALE` relative frequency, :data:`CALM_SHARE` of
a region's share of the impulses). Tolerance: each window's score is below
:data:`designer.spectrum.FIDELITY_THRESHOLD`. Averaging :data:`LOCAL_SEEDS` seeds brings the
estimator's floor for windows of a few kernel radii down to about 0.05-0.08; fields moving
within the limits add a few hundredths (0.03-0.09 on the bundled presets).

Both the preset tests and the gallery call :func:`local_check`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import NDArray

from ..fields import local_design
from ..spec import replace
from .report import FIDELITY_THRESHOLD, fidelity
from .welch import DEFAULT_SEGMENT, expected_welch_spectrum, measured_spectrum

if TYPE_CHECKING:
    from ..spec import NoiseSpec

Window = tuple[float, float, float, float]
"""``(x0, y0, x1, y1)`` in noise units."""

LOCAL_FRACTION = 0.3
"""Side of a local window as a fraction of the view's (0.6 units of a 2-unit view)."""
LOCAL_PIXELS = 256
"""Pixels per side of a window's render (64-pixel Welch segments, as the stationary check)."""
LOCAL_SEEDS = 3
"""Seeds averaged per window: the spec's and the next ones."""
LOCAL_POINTS = 3
"""Windows checked (the calmest)."""
CANDIDATES = 5
"""Candidate windows per side of the grid over the view."""
CALM_TURN = 10.0
"""Largest turn of an orientation over a calm window, degrees (modulo 180)."""
CALM_SCALE = 0.2
"""Largest relative change of a frequency over a calm window."""
CALM_SHARE = 0.1
"""Largest change of a region's share of the impulses over a calm window."""


def _frozen_at(spec: NoiseSpec, point: tuple[float, float]) -> NoiseSpec:
    frozen = local_design(spec, point)
    if frozen is None:
        raise ValueError(f"every region mask is 0 at {point}: no local design")
    return frozen


def _design_fields(design: NoiseSpec) -> tuple[NDArray[np.float64], ...]:
    weights = np.array([region.weight for region in design.regions], dtype=np.float64)
    return (
        np.array([region.orientation[0] for region in design.regions], dtype=np.float64),
        np.array([region.frequency[0] for region in design.regions], dtype=np.float64),
        weights / weights.sum(),
    )


def window_spread(spec: NoiseSpec, window: Window) -> tuple[float, float, float]:
    """How far a varied design's fields move over a window.

    Compared between the window's centre and its corners and edge midpoints.

    Parameters
    ----------
    spec : NoiseSpec
        A design (varied or not).
    window : tuple of 4 float
        ``(x0, y0, x1, y1)``, noise units.

    Returns
    -------
    turn : float
        Largest turn of a region's orientation, degrees (modulo 180).
    scale : float
        Largest relative change of a region's frequency.
    share : float
        Largest change of a region's share of the impulses (0 to 1).
    """
    x0, y0, x1, y1 = window
    turn0, frequency0, share0 = _design_fields(_frozen_at(spec, ((x0 + x1) / 2, (y0 + y1) / 2)))
    turn = scale = share = 0.0
    for x in (x0, (x0 + x1) / 2, x1):
        for y in (y0, (y0 + y1) / 2, y1):
            here_turn, here_frequency, here_share = _design_fields(_frozen_at(spec, (x, y)))
            turn = max(turn, float(np.max(np.abs((here_turn - turn0 + 90.0) % 180.0 - 90.0))))
            scale = max(scale, float(np.max(np.abs(here_frequency / frequency0 - 1.0))))
            share = max(share, float(np.max(np.abs(here_share - share0))))
    return turn, scale, share


def calm_windows(spec: NoiseSpec) -> list[Window]:
    """The windows of the local check: the calmest candidates within the calm limits.

    Parameters
    ----------
    spec : NoiseSpec
        A varied design.

    Returns
    -------
    list of tuple of 4 float
        At most :data:`LOCAL_POINTS` windows ``(x0, y0, x1, y1)`` (side :data:`LOCAL_FRACTION`
        of the view, inside it), calmest first; fewer when fewer candidates are calm.
    """
    x0, y0, x1, y1 = spec.view.window
    side = (LOCAL_FRACTION * (x1 - x0), LOCAL_FRACTION * (y1 - y0))
    scored: list[tuple[float, Window]] = []
    for i in range(CANDIDATES):
        for j in range(CANDIDATES):
            cx = x0 + side[0] / 2 + (x1 - x0 - side[0]) * i / (CANDIDATES - 1)
            cy = y0 + side[1] / 2 + (y1 - y0 - side[1]) * j / (CANDIDATES - 1)
            window = (cx - side[0] / 2, cy - side[1] / 2, cx + side[0] / 2, cy + side[1] / 2)
            turn, scale, share = window_spread(spec, window)
            if turn <= CALM_TURN and scale <= CALM_SCALE and share <= CALM_SHARE:
                scored.append((turn / CALM_TURN + scale / CALM_SCALE + share / CALM_SHARE, window))
    scored.sort()
    return [window for _, window in scored[:LOCAL_POINTS]]


def local_fidelity(
    spec: NoiseSpec, window: Window, images: Sequence[NDArray[np.floating]]
) -> float:
    """Score of renders of one window against the theory of the design frozen at its centre.

    Parameters
    ----------
    spec : NoiseSpec
        The varied design (a phasor design: its Gabor noise, ``Re Z``, is what is scored).
    window : tuple of 4 float
        ``(x0, y0, x1, y1)`` the images cover, noise units.
    images : sequence of ndarray, each of shape (height, width)
        Renders of the window (of ``Re Z`` for a phasor design), one per seed.

    Returns
    -------
    float
        TV distance (0 to 1) of their summed Welch spectrum from the expected Welch spectrum
        of :func:`designer.fields.local_design` at the window's centre.
    """
    if not images:
        raise ValueError("local_fidelity needs at least one image")
    x0, y0, x1, y1 = window
    height, width = images[0].shape
    spacing = ((x1 - x0) / width, (y1 - y0) / height)
    frozen = _frozen_at(spec, ((x0 + x1) / 2, (y0 + y1) / 2))
    if spec.output.phasor:
        frozen = replace(frozen, output={"mode": "gabor"})
    total: NDArray[np.float64] | None = None
    fx = fy = None
    for image in images:
        fx, fy, measured = measured_spectrum(image, spacing, DEFAULT_SEGMENT)
        total = measured if total is None else total + measured
    assert total is not None and fx is not None and fy is not None
    _, _, expected = expected_welch_spectrum(frozen, (len(fy), len(fx)), spacing)
    return fidelity(total, expected)


@dataclass(frozen=True)
class LocalCheck:
    """The local check of a varied design: its windows and their scores.

    Attributes
    ----------
    windows : tuple of tuple of 4 float
        The calm windows ``(x0, y0, x1, y1)``, noise units, calmest first.
    scores : tuple of float
        :func:`local_fidelity` of each window.
    """

    windows: tuple[Window, ...]
    scores: tuple[float, ...]

    @property
    def fidelity(self) -> float:
        """The worst window's score (1.0, failing, when no window is calm)."""
        return max(self.scores) if self.scores else 1.0

    @property
    def matches(self) -> bool:
        """Whether :data:`LOCAL_POINTS` windows were found and each scores below the threshold."""
        return len(self.windows) == LOCAL_POINTS and self.fidelity < FIDELITY_THRESHOLD


def render_window(
    spec: NoiseSpec,
    window: Window,
    backend: Literal["cpu", "gpu"] = "cpu",
    pixels: int = LOCAL_PIXELS,
) -> NDArray[np.float32]:
    """Render one window of a design for the local check.

    Parameters
    ----------
    spec : NoiseSpec
        The design (located, so that its image maps resolve).
    window : tuple of 4 float
        ``(x0, y0, x1, y1)``, noise units.
    backend : {"cpu", "gpu"}
        Renderer.
    pixels : int
        Side of the render, pixels.

    Returns
    -------
    ndarray of float32, shape (pixels, pixels)
        The noise, or ``Re Z`` for a phasor design.
    """
    from .. import api
    from ..phasor import real_part

    if spec.output.phasor:
        channels = api.render(
            spec,
            pixels,
            pixels,
            window=window,
            backend=backend,
            channels=("value", "phase", "intensity"),
        )
        return real_part(channels[:, :, 1], channels[:, :, 2]).astype(np.float32)
    return api.render(spec, pixels, pixels, window=window, backend=backend)


def local_check(
    spec: NoiseSpec, backend: Literal["cpu", "gpu"] = "cpu", pixels: int = LOCAL_PIXELS
) -> LocalCheck:
    """The local spectral check of a varied design (the module's rule).

    Parameters
    ----------
    spec : NoiseSpec
        A varied design, located so that its image maps resolve.
    backend : {"cpu", "gpu"}
        Renderer of the :data:`LOCAL_SEEDS` x :data:`LOCAL_POINTS` window renders.
    pixels : int
        Side of each window's render (the rule: :data:`LOCAL_PIXELS`; smaller is faster and
        noisier, as the stationary verdict below 256 pixels).

    Returns
    -------
    LocalCheck
        The calm windows and their scores.
    """
    windows = calm_windows(spec)
    scores = []
    for window in windows:
        images = [
            render_window(
                replace(spec, seed=spec.seed + k).located(spec.source), window, backend, pixels
            )
            for k in range(LOCAL_SEEDS)
        ]
        scores.append(local_fidelity(spec, window, images))
    return LocalCheck(tuple(windows), tuple(scores))
