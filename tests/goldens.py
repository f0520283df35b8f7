"""Golden vectors: committed values that pin the hash, the stream and every preset's pixels.

Not a test module: :mod:`test_goldens` (CPU, bit for bit) and ``gpu/test_gpu_goldens.py``
(GPU, within the renderer's documented precision) compare against the files in
``tests/data/goldens/`` that this script writes:

``vectors.json``
    ``renderer_version`` (:data:`designer.version.RENDERER_VERSION` when they were made),
    ``pcg`` and ``cell_seed`` of fixed inputs, the float32 Poisson CDF tables of a few means
    (as IEEE bit patterns) and the impulses (count, position, weight, frequency) of a few cells
    of two fixed specs, and ``renders``: 32 x 16 renders (float32 values, row 0 at the top)
    of :data:`RENDER_SPECS`, fixed specs that no preset covers (a periodic window of
    non-square period, 2 x 1 units, whose cells are not square either: 29 x 14 cells of
    2/29 x 1/14 units for a = 7.25).
``presets/<stem>.npy``
    For every ``presets/<stem>.json``: ``designer.render(spec, 32, 32, backend="cpu")`` over
    its ``view.window``, float32 (H, W) = (32, 32), about 4 KiB each.

Regenerate with ``make goldens`` (``python tests/goldens.py``), which is **not** part of
``make test``: an accidental change of output must fail the tests, not rewrite their
expectations. The script adds the goldens of new presets and drops those of removed ones
freely, but refuses to change an existing value while ``RENDERER_VERSION`` is the version the
goldens were made with: a deliberate change of output bumps ``RENDERER_VERSION`` first. A
preset edited on purpose is named with ``--accept STEM`` (``make goldens ACCEPT=STEM``).
"""

from __future__ import annotations

import argparse
import io
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import designer
from designer.atomic import write_bytes, write_text
from designer.params import noise_params, poisson_cdf_table
from designer.prng import cell_seed, pcg
from designer.reference import generate_impulses
from designer.spec import NoiseSpec, parse_spec
from designer.version import RENDERER_VERSION

ROOT = Path(__file__).resolve().parent.parent
PRESET_DIR = ROOT / "presets"
GOLDEN_DIR = Path(__file__).resolve().parent / "data" / "goldens"
VECTORS_FILE = "vectors.json"
PRESET_SUBDIR = "presets"
PRESET_SIZE = 32
"""Width and height of each preset's golden render, pixels."""

REGENERATE = "make goldens"

PCG_INPUTS = (0, 1, 2, 3, 255, 65535, 65536, 12345678, 2**31 - 1, 2**31, 2891336453, 2**32 - 1)

CELL_SEED_INPUTS: tuple[tuple[int, tuple[int, ...]], ...] = (
    (0, (0, 0)),
    (0, (1, 0)),
    (0, (0, 1)),
    (0, (-1, -1)),
    (7, (123, -456)),
    (2**32 - 1, (2**31 - 9, -(2**31) + 8)),
    (0, (0, 0, 0)),
    (3, (-1, 2, -3)),
    (12345, (100000, -3, 0)),
    (2**32 - 1, (2**31 - 9, -(2**31) + 8, 5)),
)

POISSON_MEANS = (0.3, 64 / (4 * math.pi), 48 / (4 * math.pi), 40.0)
"""Means per cell: small, the 2D default (n = 64 impulses per kernel), the mixture spec's
(n = 48), and the table's documented maximum."""

