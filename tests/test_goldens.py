"""Same spec, same pixels: the CPU reference against the committed goldens, bit for bit.

``tests/data/goldens/`` (written by ``make goldens``, see ``tests/goldens.py``) pins the hash,
the per-cell stream, the Poisson tables, the impulses of a few cells and a 32 x 32 render of
every shipped preset. CPU and GPU are also held to each other elsewhere; these tests hold
both to fixed values, so a change of anything they share fails here. A deliberate change
bumps :data:`designer.version.RENDERER_VERSION` and regenerates the goldens.

Exactness: hash values, Poisson tables, impulse counts, positions and weights are integers or
float32 values made exactly from integers, compared with ``==``. Frequencies go through
``cos``/``sin``, which are not correctly rounded and may differ by an ulp between libm and
SIMD builds, so they are compared to 1e-13 relative (a real change of sampling moves them by
far more). Preset renders are float32 and compared bit for bit (``tobytes``), as the issue
asks: the float64 kernel sums are rounded to float32, where an ulp-level float64 difference
almost never shows.
"""

from __future__ import annotations

import io
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from goldens import (
    CELL_SEED_INPUTS,
    GOLDEN_DIR,
    IMPULSE_CELLS,
    PCG_INPUTS,
    POISSON_MEANS,
    PRESET_DIR,
    PRESET_SIZE,
    PRESET_SUBDIR,
    REGENERATE,
    RENDER_SIZE,
    RENDER_SPECS,
    ROOT,
    VECTORS_FILE,
    cell_impulses,
    cell_key,
    cell_seed_key,
    compute_vectors,
    load_preset_golden,
    load_vectors,
    preset_golden_path,
    preset_paths,
    regenerate,
    render_preset,
    render_spec,
    spec_render,
)

import designer
from designer.gallery import RENDER_VERSION
from designer.params import noise_params, poisson_cdf_table
from designer.prng import cell_seed, pcg
from designer.version import RENDERER_VERSION

PRESETS = preset_paths()
MASK32 = 0xFFFFFFFF


@pytest.fixture(scope="module")
def vectors() -> dict[str, Any]:
    data = load_vectors()
    assert data is not None, f"{GOLDEN_DIR / VECTORS_FILE} is missing: run `{REGENERATE}`"
    return data


def test_goldens_are_for_this_renderer_version(vectors: dict[str, Any]) -> None:
    assert vectors["renderer_version"] == RENDERER_VERSION, (
        f"designer.version.RENDERER_VERSION is {RENDERER_VERSION} but the goldens were made "
        f"with {vectors['renderer_version']}: run `{REGENERATE}`"
    )
    assert RENDER_VERSION == RENDERER_VERSION  # the gallery's cache key uses the same one


def test_vectors_cover_every_input(vectors: dict[str, Any]) -> None:
    """The JSON holds a value for every input listed in tests/goldens.py (none forgotten)."""
    assert set(vectors["pcg"]) == {str(v) for v in PCG_INPUTS}
    assert set(vectors["cell_seed"]) == {cell_seed_key(s, c) for s, c in CELL_SEED_INPUTS}
    assert set(vectors["poisson_cdf_bits"]) == {repr(m) for m in POISSON_MEANS}
    for name, cells in IMPULSE_CELLS.items():
        assert set(vectors["impulses"][name]) == {cell_key(c) for c in cells}
    assert set(vectors["renders"]) == set(RENDER_SPECS)


# -- the hash, checked against an independent transcription of docs/ALGORITHM.md -------------


def _pcg_int(value: int) -> int:
    """PCG-RXS-M-XS on Python ints (Jarzynski & Olano 2020), written from docs/ALGORITHM.md."""
    state = (value * 747796405 + 2891336453) & MASK32
    word = (((state >> ((state >> 28) + 4)) ^ state) * 277803737) & MASK32
    return (word >> 22) ^ word


def test_golden_hash_values_are_the_papers_pcg(vectors: dict[str, Any]) -> None:
    """The goldens themselves are the documented hash, not whatever the code gave once."""
    for value, expected in vectors["pcg"].items():
        assert _pcg_int(int(value)) == expected, value
    for key, expected in vectors["cell_seed"].items():
        seed, cell = key.split(":")
        hashed = _pcg_int(int(seed))
        for coordinate in cell.split(","):
            hashed = _pcg_int((hashed + int(coordinate)) & MASK32)  # two's complement
        assert hashed == expected, key


def test_pcg_matches_goldens(vectors: dict[str, Any]) -> None:
    inputs = np.array(PCG_INPUTS, dtype=np.uint64).astype(np.uint32)
    computed = {str(v): int(h) for v, h in zip(PCG_INPUTS, pcg(inputs), strict=True)}
    assert computed == vectors["pcg"]


