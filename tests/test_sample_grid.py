"""One spec-to-samples step (``designer.params.SampleGrid``) for the CPU, GPU and tiled paths.

Tiles of a render must sample the whole image's points with the whole image's pixel filter,
so the tiles put together equal the whole render bit for bit: checked here on the CPU and the
GPU for anti-aliased, periodic and phasor (three channel) renders of non-square images whose
tiles do not divide the size.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from spec_helpers import make_spec

from designer.api import BackendUnavailable, render_cpu, shared_gpu_renderer
from designer.params import SampleGrid, noise_params
from designer.scaleout.tiles import TileRequest, render_tile, tile_grid
from designer.spec import dumps_spec, load_spec

PRESETS = Path(__file__).resolve().parents[1] / "presets"

SPEC = make_spec([((3.0, 5.0), (10.0, 80.0), 1.0)], bandwidth=6.0, impulses=16.0)


def test_grid_samples_pixel_centres_and_the_slice() -> None:
    solid = make_spec([((2.0, 2.0), (0.0, 360.0), 1.0, (-90.0, 90.0))], dimension="solid", z=0.25)
    grid = SampleGrid.of(solid, 4, 2, (0.0, 0.0, 2.0, 1.0), antialias=True)
    assert grid.size == (4, 2)
    np.testing.assert_array_equal(grid.x_centers, [0.25, 0.75, 1.25, 1.75])
    np.testing.assert_array_equal(grid.y_centers, [0.75, 0.25])  # row 0 at the top
    assert grid.depth == 0.25
    assert grid.pixel_filter is not None
    expected_sigma = 0.5 * 0.5 / grid.params.cell_size  # h / 2 with h = 0.5 unit, in cells
    assert grid.pixel_filter.sigma == pytest.approx((expected_sigma, expected_sigma))
    flat = SampleGrid.of(SPEC, 3, 3)
    assert flat.depth is None and flat.pixel_filter is None
    x0, _, x1, _ = SPEC.view.window
    np.testing.assert_allclose(flat.x_centers, np.linspace(x0, x1, 7)[1::2], rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("size", "window", "message"),
    [
        ((0, 4), None, "width: 0 is out of range; allowed: integer >= 1"),
        ((4, 2.5), None, "height: 2.5 is out of range; allowed: integer >= 1"),
        ((4, 4), (0.0, 0.0, 1.0), "window: expected 4 numbers"),
        ((4, 4), (1.0, 0.0, 0.0, 1.0), "must be finite with x0 < x1 and y0 < y1"),
        ((4, 4), (0.0, 0.0, 1.0, float("nan")), "must be finite"),
    ],
)
def test_grid_refuses_bad_sizes_and_windows(
    size: tuple[int, int], window: tuple[float, ...] | None, message: str
) -> None:
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        SampleGrid.of(SPEC, size[0], size[1], window)


def test_crops_put_together_are_the_whole_grid() -> None:
    whole = SampleGrid.of(SPEC, 37, 23, antialias=True)
    xs, ys = [], []
    for x, y, columns, rows in tile_grid(37, 23, 10):
        tile = whole.crop(x, y, columns, rows)
        assert tile.pixel_filter == whole.pixel_filter and tile.params is whole.params
        assert tile.size == (columns, rows)
        if y == 0:
            xs.append(tile.x_centers)
        if x == 0:
            ys.append(tile.y_centers)
    np.testing.assert_array_equal(np.concatenate(xs), whole.x_centers)
    np.testing.assert_array_equal(np.concatenate(ys), whole.y_centers)


CASES = {
    "antialiased": (SPEC, True, None),
    "periodic": (load_spec(PRESETS / "tileable-fabric.json"), True, None),
    "phasor": (
        load_spec(PRESETS / "phasor-sawtooth-ripples.json"),
        False,
        ("value", "phase", "intensity"),
    ),
}


def _tiled(spec_name: str, backend: str, width: int, height: int) -> np.ndarray:
    spec, antialias, channels = CASES[spec_name]
    window = (0.1, -0.3, 1.7, 0.7)
    shape: tuple[int, ...] = (height, width) if channels is None else (height, width, 3)
    image = np.full(shape, np.nan, dtype=np.float32)
    for x, y, columns, rows in tile_grid(width, height, 16):
        request = TileRequest(
            dumps_spec(spec), width, height, window, x, y, columns, rows,
            backend=backend, antialias=antialias, channels=channels,
        )  # fmt: skip
        pixels, used = render_tile(request)
        assert used == backend
        image[y : y + rows, x : x + columns] = pixels
    return image


@pytest.mark.parametrize("case", sorted(CASES))
def test_cpu_tiles_equal_the_whole_render(case: str) -> None:
    spec, antialias, channels = CASES[case]
    whole = render_cpu(spec, 40, 27, (0.1, -0.3, 1.7, 0.7), antialias, channels)
    np.testing.assert_array_equal(_tiled(case, "cpu", 40, 27), whole)


@pytest.mark.gl
@pytest.mark.parametrize("case", sorted(CASES))
def test_gpu_tiles_equal_the_whole_render(case: str) -> None:
    spec, antialias, channels = CASES[case]
    try:
        renderer = shared_gpu_renderer()
    except BackendUnavailable as error:  # a failure in CI (tests/ci_guard.py)
        pytest.skip(str(error))
    whole = renderer.render(
        spec, 40, 27, (0.1, -0.3, 1.7, 0.7), antialias=antialias, channels=channels
    )
    tiled = _tiled(case, "gpu", 40, 27)
    np.testing.assert_array_equal(tiled, whole)
    cpu = render_cpu(spec, 40, 27, (0.1, -0.3, 1.7, 0.7), antialias, channels)
    np.testing.assert_allclose(tiled, cpu, atol=1e-3)  # the contract's CPU/GPU parity


def test_grid_takes_cached_params() -> None:
    params = noise_params(SPEC)
    assert SampleGrid.of(SPEC, 2, 2, params=params).params is params