IMPULSE_SPECS: dict[str, dict[str, Any]] = {
    "2d-mixture": {
        "seed": 12345,
        "kernel": {"bandwidth": 10, "truncation": 0.05, "impulses_per_kernel": 48},
        "regions": [
            {"frequency": [8, 12], "orientation": [0, 90], "weight": 1.0},
            {"frequency": [20, 20], "orientation": [120, 120], "weight": 2.0},
            {"frequency": [4, 30], "orientation": [0, 360], "weight": 0.5},
        ],
    },
    "solid-bands": {
        "seed": 2**32 - 1,
        "dimension": "solid",
        "kernel": {"bandwidth": 9, "truncation": 0.2, "impulses_per_kernel": 100},
        "regions": [
            {"frequency": [12, 12], "orientation": [45, 45], "elevation": [30, 30]},
            {"frequency": [5, 9], "orientation": [0, 180], "elevation": [-20, 60], "weight": 3},
        ],
    },
}
"""Fixed specs (written here, not presets, so that editing a preset cannot move them)."""

RENDER_SPECS: dict[str, dict[str, Any]] = {
    "periodic-2x1": {
        "seed": 31,
        "kernel": {"bandwidth": 7.25, "truncation": 0.05, "impulses_per_kernel": 40},
        "regions": [
            {"frequency": [6, 9], "orientation": [20, 70], "weight": 1.0},
            {"frequency": [3, 4], "orientation": [0, 360], "weight": 0.5},
        ],
        "view": {"window": [-0.5, 0.25, 1.5, 1.25], "periodic": True},
    },
}
"""Fixed specs whose renders ``vectors.json`` pins (``renders``), beside the presets'."""

RENDER_SIZE = (32, 16)
"""Width and height of the renders of :data:`RENDER_SPECS`, pixels (square pixels on 2 x 1)."""

IMPULSE_CELLS: dict[str, tuple[tuple[int, ...], ...]] = {
    "2d-mixture": ((0, 0), (-1, -1), (7, -2), (100000, -3), (2**31 - 9, -(2**31) + 8)),
    "solid-bands": ((0, 0, 0), (-1, -1, -1), (5, -7, 123456)),
}


# --------------------------------------------------------------------------------------------
# What the goldens hold


def impulse_spec(name: str) -> NoiseSpec:
    """One of :data:`IMPULSE_SPECS` as a validated spec."""
    data: dict[str, Any] = {"format": "gabor-noise-spec", "version": 1, "name": name}
    data.update(IMPULSE_SPECS[name])
    return parse_spec(data)


def render_spec(name: str) -> NoiseSpec:
    """One of :data:`RENDER_SPECS` as a validated spec (version 3: ``view.periodic``)."""
    data: dict[str, Any] = {"format": "gabor-noise-spec", "version": 3, "name": name}
    data.update(RENDER_SPECS[name])
    return parse_spec(data)


def spec_render(name: str) -> NDArray[np.float32]:
    """The golden render of :data:`RENDER_SPECS` ``[name]``: numpy reference over its window.

    Returns
    -------
    image : ndarray of float32, shape (16, 32)
    """
    width, height = RENDER_SIZE
    return designer.render(render_spec(name), width, height, backend="cpu")


def cell_key(cell: Sequence[int]) -> str:
    """Key of a cell in ``vectors.json``: ``"x,y"`` or ``"x,y,z"``."""
    return ",".join(str(int(c)) for c in cell)


def cell_seed_key(seed: int, cell: Sequence[int]) -> str:
    """Key of a ``cell_seed`` input in ``vectors.json``: ``"seed:x,y[,z]"``."""
    return f"{seed}:{cell_key(cell)}"


def cell_impulses(name: str, cell: Sequence[int]) -> dict[str, Any]:
    """The impulses of one cell of :data:`IMPULSE_SPECS` ``[name]``, as JSON-ready lists.

    Returns
    -------
    dict
        ``count`` (int), ``position`` (K x D, float32 values in cell units), ``weight`` (K,
        float32 values in [-1, 1)), ``frequency`` (K x D, float64, cycles per cell).
    """
    params = noise_params(impulse_spec(name))
    impulses = generate_impulses(params, np.asarray([cell], dtype=np.int64))
    return {
        "count": int(impulses.cell_count[0]),
        "position": impulses.position.astype(np.float64).tolist(),
        "weight": impulses.weight.tolist(),
        "frequency": impulses.frequency.tolist(),
    }


