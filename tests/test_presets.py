"""The shipped presets: valid, described, colourful, non-degenerate, and true to their theory.

Each preset is rendered once at 256 x 256 on the CPU reference: the size from which the
spectrum module documents its fidelity verdict as reliable (Welch, 64-pixel segments).
A phasor preset (``output.mode == "phasor"``) is rendered with its phase and intensity
channels too: its value is a profile of ``arg Z`` (checked against the profile's statistics),
and the spectrum check is of ``Re Z``, the Gabor noise, whose theory is known.

A *varied* preset (spec version 4: ``variation`` or region masks) has no stationary theory: its
spectrum is checked locally instead, as the variation tests do (contract, "Variation across
the plane"): windowed spectra at a few points against the theory of the design frozen there,
:func:`designer.fields.local_design` (:func:`test_varied_preset_local_spectra_match_local_theory`
states the windows and the tolerance). Its image maps live in ``presets/<name>_maps/``
(written by ``presets/make_maps.py``) and are referenced relative to the preset file.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

import designer
from designer.fields import field_image_path, local_design
from designer.phasor import real_part
from designer.spec import NAMED_COLORMAPS, NoiseSpec, dumps_spec, parse_spec, replace
from designer.spectrum import (
    DEFAULT_SEGMENT,
    FIDELITY_THRESHOLD,
    SpectrumReport,
    expected_welch_spectrum,
    fidelity,
    measured_spectrum,
    spectrum_report,
)

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"
PRESETS = sorted(PRESET_DIR.glob("*.json"))
IDS = [path.stem for path in PRESETS]
SIZE = 256  # designer.spectrum: the fidelity test needs at least about 256 x 256 pixels
PHASOR = [path for path in PRESETS if designer.load_spec(path).output.phasor]
VARIED = [path for path in PRESETS if designer.load_spec(path).has_variation]
STATIONARY = [path for path in PRESETS if path not in VARIED]
# Variance of each profile of a uniform phase: sin^2 averages 1/2, a square wave is +-1, a
# triangle or sawtooth is uniform on [-1, 1] (1/3). The noise itself has variance 1.
PROFILE_VARIANCE = {"sine": 0.5, "square": 1.0, "triangle": 1 / 3, "sawtooth": 1 / 3}


@functools.cache
def _channels(path: Path) -> tuple[NoiseSpec, NDArray[np.float32]]:
    spec = designer.load_spec(path)
    channels = ("value", "phase", "intensity") if spec.output.phasor else ("value",)
    return spec, designer.render(spec, SIZE, SIZE, backend="cpu", channels=channels)


def _render(path: Path) -> tuple[NoiseSpec, NDArray[np.float32]]:
    spec, channels = _channels(path)
    return spec, channels[:, :, 0]


@functools.cache
def _report(path: Path) -> SpectrumReport:
    spec, channels = _channels(path)
    x0, y0, x1, y1 = spec.view.window
    spacing = ((x1 - x0) / SIZE, (y1 - y0) / SIZE)
    if spec.output.phasor:  # Re Z, the Gabor noise under the phasor output
        gabor = replace(spec, output={"mode": "gabor"})
        return spectrum_report(gabor, real_part(channels[:, :, 1], channels[:, :, 2]), spacing)
    return spectrum_report(spec, channels[:, :, 0], spacing)


def test_enough_presets() -> None:
    assert len(PRESETS) >= 16, [path.name for path in PRESETS]


def test_names_are_unique_and_match_files() -> None:
    names = [designer.load_spec(path).name for path in PRESETS]
    assert len(set(names)) == len(names)
    assert names == IDS


@pytest.mark.parametrize("path", PRESETS, ids=IDS)
def test_preset_is_valid_and_documented(path: Path) -> None:
    raw = json.loads(path.read_text(encoding="utf-8"))
    spec = designer.load_spec(path)
    assert spec.name.strip()
    assert spec.description.strip(), "a one-line description"
    assert "\n" not in spec.description
    assert len(spec.description) <= 200
    assert "colormap" in raw, "presets choose their colormap"
    assert spec.colormap.stops is not None or spec.colormap.name in NAMED_COLORMAPS
    assert len(spec.colormap.resolved_stops()) >= 2
    assert spec.dimension in ("2d", "solid", "surface")
    # the file is a stable, canonical spec: it round-trips through the writer (a spec with
    # image maps is located at its file, so that the maps resolve; the text keeps their paths
    # relative to it)
    assert parse_spec(dumps_spec(spec)).located(spec.source) == spec


@pytest.mark.parametrize("path", VARIED, ids=[path.stem for path in VARIED])
def test_varied_preset_maps_resolve_beside_it(path: Path) -> None:
    """Image maps: relative paths into ``presets/<name>_maps/`` that exist, kept as written by
    the writer, so the reloaded spec (and a copy of the folder) reads the same maps."""
    spec = designer.load_spec(path)
    reloaded = parse_spec(dumps_spec(spec)).located(spec.source)
    images = [(where, found) for where, found in reloaded.fields if found.image is not None]
    for where, found in images:
        assert found.image is not None
        assert not Path(found.image).is_absolute(), where
        assert Path(found.image).parent.as_posix() == f"{path.stem}_maps", where
        assert field_image_path(reloaded, found).is_file(), where
    if images:
        np.testing.assert_array_equal(
            designer.render(reloaded, 16, 16, backend="cpu"),
            designer.render(spec, 16, 16, backend="cpu"),
        )


def test_preset_maps_are_what_make_maps_writes() -> None:
    """The committed maps are reproducible: ``presets/make_maps.py --check`` finds every map
    equal, pixel for pixel, to what its closed forms give (no opaque blobs)."""
    import importlib.util

    source = importlib.util.spec_from_file_location("make_maps", PRESET_DIR / "make_maps.py")
    assert source is not None and source.loader is not None
    module = importlib.util.module_from_spec(source)
    source.loader.exec_module(module)
    assert module.main(["--check"]) == 0
    written = {PRESET_DIR / relative for relative in module.all_maps()}
    shipped = {path for path in PRESET_DIR.glob("*_maps/*") if path.is_file()}
    assert written == shipped, "a map folder holds a file make_maps.py does not write"


def test_enough_varied_presets_and_their_maps() -> None:
    """Issue 25's four presets that need variation; at least one reads image maps, and every
    map folder in ``presets/`` belongs to a preset (no stray files to ship)."""
    assert len(VARIED) >= 4, [path.name for path in VARIED]
    with_maps = [path for path in VARIED if designer.load_spec(path).uses_images]
    assert with_maps
    for folder in PRESET_DIR.glob("*_maps"):
        assert (PRESET_DIR / f"{folder.name.removesuffix('_maps')}.json").is_file(), folder


@pytest.mark.parametrize("path", PRESETS, ids=IDS)
def test_preset_renders_non_degenerate(path: Path) -> None:
    spec, image = _render(path)
    expected = PROFILE_VARIANCE[spec.output.profile] if spec.output.phasor else 1.0
    assert image.shape == (SIZE, SIZE)
    assert image.dtype == np.float32
    assert np.all(np.isfinite(image))
    assert float(image.std()) > 0.5 * np.sqrt(expected)
    assert float(np.ptp(image)) > 1.0
    # not a constant row/column pattern either: both axes vary
    assert float(image.std(axis=0).mean()) > 0.1
    assert float(image.std(axis=1).mean()) > 0.1
    # unit variance (a phasor preset: its profile's) on average: a single image is within a
    # loose band
    assert 0.6 * expected < float(image.var()) < 1.5 * expected
    assert abs(float(image.mean())) < 0.5


@pytest.mark.parametrize("path", STATIONARY, ids=[path.stem for path in STATIONARY])
def test_preset_spectrum_matches_theory(path: Path) -> None:
    report = _report(path)
    assert report.fidelity < FIDELITY_THRESHOLD, (
        f"{path.name}: fidelity {report.fidelity:.3f} >= {FIDELITY_THRESHOLD}"
    )
    assert report.matches


def test_phasor_presets_show_off_the_profiles() -> None:
    profiles = {designer.load_spec(path).output.profile for path in PHASOR}
    assert len(PHASOR) >= 2 and {"square", "sawtooth"} <= profiles


@pytest.mark.parametrize("path", PHASOR, ids=[path.stem for path in PHASOR])
def test_phasor_preset_values_are_the_profile(path: Path) -> None:
    spec, channels = _channels(path)
    value = channels[:, :, 0]
    assert value.min() >= -1.0 and value.max() <= 1.0
    if spec.output.profile == "square":
        assert set(np.unique(value).tolist()) == {-1.0, 1.0}
    # the value is the profile of the phase channel: sawtooth = 2 * phase - 1 exactly but for
    # float32 rounding, the others through their formulas (see designer.phasor)
    angle = 2 * np.pi * (channels[:, :, 1].astype(np.float64) - 0.5)
    if spec.output.profile == "sawtooth":
        assert np.max(np.abs(value - angle / np.pi)) < 1e-5
    elif spec.output.profile == "sine":
        assert np.max(np.abs(value - np.sin(angle))) < 1e-5


# ---- varied presets: the local check ----------------------------------------------------------

LOCAL_FRACTION = 0.3
"""Side of a local window as a fraction of the view's (0.6 units of a 2-unit view)."""
LOCAL_PIXELS = 256  # per side: 64-pixel Welch segments, as the stationary check
LOCAL_SEEDS = 3
LOCAL_POINTS = 3
CANDIDATES = 5  # per side of the grid of candidate windows over the view
CALM_TURN = 10.0  # degrees
CALM_SCALE = 0.2  # relative
CALM_SHARE = 0.1  # of a region's share of the impulses


