"""Periodic (tileable) noise on the numpy reference: exact periodicity, the cell grid, seams,
spectra (CONTRACT.md, "Periodic (tileable) noise"; docs/ALGORITHM.md, "Periodic noise")."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import designer
from designer.params import CELLS_PER_RADIUS, noise_params, periodic_grid, split_periodic
from designer.reference import evaluate_points, generate_impulses
from designer.spec import NoiseSpec, parse_spec, replace
from designer.spectrum import FIDELITY_THRESHOLD, spectrum_report
from designer.tiling import tile_image

# Dyadic windows and points, so that x + i P is exactly representable in float64 and "the
# same point one period on" is a well-defined float: n must then match to the last bit.
SPECS: dict[str, dict[str, Any]] = {
    "2d": {
        "seed": 7,
        "kernel": {"bandwidth": 13, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [20, 28], "orientation": [0, 360]}],
        "view": {"window": [0, 0, 1, 0.75], "periodic": True},  # P = (1, 0.75): k differ
    },
    "anisotropic": {
        "seed": 3,
        "kernel": {"bandwidth": 10, "truncation": 0.02, "impulses_per_kernel": 32},
        "regions": [{"frequency": [12, 12], "orientation": [30, 30]}],
        "view": {"window": [-0.5, 0.25, 0.0, 0.5], "periodic": True},  # small: k = (8, 4)
    },
    "solid": {
        "seed": 11,
        "dimension": "solid",
        "kernel": {"bandwidth": 12, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [10, 14], "orientation": [0, 360], "elevation": [-90, 90]}],
        "view": {"window": [0, 0, 0.5, 0.5], "z": 0.375, "periodic": True},
    },
    "surface": {
        "seed": 5,
        "dimension": "surface",
        "kernel": {"bandwidth": 12, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [10, 14], "orientation": [0, 360], "elevation": [-60, 60]}],
        "view": {"window": [0, 0, 0.5, 0.625], "z": -0.25, "periodic": True},
    },
}


def make_spec(name: str, **changes: Any) -> NoiseSpec:
    data: dict[str, Any] = {"format": "gabor-noise-spec", "version": 3, "name": name}
    data.update(SPECS[name])
    data.update(changes)
    return parse_spec(data)


def dyadic_points(spec: NoiseSpec, count: int, seed: int = 0) -> np.ndarray:
    """Points in the window on a 2^-20 grid, plus points exactly on the window's edges."""
    x0, y0, x1, y1 = spec.view.window
    rng = np.random.default_rng(seed)
    points = np.column_stack([rng.uniform(x0, x1, count), rng.uniform(y0, y1, count)])
    points = np.floor(points * 2**20) / 2**20
    edge = np.linspace(0, 1, 33)
    border = np.concatenate(
        [
            np.column_stack([np.full(33, x0), y0 + edge * (y1 - y0)]),
            np.column_stack([x0 + edge * (x1 - x0), np.full(33, y0)]),
        ]
    )
    points = np.concatenate([points, border])
    if spec.dims == 3:
        points = np.column_stack([points, np.full(len(points), spec.view.z)])
    return points


@pytest.mark.parametrize("name", list(SPECS))
@pytest.mark.parametrize("periods", [(1, 0), (0, -1), (3, 2), (-2, 5), (100003, -70001)])
def test_shift_by_whole_periods_is_bit_exact(name: str, periods: tuple[int, int]) -> None:
    """n(x + i P_x, y + j P_y) == n(x, y) to the last bit, near and far from the origin."""
    spec = make_spec(name)
    params = noise_params(spec)
    points = dyadic_points(spec, 400)
    shift = np.zeros(points.shape[1])
    shift[:2] = periods[0] * spec.view.period[0], periods[1] * spec.view.period[1]
    moved = points + shift
    assert np.array_equal(moved - shift, points)  # the shifted points are exact
    base = evaluate_points(params, points)
    assert float(np.std(base)) > 0.3  # a real noise, not zeros
    np.testing.assert_array_equal(
        evaluate_points(params, moved).view(np.uint32), base.view(np.uint32)
    )


