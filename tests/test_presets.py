"""The shipped presets: valid, described, colourful, non-degenerate, and true to their theory.

Each preset is rendered once at 256 x 256 on the CPU reference: the size from which the
spectrum module documents its fidelity verdict as reliable (Welch, 64-pixel segments).
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

import designer
from designer.spec import NAMED_COLORMAPS, NoiseSpec, dumps_spec, parse_spec
from designer.spectrum import FIDELITY_THRESHOLD, SpectrumReport, spectrum_report

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"
PRESETS = sorted(PRESET_DIR.glob("*.json"))
IDS = [path.stem for path in PRESETS]
SIZE = 256  # designer.spectrum: the fidelity test needs at least about 256 x 256 pixels


@functools.cache
def _render(path: Path) -> tuple[NoiseSpec, NDArray[np.float32]]:
    spec = designer.load_spec(path)
    return spec, designer.render(spec, SIZE, SIZE, backend="cpu")


@functools.cache
def _report(path: Path) -> SpectrumReport:
    spec, image = _render(path)
    x0, y0, x1, y1 = spec.view.window
    return spectrum_report(spec, image, ((x1 - x0) / SIZE, (y1 - y0) / SIZE))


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
    _, image = _render(path)
    assert image.shape == (SIZE, SIZE)
    assert image.dtype == np.float32
    assert np.all(np.isfinite(image))
    assert float(image.std()) > 0.5
    assert float(np.ptp(image)) > 1.0
    # not a constant row/column pattern either: both axes vary
    assert float(image.std(axis=0).mean()) > 0.1
    assert float(image.std(axis=1).mean()) > 0.1
    # unit variance on average: a single image is within a loose band
    assert 0.6 < float(image.var()) < 1.5
    assert abs(float(image.mean())) < 0.5


@pytest.mark.parametrize("path", PRESETS, ids=IDS)
def test_preset_spectrum_matches_theory(path: Path) -> None:
    report = _report(path)
    assert report.fidelity < FIDELITY_THRESHOLD, (
        f"{path.name}: fidelity {report.fidelity:.3f} >= {FIDELITY_THRESHOLD}"
    )
    assert report.matches
