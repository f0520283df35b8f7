"""The shipped presets: valid, described, colourful, non-degenerate, and true to their theory.

Each preset is rendered once at 256 x 256 on the CPU reference: the size from which the
spectrum module documents its fidelity verdict as reliable (Welch, 64-pixel segments).
A phasor preset (``output.mode == "phasor"``) is rendered with its phase and intensity
channels too: its value is a profile of ``arg Z`` (checked against the profile's statistics),
and the spectrum check is of ``Re Z``, the Gabor noise, whose theory is known.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

import designer
from designer.phasor import real_part
from designer.spec import NAMED_COLORMAPS, NoiseSpec, dumps_spec, parse_spec, replace
from designer.spectrum import FIDELITY_THRESHOLD, SpectrumReport, spectrum_report

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"
PRESETS = sorted(PRESET_DIR.glob("*.json"))
IDS = [path.stem for path in PRESETS]
SIZE = 256  # designer.spectrum: the fidelity test needs at least about 256 x 256 pixels
PHASOR = [path for path in PRESETS if designer.load_spec(path).output.phasor]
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
    # the file is a stable, canonical spec: it round-trips through the writer
    assert parse_spec(dumps_spec(spec)) == spec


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


@pytest.mark.parametrize("path", PRESETS, ids=IDS)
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