@pytest.mark.parametrize("name", ["2d", "solid", "surface"])
def test_render_is_continuous_across_the_edge(name: str) -> None:
    """A window straddling the period's edge is the tile rolled: every column and row across
    the wrap is the same bits as the tile's own (the whole edge, both axes)."""
    spec = make_spec(name)
    x0, y0, x1, y1 = spec.view.window
    px, py = spec.view.period
    width, height = 128, 64
    tile = designer.render(spec, width, height, backend="cpu")
    straddling = designer.render(
        spec,
        width,
        height,
        window=[x0 + px / 2, y0 - py / 4, x1 + px / 2, y1 - py / 4],
        backend="cpu",
    )
    # x shifted by half a period (columns roll left by W/2), y down by a quarter (rows roll
    # up... the window's top moves down by H/4 rows' worth, so row r shows tile row r + H/4)
    expected = np.roll(np.roll(tile, -width // 2, axis=1), -height // 4, axis=0)
    np.testing.assert_array_equal(straddling.view(np.uint32), expected.view(np.uint32))


def test_far_window_is_the_same_tile() -> None:
    """At 1e5 periods from the origin the tile is the same, bit for bit (positions are
    reduced modulo P exactly before any float32 rounding)."""
    spec = make_spec("2d")
    x0, y0, x1, y1 = spec.view.window
    far = [x0 + 1e5, y0 - 0.75 * 40000, x1 + 1e5, y1 - 0.75 * 40000]
    near = designer.render(spec, 64, 48, backend="cpu")
    np.testing.assert_array_equal(
        designer.render(spec, 64, 48, window=far, backend="cpu").view(np.uint32),
        near.view(np.uint32),
    )


def test_cell_grid_is_a_whole_number_of_cells_per_period() -> None:
    spec = make_spec("2d")
    params = noise_params(spec)
    nominal = params.radius / CELLS_PER_RADIUS
    assert params.period_cells == (math.floor(1.0 / nominal), math.floor(0.75 / nominal))
    for axis in (0, 1):
        side = params.axis_cell_size(axis)
        assert side >= nominal
        assert side * params.period_cells[axis] == pytest.approx(spec.view.period[axis])
        assert params.cell_scale[axis] == np.float32(side / nominal)
    # the impulse density is unchanged: mean per cell scales with the cell area
    plain = noise_params(replace(spec, view={"window": spec.view.window}))
    area = params.axis_cell_size(0) * params.axis_cell_size(1) / nominal**2
    assert params.mean_per_cell == pytest.approx(plain.mean_per_cell * area)
    assert plain.period_cells is None and plain.cell_scale == (1.0, 1.0)


def test_periodic_grid_keeps_the_side_at_least_nominal() -> None:
    for period in (0.1221, 0.2, 0.31, 1.0, 7.77):
        cells, scale = periodic_grid(period, 0.061)
        assert cells >= 2 and period / cells >= 0.061 and scale >= 1.0
        assert cells == max(2, math.floor(period / 0.061))
    with pytest.raises(ValueError, match="period"):
        periodic_grid(0.0, 0.061)


def test_split_periodic_reduces_exactly() -> None:
    xs = np.array([-1.75, -1.0, -0.25, 0.0, 0.3125, 0.75, 1.0, 2.5, 1e5 + 0.3125])
    cells, fracs = split_periodic(xs, 0.75, 12)
    base_cells, base_fracs = split_periodic(xs + 0.75 * 7, 0.75, 12)
    np.testing.assert_array_equal(base_fracs.view(np.uint32), fracs.view(np.uint32))
    np.testing.assert_array_equal(base_cells - cells, 7 * 12)
    assert np.all((fracs >= 0) & (fracs < 1))
    # consecutive samples across an edge get consecutive cells
    across, _ = split_periodic(np.array([0.75 - 1e-4, 0.75]), 0.75, 12)
    assert across[1] - across[0] == 1


def _brute_force(spec: NoiseSpec, points: np.ndarray) -> np.ndarray:
    """Periodic noise from first principles: every impulse of one period with all its images
    within reach, the truncated kernel summed in float64 (no cell neighbourhood)."""
    params = noise_params(spec)
    kx, ky = params.period_cells or (0, 0)
    cells = np.array([[i, j] for i in range(kx) for j in range(ky)])
    impulses = generate_impulses(params, cells)
    sides = np.array([params.axis_cell_size(0), params.axis_cell_size(1)])
    origin = (impulses.cell + impulses.position.astype(np.float64)) * sides  # noise units
    frequency = impulses.frequency / params.cell_size  # cycles per noise unit
    period = np.array(spec.view.period)
    a = spec.kernel.bandwidth
    total = np.zeros(len(points))
    for i in range(-3, 4):
        for j in range(-3, 4):
            centres = origin + np.array([i, j]) * period
            delta = points[:, None, :] - centres[None, :, :]
            d2 = np.sum(delta * delta, axis=2)
            kernel = np.exp(-math.pi * a * a * d2) * np.cos(
                2 * math.pi * np.sum(delta * frequency[None], axis=2)
            )
            total += np.sum(np.where(d2 < params.radius**2, impulses.weight * kernel, 0.0), 1)
    return total / params.sigma


@pytest.mark.parametrize("name", ["2d", "anisotropic"])
def test_neighbourhood_reaches_every_impulse_within_the_radius(name: str) -> None:
    """With periodic cells larger than the nominal side (and different along x and y), the
    5 x 5 neighbourhood still sees every impulse within r, and each periodic image once: the
    reference equals the brute-force sum over all impulse images. Tolerance 2e-4: the float32
    fractions (~1e-7 cell) move kernel values by ~1e-6; a missed or doubled impulse changes a
    value by up to |w| / sigma ~ 0.3 at the centre."""
    spec = make_spec(name)
    points = dyadic_points(spec, 300, seed=4)
    expected = _brute_force(spec, points)
    actual = evaluate_points(noise_params(spec), points)
    assert float(np.std(expected)) > 0.3
    # a point within 1e-6 of the radius of some impulse could flip the decision: count them
    assert np.mean(np.abs(actual - expected) <= 2e-4) >= 0.997


def test_tile_image_repeats() -> None:
    image = np.arange(12, dtype=np.float32).reshape(3, 4)
    tiled = tile_image(image)
    assert tiled.shape == (6, 8)
    np.testing.assert_array_equal(tiled[3:, 4:], image)
    rgb = np.zeros((2, 3, 3))
    assert tile_image(rgb, (3, 2)).shape == (4, 9, 3)
    with pytest.raises(ValueError, match="copies"):
        tile_image(image, (0, 2))


def test_tiled_image_has_no_seam() -> None:
    """The 2 x 2 tiled image: the neighbour difference across the wrap (last column -> first
    column of the next copy, last row -> first row) is distributed like interior neighbour
    differences. Statistic: the mean squared difference of a column (row) pair, pooled over 8
    fixed seeds; the wrap's must lie within 4 standard deviations of the interior pairs'
    spread (computed from those pairs, so their correlation is accounted for). A render with a
    seam fails by far: the non-periodic render of the same window gives a wrap difference
    many standard deviations out."""
    spec = make_spec("2d", view={"window": [0, 0, 1, 1], "periodic": True})
    plain_spec = replace(spec, view={"window": [0, 0, 1, 1]})

    def wrap_score(noise_spec: NoiseSpec) -> list[float]:
        images = [
            tile_image(designer.render(replace(noise_spec, seed=seed), 128, 128, backend="cpu"))
            for seed in range(8)
        ]
        scores = []
        for axis in (0, 1):
            steps = [np.diff(image if axis == 1 else image.T, axis=1)[:128] for image in images]
            msd = np.mean(np.stack(steps) ** 2, axis=(0, 1))  # per column pair, 255 of them
            interior = np.delete(msd[:128], 127)
            scores.append(float((msd[127] - interior.mean()) / interior.std()))
        return scores

    assert all(abs(score) < 4.0 for score in wrap_score(spec)), wrap_score(spec)
    assert all(score > 20.0 for score in wrap_score(plain_spec)), wrap_score(plain_spec)


def test_spectrum_of_a_periodic_render_matches_theory() -> None:
    """Fidelity of a 512^2 periodic tile against its theory (threshold 0.15; correct 512^2
    renders score 0.016 - 0.052 in the calibration) on three seeds; a wrong theory
    (frequencies x 1.3) fails on the same images."""
    spec = make_spec("2d", view={"window": [0, 0, 1, 1], "periodic": True})
    wrong = replace(spec, regions=[{"frequency": [26, 36.4], "orientation": [0, 360]}])
    for seed in (0, 1, 2):
        image = designer.render(replace(spec, seed=seed), 512, 512, backend="cpu")
        report = spectrum_report(replace(spec, seed=seed), image, 1 / 512)
        assert report.matches, report.fidelity
        assert report.fidelity < FIDELITY_THRESHOLD
        assert not spectrum_report(wrong, image, 1 / 512).matches


def test_spectrum_lives_on_the_period_lattice() -> None:
    """Over two periods (2P at twice the pixels) the plain DFT has power only at even bins:
    frequencies k / P. Off the lattice it is rounding (< 1e-9 of the total power); the
    non-periodic noise over the same window has a broadband spectrum there."""
    spec = make_spec("2d", view={"window": [0, 0, 0.5, 0.5], "periodic": True})

    def off_lattice_share(noise_spec: NoiseSpec) -> float:
        image = designer.render(noise_spec, 128, 128, window=[0, 0, 1, 1], backend="cpu")
        power = np.abs(np.fft.fft2(image.astype(np.float64))) ** 2
        odd = (np.arange(128)[:, None] % 2 == 1) | (np.arange(128)[None, :] % 2 == 1)
        return float(power[odd].sum() / power.sum())

    assert off_lattice_share(spec) < 1e-9
    assert off_lattice_share(replace(spec, view={"window": [0, 0, 0.5, 0.5]})) > 0.5


def test_non_periodic_specs_are_untouched_by_the_periodic_path() -> None:
    """periodic: false keeps the nominal grid: no scale, no modulo."""
    spec = make_spec("2d", view={"window": [0, 0, 1, 0.75]})
    params = noise_params(spec)
    assert params.period_cells is None and params.period is None and not params.periodic
    assert params.axis_cell_size(0) == params.cell_size