def _frozen_at(spec: NoiseSpec, point: tuple[float, float]) -> NoiseSpec:
    frozen = local_design(spec, point)
    assert frozen is not None, f"every mask is 0 at {point}"
    return frozen


def _spread(spec: NoiseSpec, window: tuple[float, float, float, float]) -> tuple[float, ...]:
    """How far the fields move over a window: the largest turn (degrees, modulo 180), relative
    frequency change and change of a region's share, between its centre and its corners and
    edge midpoints."""
    x0, y0, x1, y1 = window
    centre = _frozen_at(spec, ((x0 + x1) / 2, (y0 + y1) / 2))

    def fields(design: NoiseSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        weights = np.array([region.weight for region in design.regions])
        return (
            np.array([region.orientation[0] for region in design.regions]),
            np.array([region.frequency[0] for region in design.regions]),
            weights / weights.sum(),
        )

    turn0, frequency0, share0 = fields(centre)
    turn = scale = share = 0.0
    for x in (x0, (x0 + x1) / 2, x1):
        for y in (y0, (y0 + y1) / 2, y1):
            here_turn, here_frequency, here_share = fields(_frozen_at(spec, (x, y)))
            turn = max(turn, float(np.max(np.abs((here_turn - turn0 + 90.0) % 180.0 - 90.0))))
            scale = max(scale, float(np.max(np.abs(here_frequency / frequency0 - 1.0))))
            share = max(share, float(np.max(np.abs(here_share - share0))))
    return turn, scale, share


def calm_windows(spec: NoiseSpec) -> list[tuple[float, float, float, float]]:
    """The :data:`LOCAL_POINTS` windows of a grid of candidates (side :data:`LOCAL_FRACTION` of
    the view, inside it) over which the fields move least, each within the calm limits."""
    x0, y0, x1, y1 = spec.view.window
    side = (LOCAL_FRACTION * (x1 - x0), LOCAL_FRACTION * (y1 - y0))
    scored = []
    for i in range(CANDIDATES):
        for j in range(CANDIDATES):
            cx = x0 + side[0] / 2 + (x1 - x0 - side[0]) * i / (CANDIDATES - 1)
            cy = y0 + side[1] / 2 + (y1 - y0 - side[1]) * j / (CANDIDATES - 1)
            window = (cx - side[0] / 2, cy - side[1] / 2, cx + side[0] / 2, cy + side[1] / 2)
            turn, scale, share = _spread(spec, window)
            if turn <= CALM_TURN and scale <= CALM_SCALE and share <= CALM_SHARE:
                scored.append((turn / CALM_TURN + scale / CALM_SCALE + share / CALM_SHARE, window))
    scored.sort()
    return [window for _, window in scored[:LOCAL_POINTS]]


def local_fidelity(spec: NoiseSpec, window: tuple[float, float, float, float]) -> float:
    """TV distance of the window's Welch spectrum, averaged over :data:`LOCAL_SEEDS` seeds, from
    the expected Welch spectrum of the design frozen at the window's centre (a phasor preset:
    of ``Re Z`` against the Gabor noise's theory)."""
    x0, y0, x1, y1 = window
    spacing = ((x1 - x0) / LOCAL_PIXELS, (y1 - y0) / LOCAL_PIXELS)
    frozen = _frozen_at(spec, ((x0 + x1) / 2, (y0 + y1) / 2))
    if spec.output.phasor:
        frozen = replace(frozen, output={"mode": "gabor"})
    total = None
    for k in range(LOCAL_SEEDS):
        seeded = replace(spec, seed=spec.seed + k).located(spec.source)
        if spec.output.phasor:
            channels = designer.render(
                seeded,
                LOCAL_PIXELS,
                LOCAL_PIXELS,
                window=window,
                backend="cpu",
                channels=("value", "phase", "intensity"),
            )
            image = real_part(channels[:, :, 1], channels[:, :, 2])
        else:
            image = designer.render(
                seeded, LOCAL_PIXELS, LOCAL_PIXELS, window=window, backend="cpu"
            )
        fx, fy, measured = measured_spectrum(image, spacing, DEFAULT_SEGMENT)
        total = measured if total is None else total + measured
    assert total is not None
    _, _, expected = expected_welch_spectrum(frozen, (len(fy), len(fx)), spacing)
    return fidelity(total, expected)


@pytest.mark.parametrize("path", VARIED, ids=[path.stem for path in VARIED])
def test_varied_preset_local_spectra_match_local_theory(path: Path) -> None:
    """The local check of a varied preset, in place of the stationary one.

    Windows: side 0.3 of the view's (:data:`LOCAL_FRACTION`), rendered at 256 x 256 pixels
    (64-pixel Welch segments, as the stationary check), the :data:`LOCAL_POINTS` = 3 calmest
    of a 5 x 5 grid of candidates over the view: over each the fields move by at most 10
    degrees, 20 % in frequency and 0.1 in a region's share (a preset must have such zones to be
    checkable). Tolerance: the Welch spectrum averaged over 3 seeds (the preset's and the next
    two) is within ``FIDELITY_THRESHOLD`` (0.15, TV distance) of the expected Welch spectrum
    of the design frozen at the window's centre. Averaging seeds brings the estimator's floor
    for windows of a few kernel radii down to about 0.05-0.08 (one seed: 0.05-0.2 for the
    fabric, whose line spectrum is the noisiest); fields that move within the limits add a
    few hundredths (measured on the presets: 0.03-0.09 averaged).
    """
    spec = designer.load_spec(path)
    windows = calm_windows(spec)
    assert len(windows) == LOCAL_POINTS, f"{path.name}: too few calm zones for the local check"
    for window in windows:
        score = local_fidelity(spec, window)
        assert score < FIDELITY_THRESHOLD, f"{path.name} at {window}: fidelity {score:.3f}"
