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
from designer.fields import field_image_path
from designer.phasor import real_part
from designer.spec import NAMED_COLORMAPS, NoiseSpec, dumps_spec, parse_spec, replace
from designer.spectrum import (
    FIDELITY_THRESHOLD,
    LOCAL_POINTS,
    SpectrumReport,
    local_check,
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


@pytest.mark.parametrize("path", VARIED, ids=[path.stem for path in VARIED])
def test_varied_preset_local_spectra_match_local_theory(path: Path) -> None:
    """The local check of a varied preset, in place of the stationary one
    (:func:`designer.spectrum.local_check`, the rule the gallery's cards use too).

    Windows: side 0.3 of the view's, rendered at 256 x 256 pixels (64-pixel Welch segments,
    as the stationary check), the 3 calmest of a 5 x 5 grid of candidates over the view: over
    each the fields move by at most 10 degrees, 20 % in frequency and 0.1 in a region's share
    (a preset must have such zones to be checkable). Tolerance: the Welch spectrum averaged
    over 3 seeds (the preset's and the next two) is within ``FIDELITY_THRESHOLD`` (0.15, TV
    distance) of the expected Welch spectrum of the design frozen at the window's centre.
    Averaging seeds brings the estimator's floor for windows of a few kernel radii down to
    about 0.05-0.08 (one seed: 0.05-0.2 for the fabric, whose line spectrum is the noisiest);
    fields that move within the limits add a few hundredths (measured on the presets:
    0.03-0.09 averaged).
    """
    spec = designer.load_spec(path)
    check = local_check(spec, backend="cpu")
    assert len(check.windows) == LOCAL_POINTS, (
        f"{path.name}: too few calm zones for the local check"
    )
    for window, score in zip(check.windows, check.scores, strict=True):
        assert score < FIDELITY_THRESHOLD, f"{path.name} at {window}: fidelity {score:.3f}"
    assert check.matches