def compute_vectors() -> dict[str, Any]:
    """Every value of ``vectors.json`` except ``renderer_version``, from the current code."""
    return {
        "pcg": {str(v): int(pcg(v)[0]) for v in PCG_INPUTS},
        "cell_seed": {
            cell_seed_key(seed, cell): int(cell_seed(seed, [cell])[0])
            for seed, cell in CELL_SEED_INPUTS
        },
        "poisson_cdf_bits": {
            repr(mean): [int(b) for b in poisson_cdf_table(mean).view(np.uint32)]
            for mean in POISSON_MEANS
        },
        "impulses": {
            name: {cell_key(cell): cell_impulses(name, cell) for cell in cells}
            for name, cells in IMPULSE_CELLS.items()
        },
        "renders": {
            name: spec_render(name).astype(np.float64).tolist() for name in RENDER_SPECS
        },
    }


def preset_paths(preset_dir: Path = PRESET_DIR) -> list[Path]:
    """The preset files whose renders are pinned, sorted."""
    return sorted(preset_dir.glob("*.json"))


def render_preset(path: Path) -> NDArray[np.float32]:
    """A preset's golden render: 32 x 32 over its ``view.window``, numpy reference.

    Returns
    -------
    image : ndarray of float32, shape (32, 32)
    """
    spec = designer.load_spec(path)
    return designer.render(spec, PRESET_SIZE, PRESET_SIZE, backend="cpu")


def load_vectors(golden_dir: Path = GOLDEN_DIR) -> dict[str, Any] | None:
    """``vectors.json`` as committed, or None when it is missing."""
    path = golden_dir / VECTORS_FILE
    if not path.is_file():
        return None
    data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    return data


def preset_golden_path(stem: str, golden_dir: Path = GOLDEN_DIR) -> Path:
    """Where the golden render of ``presets/<stem>.json`` lives."""
    return golden_dir / PRESET_SUBDIR / f"{stem}.npy"


def load_preset_golden(stem: str, golden_dir: Path = GOLDEN_DIR) -> NDArray[np.float32] | None:
    """The committed golden render of a preset, or None when it is missing."""
    path = preset_golden_path(stem, golden_dir)
    if not path.is_file():
        return None
    image: NDArray[np.float32] = np.load(path, allow_pickle=False)
    return image


def differences(old: Any, new: Any, where: str = "") -> list[str]:
    """Paths (``impulses.2d-mixture.0,0.weight``) at which two JSON-like values differ.

    Keys present only in ``new`` are additions, not differences; keys only in ``old`` are
    removals, also not differences (the inputs lists changed, not the code's output).
    """
    if isinstance(old, dict) and isinstance(new, dict):
        found: list[str] = []
        for key in old.keys() & new.keys():
            found += differences(old[key], new[key], f"{where}.{key}" if where else str(key))
        return sorted(found)
    return [] if old == new else [where]


# --------------------------------------------------------------------------------------------
# The generator


def _npy_bytes(image: NDArray[np.float32]) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, np.ascontiguousarray(image, dtype=np.float32), allow_pickle=False)
    return buffer.getvalue()


