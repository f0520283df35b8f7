"""Helpers of the export-target tests (hlsl, wgsl, osl, mtlx): the specs, the test points and
the comparison with ``designer.evaluate``.

Every target is compiled and run by a real implementation (glslang + SPIRV-Cross + Mesa for
HLSL, wgpu on lavapipe for WGSL, Blender's Cycles for OSL, MaterialX's GLSL generator + glslang
for MaterialX) and compared with ``designer.evaluate`` at a grid of points near the view and,
for the cell form, far from the origin (x ~ 1e5), to 1e-3 (the contract's tolerance).
"""

from __future__ import annotations

import copy
import itertools
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from ci_guard import ci_requested
from numpy.typing import NDArray

import designer
from designer.colormap import apply_colormap, quantize
from designer.export import write_shader
from designer.export.mtlx import node_name
from designer.imageio import read_channels
from designer.params import noise_params, split_axis
from designer.spec import NoiseSpec, load_spec, parse_spec

TOLERANCE = 1e-3
GRID = 24  # points per side of each test grid

SPECS: dict[str, dict[str, Any]] = {
    "2d": {
        "seed": 12345,
        "kernel": {"bandwidth": 10, "truncation": 0.05, "impulses_per_kernel": 48},
        "regions": [
            {"frequency": [8, 12], "orientation": [0, 90], "weight": 1.0},
            {"frequency": [20, 20], "orientation": [120, 120], "weight": 2.0},
        ],
        "colormap": {"name": "viridis"},
        "view": {"window": [-0.3, 0.2, 0.7, 1.2]},
    },
    "solid": {
        "seed": 2**32 - 1,
        "dimension": "solid",
        "kernel": {"bandwidth": 12, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [10, 14], "orientation": [0, 360], "elevation": [-90, 90]}],
        "colormap": {"name": "magma"},
        "view": {"window": [0, 0, 1, 1], "z": 0.37},
    },
    "surface": {
        "seed": 6,
        "dimension": "surface",
        "kernel": {"bandwidth": 8, "truncation": 0.05, "impulses_per_kernel": 48},
        "regions": [
            {"frequency": [16, 16], "orientation": [30, 30], "elevation": [50, 50]},
            {"frequency": [6, 10], "orientation": [0, 360], "elevation": [-90, 90]},
        ],
        "view": {"window": [3, -1, 4, 0], "z": -0.4},
    },
    "16-regions": {
        "seed": 77,
        "kernel": {"bandwidth": 9, "truncation": 0.1, "impulses_per_kernel": 40},
        "regions": [
            {
                "frequency": [2 + 1.5 * i, 4 + 1.5 * i + (i % 3)],
                "orientation": [22.5 * i, 22.5 * i + 10 * (i % 2)],
                "weight": 0.5 + 0.25 * i,
            }
            for i in range(16)
        ],
        "colormap": {"stops": [[0, "#102030"], [0.5, "#ff8000"], [0.5, "#00ff00"], [1, "#fff"]]},
        "view": {"window": [0, 0, 1, 1]},
    },
    "periodic-2d": {
        "seed": 9,
        "kernel": {"bandwidth": 10, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [8, 14], "orientation": [0, 360]}],
        "view": {"window": [0.25, -0.5, 1.25, 0.25], "periodic": True},
    },
    "periodic-solid": {
        "seed": 21,
        "dimension": "solid",
        "kernel": {"bandwidth": 12, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [10, 10], "orientation": [0, 360], "elevation": [-30, 30]}],
        "colormap": {"name": "magma"},
        "view": {"window": [0, 0, 1, 0.5], "z": 0.1, "periodic": True},
    },
    "phasor-2d-sine": {
        "seed": 31,
        "kernel": {"bandwidth": 8, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [10, 14], "orientation": [20, 60]}],
        "colormap": {"name": "viridis"},
        "view": {"window": [0, 0, 1, 1]},
        "output": {"mode": "phasor", "profile": "sine"},
    },
    "phasor-solid-triangle": {
        "seed": 32,
        "dimension": "solid",
        "kernel": {"bandwidth": 10, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [8, 8], "orientation": [0, 360], "elevation": [-90, 90]}],
        "view": {"window": [0, 0, 1, 1], "z": 0.2},
        "output": {"mode": "phasor", "profile": "triangle"},
    },
    "phasor-surface-sawtooth": {
        "seed": 33,
        "dimension": "surface",
        "kernel": {"bandwidth": 8, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [9, 12], "orientation": [40, 50], "elevation": [0, 30]}],
        "view": {"window": [1, 1, 2, 2], "z": 0.5},
        "output": {"mode": "phasor", "profile": "sawtooth"},
    },
    "phasor-periodic-square": {
        "seed": 34,
        "kernel": {"bandwidth": 10, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [12, 12], "orientation": [0, 180]}],
        "view": {"window": [0, 0, 1, 1], "periodic": True},
        "output": {"mode": "phasor", "profile": "square"},
    },
}
"""The test designs: every dimension, one and 16 regions, hard colormap steps, periodic, the
four phasor profiles."""

