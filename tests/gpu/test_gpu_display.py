"""The display program (colormap) against designer.colormap, and the uniform-block layouts."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from designer.colormap import apply_colormap
from designer.gpu import GpuRenderer
from designer.gpu.blocks import (
    POISSON_BLOCK_BYTES,
    POISSON_GUIDE,
    pixel_table,
    poisson_block,
    program_switches,
    regions_block,
)
from designer.params import MAX_POISSON_TABLE, noise_params, split_coordinates
from designer.spec import NAMED_COLORMAPS, parse_spec


def _hex(colour: str) -> tuple[float, float, float]:
    digits = colour.lstrip("#")
    if len(digits) == 3:
        digits = "".join(d * 2 for d in digits)
    return tuple(int(digits[i : i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]


STOP_SETS = {
    "grey": ((0.0, (0.0, 0.0, 0.0)), (1.0, (1.0, 1.0, 1.0))),
    "viridis": tuple((p, _hex(c)) for p, c in NAMED_COLORMAPS["viridis"]),
    "hard-step": (
        (0.2, (1.0, 0.0, 0.0)),
        (0.5, (0.0, 1.0, 0.0)),
        (0.5, (0.0, 0.0, 1.0)),
        (0.9, (1.0, 1.0, 0.0)),
    ),
    "single": ((0.4, (0.25, 0.5, 0.75)),),
}


@pytest.mark.gl
@pytest.mark.parametrize("name", list(STOP_SETS))
def test_colorize_matches_cpu_colormap(renderer: GpuRenderer, name: str) -> None:
    stops = STOP_SETS[name]
    rng = np.random.default_rng(1)
    values = rng.normal(0.0, 2.0, (37, 53)).astype(np.float32)
    values[0, :8] = [-10.0, -3.0, 0.0, 3.0, 10.0, -0.6, 0.0, 2.4]  # clamps, 0.2/0.5/0.9 stops
    gpu = renderer.colorize(values, stops)
    cpu = apply_colormap(values, stops)
    assert gpu.shape == (37, 53, 3) and gpu.dtype == np.float32
    assert float(np.max(np.abs(gpu - cpu))) < 1e-5


def _params(regions: list[dict[str, object]]) -> object:
    data = {
        "format": "gabor-noise-spec",
        "version": 1,
        "name": "blocks",
        "kernel": {"bandwidth": 4.0, "impulses_per_kernel": 64},
        "regions": regions,
    }
    return noise_params(parse_spec(data))


def test_poisson_block_layout() -> None:
    params = _params([{"frequency": [2, 3]}])
    data = poisson_block(params)  # type: ignore[arg-type]
    assert len(data) == POISSON_BLOCK_BYTES == 16 + 16 * MAX_POISSON_TABLE + 4 * POISSON_GUIDE
    table = params.poisson_cdf  # type: ignore[attr-defined]
    assert np.frombuffer(data[:16], dtype=np.int32).tolist() == [len(table), 0, 0, 0]
    cdf_bytes = data[16 : 16 + 16 * MAX_POISSON_TABLE]
    cdf = np.frombuffer(cdf_bytes, dtype=np.float32).reshape(MAX_POISSON_TABLE, 4)[:, 0]
    np.testing.assert_array_equal(cdf[: len(table)], table)
    assert np.all(cdf[len(table) :] == 2.0)
    guide = np.frombuffer(data[16 + 16 * MAX_POISSON_TABLE :], dtype=np.int32)
    for level, start in enumerate(guide):
        assert start == int(np.sum(table <= level / POISSON_GUIDE))


def test_regions_block_layout_and_switches() -> None:
    regions = [
        {"frequency": [2, 3], "orientation": [10, 10], "weight": 1},
        {"frequency": [4, 4], "orientation": [-30, -30], "weight": 3},
    ]
    params = _params(regions)
    data = np.frombuffer(regions_block(params), dtype=np.float32)  # type: ignore[arg-type]
    assert data.size == 4 + 16 + 64 + 64
    assert data[:4].view(np.int32).tolist() == [2, 0, 0, 0]
    np.testing.assert_array_equal(data[4:6], np.float32([0.25, 2.0]))
    frequency = data[20:84].reshape(16, 4)
    table = params.regions  # type: ignore[attr-defined]
    np.testing.assert_allclose(frequency[:2, 0], table.fc2_min, rtol=1e-6)
    np.testing.assert_allclose(frequency[:2, 2], np.float32([10 / 360, -30 / 360]), rtol=1e-6)
    direction = data[84:].reshape(16, 4)
    np.testing.assert_allclose(direction[1, :2], np.float32([math.cos(-math.pi / 6), -0.5]))
    assert program_switches(params) == {"GN_FIXED_ORIENTATION": None}  # type: ignore[arg-type]
    single = _params([{"frequency": [2, 3], "orientation": [0, 360]}])
    assert program_switches(single) == {"GN_SINGLE_REGION": None}  # type: ignore[arg-type]
    fixed = _params([{"frequency": [2, 2], "orientation": [0, 360]}])
    expected = {"GN_SINGLE_REGION": None, "GN_FIXED_FREQUENCY": None}
    assert program_switches(fixed) == expected  # type: ignore[arg-type]


def test_pixel_table_holds_the_cpu_fractions_bit_for_bit() -> None:
    xs = np.array([-1e5 - 0.3, -0.1, 0.0, 0.37, 1e5 + 0.123456789])
    table = pixel_table(xs, 0.0305)
    cells, fractions = split_coordinates(xs, 0.0305)
    np.testing.assert_array_equal(table[:, 0], cells)
    np.testing.assert_array_equal(table[:, 1].view(np.float32), fractions)


def test_stand_in_spec_namespace_is_enough() -> None:
    """The blocks only need what noise_params reads (duck-typed spec)."""
    spec = SimpleNamespace(
        seed=1,
        dimension="2d",
        kernel=SimpleNamespace(bandwidth=2.0, truncation=0.05, impulses_per_kernel=16.0),
        regions=(
            SimpleNamespace(
                frequency=(1.0, 2.0), orientation=(0.0, 360.0), weight=1.0, elevation=(0.0, 0.0)
            ),
        ),
    )
    params = noise_params(spec)  # type: ignore[arg-type]
    assert len(poisson_block(params)) == POISSON_BLOCK_BYTES