def regenerate(
    golden_dir: Path = GOLDEN_DIR,
    preset_dir: Path = PRESET_DIR,
    accept: Sequence[str] = (),
    renderer_version: int = RENDERER_VERSION,
    out: Any = sys.stdout,
) -> int:
    """Write the goldens from the current code, refusing silent changes of existing values.

    Parameters
    ----------
    golden_dir, preset_dir : Path
        Where the goldens go and where the presets are.
    accept : sequence of str
        Stems of presets edited on purpose, whose golden may change without a version bump.
    renderer_version : int
        The version to record (:data:`designer.version.RENDERER_VERSION`).
    out : file
        Where the summary goes.

    Returns
    -------
    int
        0 when written (or already up to date), 1 when refused (nothing is written then).
    """
    old_vectors = load_vectors(golden_dir)
    old_version = None if old_vectors is None else int(old_vectors["renderer_version"])
    new_vectors = {"renderer_version": renderer_version, **compute_vectors()}

    presets = {path.stem: path for path in preset_paths(preset_dir)}
    unknown = sorted(set(accept) - presets.keys())
    if unknown:
        print(f"error: --accept {', '.join(unknown)}: no such preset in {preset_dir}", file=out)
        return 1
    renders = {stem: render_preset(path) for stem, path in presets.items()}
    old_renders = {stem: load_preset_golden(stem, golden_dir) for stem in presets}

    changed: list[str] = []
    if old_vectors is not None:
        old_values = {key: value for key, value in old_vectors.items() if key != "renderer_version"}
        changed += [f"{VECTORS_FILE}: {path}" for path in differences(old_values, new_vectors)]
    for stem, image in renders.items():
        old = old_renders[stem]
        if old is not None and stem not in accept and _npy_bytes(old) != _npy_bytes(image):
            worst = math.inf
            if old.shape == image.shape:
                worst = float(np.max(np.abs(old.astype(np.float64) - image)))
            changed.append(f"{PRESET_SUBDIR}/{stem}.npy: max |new - golden| = {worst:.3g}")

    if old_version is not None and renderer_version < old_version:
        print(
            f"error: RENDERER_VERSION {renderer_version} is below the goldens' {old_version}",
            file=out,
        )
        return 1
    if changed and old_version == renderer_version:
        print(
            f"refused: {len(changed)} golden value(s) would change while RENDERER_VERSION is "
            f"still {renderer_version}, the version the goldens were made with:",
            file=out,
        )
        for line in changed:
            print(f"  {line}", file=out)
        print(
            "A deliberate change of output: bump RENDERER_VERSION in designer/version.py, then "
            f"run `{REGENERATE}` again. A preset edited on purpose: "
            f"`{REGENERATE} ACCEPT=<stem>`. Anything else is a bug: the tests fail on it.",
            file=out,
        )
        return 1

    golden_dir.mkdir(parents=True, exist_ok=True)
    (golden_dir / PRESET_SUBDIR).mkdir(exist_ok=True)
    vectors_text = json.dumps(new_vectors, indent=1) + "\n"
    vectors_path = golden_dir / VECTORS_FILE
    if not vectors_path.is_file() or vectors_path.read_text(encoding="utf-8") != vectors_text:
        write_text(vectors_path, vectors_text)
    added = updated = 0
    for stem, image in renders.items():
        target = preset_golden_path(stem, golden_dir)
        data = _npy_bytes(image)
        if not target.is_file():
            added += 1
        elif target.read_bytes() != data:
            updated += 1
        else:
            continue
        write_bytes(target, data)
    removed = 0
    for stale in sorted((golden_dir / PRESET_SUBDIR).glob("*.npy")):
        if stale.stem not in presets:
            stale.unlink()
            removed += 1
    print(
        f"goldens in {golden_dir} (renderer version {renderer_version}): "
        f"{len(renders)} presets, {added} added, {updated} changed, {removed} removed; "
        f"{len(changed)} value(s) changed",
        file=out,
    )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Command line of ``make goldens``."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--accept",
        nargs="*",
        default=[],
        metavar="STEM",
        help="presets edited on purpose whose golden may change without a version bump",
    )
    parser.add_argument("--goldens", type=Path, default=GOLDEN_DIR, help="golden directory")
    parser.add_argument("--presets", type=Path, default=PRESET_DIR, help="preset directory")
    args = parser.parse_args(argv)
    return regenerate(args.goldens, args.presets, args.accept)


if __name__ == "__main__":
    sys.exit(main())