# A far window: x ~ 1e5 noise units, where a float32 position resolves only ~0.008.
FAR_ORIGIN = (1.0e5 + 0.123, -3.0e4 + 0.456, 2.5e4 + 0.789)


def make_spec(name: str, version: int = 3) -> NoiseSpec:
    """The test spec ``name`` of :data:`SPECS`, written as spec ``version``."""
    data: dict[str, Any] = {
        "format": "gabor-noise-spec",
        "version": version,
        "name": f"export-{name}",
    }
    data.update(SPECS[name])
    return parse_spec(data)


ANIMATIONS: dict[str, tuple[str, dict[str, Any]]] = {
    "2d-free": ("2d", {"phase_speed": 1.5}),
    "2d-loop": ("2d", {"phase_speed": 2.0, "loop": 1.5}),
    "periodic-loop-drift": (
        "periodic-2d",
        {"phase_speed": 0.75, "drift": [0.4, -0.1], "loop": 3.0},
    ),
    "solid-drift": ("solid", {"phase_speed": 1.0, "drift": [0.1, 0.2]}),
    "surface-loop": ("surface", {"phase_speed": 1.0, "loop": 2.0}),
    "phasor-free": ("phasor-2d-sine", {"phase_speed": 0.5, "drift": [0.05, 0.02]}),
}
"""Animated test designs (spec version 4): a test spec of :data:`SPECS` and its ``animation``:
a free phase, a loop, a drifting loop on a periodic view, a drifting solid, a looping surface,
a drifting phasor."""

TIMES = (0.0, 0.37, 1234.5)
"""The frames every target's time forms are checked at, seconds."""

def frames_of(spec: NoiseSpec) -> tuple[float, ...]:
    """The frames to check an animated spec at: :data:`TIMES` (also for a drift that does not
    loop: the IR targets shift by ``drift t`` exactly in cells, docs/export.md; they were
    checked at 37.25 s while the shift was rounded to float32)."""
    assert spec.animation is not None
    return TIMES


def make_animated_spec(name: str) -> NoiseSpec:
    """The animated test spec ``name`` of :data:`ANIMATIONS` (version 4)."""
    base, animation = ANIMATIONS[name]
    data: dict[str, Any] = {"format": "gabor-noise-spec", "version": 4, "name": f"anim-{name}"}
    data.update(SPECS[base])
    data["animation"] = animation
    return parse_spec(data)


VARIED: dict[str, dict[str, Any]] = {
    "varied-procedural": {
        "variation": {
            "rotation": {"vortex": {"center": [0.2, 0.7]}},
            "frequency_scale": {
                "radial": {"center": [0.1, 0.6], "radius": 0.8, "values": [0.7, 1.3]}
            },
        },
        "masks": {1: {"linear": {"from": [-0.3, 0.2], "to": [0.7, 1.2], "values": [0, 1]}}},
    },
    "varied-image": {
        "variation": {
            "rotation": {"image": "rot.exr", "window": [-0.3, 0.2, 0.7, 1.2], "wrap": "repeat"}
        },
        "masks": {0: {"image": "mask.png", "window": [0.0, 0.4, 0.5, 1.0], "wrap": "clamp"}},
    },
    "varied-periodic": {
        "base": "periodic-2d",
        "variation": {
            "rotation": {"image": "rot.exr", "window": [0.25, -0.5, 1.25, 0.25], "wrap": "repeat"}
        },
        "masks": {},
    },
}
"""Designs that vary across the plane (spec version 4), on the "2d" test design: a vortex
rotation, a radial frequency scale and a linear mask (procedural: code only); an image
rotation (repeat, 64 x 72 pixels: the field atlas has two rows, so its row order is checked)
and an image mask (clamp, 5 x 4, over part of the view); a periodic view with a repeating image
rotation whose window is the period (the only image field a periodic view takes)."""