def test_cell_seed_matches_goldens(vectors: dict[str, Any]) -> None:
    for seed, cell in CELL_SEED_INPUTS:
        key = cell_seed_key(seed, cell)
        assert int(cell_seed(seed, [cell])[0]) == vectors["cell_seed"][key], key


def test_poisson_tables_match_goldens(vectors: dict[str, Any]) -> None:
    for mean in POISSON_MEANS:
        bits = poisson_cdf_table(mean).view(np.uint32).tolist()
        assert bits == vectors["poisson_cdf_bits"][repr(mean)], mean


@pytest.mark.parametrize("name", list(IMPULSE_CELLS))
def test_impulses_match_goldens(vectors: dict[str, Any], name: str) -> None:
    assert sum(vectors["impulses"][name][cell_key(c)]["count"] for c in IMPULSE_CELLS[name]) > 5
    for cell in IMPULSE_CELLS[name]:
        expected = vectors["impulses"][name][cell_key(cell)]
        computed = cell_impulses(name, cell)
        where = f"{name} cell {cell_key(cell)}"
        assert computed["count"] == expected["count"], where
        assert computed["position"] == expected["position"], where  # float32, exact
        assert computed["weight"] == expected["weight"], where  # float32, exact
        np.testing.assert_allclose(
            np.asarray(computed["frequency"], dtype=np.float64).reshape(-1),
            np.asarray(expected["frequency"], dtype=np.float64).reshape(-1),
            rtol=1e-13,
            atol=0.0,
            err_msg=where,
        )


def test_compute_vectors_is_what_is_committed(vectors: dict[str, Any]) -> None:
    """The whole file at once (catches a key added to the generator but not to the tests)."""
    committed = {key: value for key, value in vectors.items() if key != "renderer_version"}
    computed = compute_vectors()
    assert computed.keys() == committed.keys()
    for key in ("pcg", "cell_seed", "poisson_cdf_bits"):
        assert computed[key] == committed[key], key


# -- every preset's pixels --------------------------------------------------------------------


@pytest.mark.parametrize("path", PRESETS, ids=[path.stem for path in PRESETS])
def test_preset_render_matches_golden_bit_for_bit(path: Path) -> None:
    golden = load_preset_golden(path.stem)
    assert golden is not None, (
        f"no golden render for {path.relative_to(ROOT)} "
        f"({preset_golden_path(path.stem).relative_to(ROOT)}): "
        f"run `{REGENERATE}` and commit it"
    )
    assert golden.dtype == np.float32 and golden.shape == (PRESET_SIZE, PRESET_SIZE)
    image = render_preset(path)
    assert image.dtype == np.float32 and image.shape == golden.shape
    if image.tobytes() != golden.tobytes():
        difference = np.abs(image.astype(np.float64) - golden)
        pytest.fail(
            f"{path.name}: the CPU render differs from its golden at "
            f"{int(np.count_nonzero(difference))} of {difference.size} pixels "
            f"(max |render - golden| = {difference.max():.3g}). An accidental change of "
            "output is a bug; a deliberate one bumps designer.version.RENDERER_VERSION and "
            f"runs `{REGENERATE}`."
        )
    assert float(golden.std()) > 0.5  # a real noise image, not a constant


@pytest.mark.parametrize("name", list(RENDER_SPECS))
def test_fixed_spec_render_matches_golden_bit_for_bit(vectors: dict[str, Any], name: str) -> None:
    """The periodic spec of non-square period (2 x 1 units over [-0.5, 0.25, 1.5, 1.25]):
    29 x 14 cells, so its cells are not square either (P_x / k_x != P_y / k_y), which no
    preset's square window reaches; its render is pinned like the presets' (float32 values
    stored exactly) and it repeats with that period."""
    spec = render_spec(name)
    params = noise_params(spec)
    assert params.period == (2.0, 1.0) and params.period_cells == (29, 14)
    sides = [params.axis_cell_size(axis) for axis in (0, 1)]
    assert sides[0] != sides[1], sides
    width, height = RENDER_SIZE
    golden = np.asarray(vectors["renders"][name], dtype=np.float64)
    assert golden.shape == (height, width)
    assert np.array_equal(golden.astype(np.float32).astype(np.float64), golden)  # float32s
    image = spec_render(name)
    assert image.shape == (height, width) and image.dtype == np.float32
    different = int(np.count_nonzero(image.astype(np.float64) != golden))
    assert different == 0, (
        f"{name}: the CPU render differs from its golden at {different} of {image.size} "
        f"pixels (max {np.max(np.abs(image - golden)):.3g}); a deliberate change bumps "
        f"RENDERER_VERSION and runs `{REGENERATE}`"
    )
    assert float(golden.std()) > 0.5
    # and it is periodic with that period: a point and its translates by (2, 0) and (0, 1)
    points = np.random.default_rng(2).uniform([-0.5, 0.25], [1.5, 1.25], (16, 2))
    values = [designer.evaluate(spec, points + shift) for shift in ([0, 0], [2, 0], [0, -1])]
    assert np.allclose(values[0], values[1], atol=1e-5) and np.allclose(
        values[0], values[2], atol=1e-5
    )