def make_varied_spec(name: str, folder: Path) -> NoiseSpec:
    """The varied test spec ``name`` of :data:`VARIED`, its maps and spec file in ``folder``."""
    import OpenImageIO as oiio

    rng = np.random.default_rng(5)
    rows, columns = np.mgrid[0:72, 0:64]
    rotation = 60 * np.sin(columns / 9.0) + 40 * np.cos(rows / 7.0)
    rotation += rng.uniform(-10, 10, rows.shape)
    mask = rng.integers(0, 256, (4, 5))
    for file_name, pixels, kind in (
        ("rot.exr", rotation.astype(np.float32), oiio.FLOAT),
        ("mask.png", mask.astype(np.uint8), oiio.UINT8),
    ):
        out = oiio.ImageOutput.create(str(folder / file_name))
        assert out is not None
        height, width = pixels.shape
        assert out.open(str(folder / file_name), oiio.ImageSpec(width, height, 1, kind))
        assert out.write_image(np.ascontiguousarray(pixels[:, :, None]))
        out.close()
    data: dict[str, Any] = {"format": "gabor-noise-spec", "version": 4, "name": f"export-{name}"}
    data.update(copy.deepcopy(SPECS[VARIED[name].get("base", "2d")]))
    data["variation"] = copy.deepcopy(VARIED[name]["variation"])
    for region, mask_field in VARIED[name]["masks"].items():
        data["regions"][region]["mask"] = copy.deepcopy(mask_field)
    path = folder / f"{name}.json"
    path.write_text(json.dumps(data))
    return load_spec(path)


def grid_points(
    spec: NoiseSpec,
    far: bool = False,
    grid: int = GRID,
    origin: tuple[float, float, float] | None = None,
) -> NDArray[np.float64]:
    """A jittered grid x grid of points over the spec's window (or a window of its size at
    :data:`FAR_ORIGIN` with ``far``, or at ``origin``), shape (grid^2, 2 or 3); 3D points get
    z around ``view.z`` (around the corner's z when moved). The jitter's seed is the spec
    name's length (+ 7 with ``far``)."""
    x0, y0, x1, y1 = spec.view.window
    corner = FAR_ORIGIN if far else origin
    if corner is not None:
        x0, y0, x1, y1 = corner[0], corner[1], corner[0] + x1 - x0, corner[1] + y1 - y0
    rng = np.random.default_rng(len(spec.name) + (7 if far else 0))
    u = (np.arange(grid) + 0.5) / grid
    grid_x, grid_y = np.meshgrid(x0 + u * (x1 - x0), y0 + u * (y1 - y0))
    columns = [grid_x.ravel(), grid_y.ravel()]
    if spec.dimension != "2d":
        depth = spec.view.z if corner is None else corner[2]
        columns.append(depth + rng.uniform(-0.05, 0.05, grid * grid))
    points = np.column_stack(columns)
    points[:, :2] += rng.uniform(-0.2, 0.2, points[:, :2].shape) * (x1 - x0) / grid
    return points


def random_normals(spec: NoiseSpec, count: int) -> NDArray[np.float64] | None:
    """Random normals of any length (surface specs), else None."""
    if spec.dimension != "surface":
        return None
    rng = np.random.default_rng(3)
    directions = rng.normal(size=(count, 3))
    return directions * rng.uniform(0.5, 2.0, (count, 1))


def split_points(
    spec: NoiseSpec, points: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.float32]]:
    """(cells, fracs) as the exported cell form takes them (``designer.params.split_axis``)."""
    params = noise_params(spec)
    pieces = [split_axis(params, axis, points[:, axis]) for axis in range(points.shape[1])]
    return (np.stack([c for c, _ in pieces], axis=1), np.stack([f for _, f in pieces], axis=1))


def check_against_evaluate(
    spec: NoiseSpec,
    points: NDArray[np.float64],
    normals: NDArray[np.float64] | None,
    label: str,
    by_cell: NDArray[np.float32] | None = None,
    by_point: NDArray[np.float32] | None = None,
    colour: NDArray[np.float32] | None = None,
    time: float | None = None,
) -> dict[str, float]:
    """Assert the cell form within 1e-3 of evaluate at every point; the point form (at the
    float32 positions it saw) within 1e-3 at 99.5 % of them and within two truncation steps
    everywhere (the glsl target's rule, tests/gpu/test_gpu_export.py); the colour (sRGB-encoded)
    within one 8-bit level at 99.9 % of points (hard colormap steps excepted). Returns the
    errors. With ``time`` (an animated spec's frame, seconds) against
    ``evaluate(..., time=time)``; a drifting frame's cell form too is held to 1e-3 at every
    point (the IR targets move it by ``drift t`` exactly in cells)."""
    expected = designer.evaluate(spec, points, normals, time=time)
    edge_step = spec.kernel.truncation / noise_params(spec).sigma
    figures: dict[str, float] = {}
    assert 0.3 < float(np.std(expected)) < 1.7, "not a real noise"
    if by_cell is not None:
        cell_errors = np.abs(by_cell - expected)
        cell_error = float(np.max(cell_errors))
        figures["cell"] = cell_error
        assert cell_error <= TOLERANCE, f"{label}: cell form off by {cell_error:.2e}"
    if by_point is not None:
        seen = points.astype(np.float32).astype(np.float64)
        error = np.abs(by_point - designer.evaluate(spec, seen, normals, time=time))
        figures["point_median"] = float(np.median(error))
        figures["point_max"] = float(error.max())
        assert float(np.mean(error <= TOLERANCE)) >= 0.995, f"{label}: point form {figures}"
        if not spec.output.phasor:  # a kernel cut differently moves arg z by more near z ~ 0
            assert float(error.max()) <= 2 * edge_step + TOLERANCE, f"{label}: point {figures}"
    if colour is not None:
        stops = spec.colormap.resolved_stops()
        span = 2.0 if spec.output.phasor else 6.0  # phasor: 0.5 + 0.5 * value
        expected_colour = apply_colormap(expected[None, :], stops, span)[0]
        levels = np.abs(quantize(colour, 8).astype(int) - quantize(expected_colour, 8).astype(int))
        figures["colour_levels"] = float(levels.max())
        assert float(np.mean(levels <= 1)) >= 0.999, f"{label}: colour {figures}"
        hard = any(a[0] == b[0] for a, b in itertools.pairwise(stops))
        assert int(levels.max()) <= (255 if hard else 1), f"{label}: colour {figures}"
    print(f"{label}: " + ", ".join(f"{k} {v:.2e}" for k, v in figures.items()))
    return figures


def check_outputs(
    spec: NoiseSpec,
    points: NDArray[np.float64],
    normals: NDArray[np.float64] | None,
    label: str,
    outputs: tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]],
    far: bool = False,
    time: float | None = None,
) -> dict[str, float]:
    """:func:`check_against_evaluate` of a target run's (cell form, point form, colour): all
    three near the view, the cell form and the colour ``far`` (where a float32 point form
    cannot resolve the position). ``label`` gets " near" or " far" (and " t=<time>")."""
    by_cell, by_point, colour = outputs
    where = f"{label} {'far' if far else 'near'}" + ("" if time is None else f" t={time}")
    return check_against_evaluate(
        spec,
        points,
        normals,
        where,
        by_cell=by_cell,
        by_point=None if far else by_point,
        colour=colour,
        time=time,
    )


CELL_AND_POINT_ARGS = {
    "2d": ("cell.xy, frac.xy", "p.xy"),
    "solid": ("cell.xyz, frac.xyz", "p.xyz"),
    "surface": ("cell.xyz, frac.xyz, n.xyz", "p.xyz, n.xyz"),
}
"""Per dimension the arguments of the cell form and of the point form in the buffer harnesses
(HLSL, WGSL, the IR's GLSL): ``cell``, ``frac``, ``p`` and ``n`` are each point's 4-vectors."""


def write_into(spec: NoiseSpec, folder: Path, suffix: str) -> Path:
    """``write_shader`` of ``spec`` to ``folder/out/noise.<suffix>`` (a new folder: what the
    export writes beside the file is all that is in it); the path written."""
    written = folder / "out" / f"noise.{suffix}"
    written.parent.mkdir()
    write_shader(spec, written)
    return written


def read_atlas(path: Path) -> NDArray[np.float32]:
    """A written field atlas (``<stem>_fields.exr``) as float32 (rows, width, 2), channels R, G
    as stored (OpenImageIO, no conversion)."""
    channels = read_channels(path)
    return np.ascontiguousarray(np.stack([channels["R"], channels["G"]], axis=-1), np.float32)


def srgb_encode(linear: NDArray[np.float32]) -> NDArray[np.float32]:
    """Linear -> sRGB-encoded (the OSL and MaterialX colours are linear: the colormap decoded)."""
    value = np.clip(linear, 0.0, None)
    encoded = np.where(value <= 0.0031308, 12.92 * value, 1.055 * value ** (1 / 2.4) - 0.055)
    return encoded.astype(np.float32)


def mtlx_function(spec: NoiseSpec) -> str:
    """The name of the function that the mtlx target's genglsl and genosl code define."""
    return "gn_mx_" + node_name(spec).removeprefix("gabor_designer_")


def require_tool(name: str) -> str:
    """The path of a command-line tool, or a skip (a failure under CI) naming its package."""
    path = shutil.which(name)
    if path is None:
        pytest.skip(f"{name} is not installed (.ci/system-deps.sh installs it)")
    return path


__all__ = [
    "ANIMATIONS",
    "CELL_AND_POINT_ARGS",
    "FAR_ORIGIN",
    "GRID",
    "SPECS",
    "TIMES",
    "TOLERANCE",
    "VARIED",
    "check_against_evaluate",
    "check_outputs",
    "ci_requested",
    "frames_of",
    "grid_points",
    "make_animated_spec",
    "make_spec",
    "make_varied_spec",
    "mtlx_function",
    "random_normals",
    "read_atlas",
    "require_tool",
    "split_points",
    "srgb_encode",
    "write_into",
]