def test_preset_goldens_are_the_public_render() -> None:
    """The golden render is ``designer.render`` of the spec over its window, 32 x 32."""
    path = PRESET_DIR / "lagae-demo.json"
    spec = designer.load_spec(path)
    x0, y0, x1, y1 = spec.view.window
    points = [[x0 + 0.5 * (x1 - x0) / PRESET_SIZE, y1 - 0.5 * (y1 - y0) / PRESET_SIZE]]
    golden = load_preset_golden("lagae-demo")
    assert golden is not None
    # pixel (row 0, column 0) is the top-left pixel centre (contract: Images)
    assert abs(float(designer.evaluate(spec, points)[0]) - float(golden[0, 0])) < 1e-5


def test_no_golden_without_a_preset() -> None:
    stems = {path.stem for path in PRESETS}
    orphans = sorted(
        path.name for path in (GOLDEN_DIR / PRESET_SUBDIR).glob("*.npy") if path.stem not in stems
    )
    assert orphans == [], f"goldens of removed presets: {orphans}; run `{REGENERATE}`"


# -- the generator refuses silent changes ----------------------------------------------------


def _copy(tmp_path: Path, stems: tuple[str, ...]) -> tuple[Path, Path]:
    goldens, presets = tmp_path / "goldens", tmp_path / "presets"
    (goldens / PRESET_SUBDIR).mkdir(parents=True)
    presets.mkdir()
    shutil.copyfile(GOLDEN_DIR / VECTORS_FILE, goldens / VECTORS_FILE)
    for stem in stems:
        shutil.copyfile(PRESET_DIR / f"{stem}.json", presets / f"{stem}.json")
        shutil.copyfile(preset_golden_path(stem), preset_golden_path(stem, goldens))
    return goldens, presets


def test_generator_is_a_no_op_on_the_committed_goldens(tmp_path: Path) -> None:
    goldens, presets = _copy(tmp_path, ("stripes", "default"))
    before = {p.name: p.read_bytes() for p in goldens.rglob("*") if p.is_file()}
    report = io.StringIO()
    assert regenerate(goldens, presets, out=report) == 0, report.getvalue()
    assert {p.name: p.read_bytes() for p in goldens.rglob("*") if p.is_file()} == before
    assert "0 added, 0 changed, 0 removed" in report.getvalue()


def test_generator_refuses_a_changed_value_without_a_version_bump(tmp_path: Path) -> None:
    goldens, presets = _copy(tmp_path, ("stripes", "default"))
    target = preset_golden_path("stripes", goldens)
    tampered = np.load(target)
    tampered[3, 4] += np.float32(1e-3)
    np.save(target, tampered)
    report = io.StringIO()
    assert regenerate(goldens, presets, out=report) == 1
    assert "refused" in report.getvalue() and "stripes.npy" in report.getvalue()
    assert "RENDERER_VERSION" in report.getvalue()
    np.testing.assert_array_equal(np.load(target), tampered)  # nothing written
    # a preset edited on purpose may change; so may anything after a version bump
    assert regenerate(goldens, presets, accept=["stripes"], out=io.StringIO()) == 0
    assert np.load(target).tobytes() == render_preset(presets / "stripes.json").tobytes()
    vectors = json.loads((goldens / VECTORS_FILE).read_text())
    vectors["pcg"]["0"] += 1
    (goldens / VECTORS_FILE).write_text(json.dumps(vectors))
    assert regenerate(goldens, presets, out=io.StringIO()) == 1
    bumped = RENDERER_VERSION + 1
    assert regenerate(goldens, presets, renderer_version=bumped, out=io.StringIO()) == 0
    assert load_vectors(goldens) == {**compute_vectors(), "renderer_version": bumped}


def test_generator_adds_new_presets_and_drops_removed_ones(tmp_path: Path) -> None:
    goldens, presets = _copy(tmp_path, ("stripes",))
    shutil.copyfile(PRESET_DIR / "wood-grain.json", presets / "wood-grain.json")
    np.save(goldens / PRESET_SUBDIR / "gone.npy", np.zeros((2, 2), dtype=np.float32))
    report = io.StringIO()
    assert regenerate(goldens, presets, out=report) == 0, report.getvalue()
    assert "1 added, 0 changed, 1 removed" in report.getvalue()
    assert not (goldens / PRESET_SUBDIR / "gone.npy").exists()
    committed = load_preset_golden("wood-grain")
    assert committed is not None
    assert np.load(preset_golden_path("wood-grain", goldens)).tobytes() == committed.tobytes()
