"""Core properties of the numpy reference (designer.reference, designer.params).

Determinism, locality (gather == splat), precision far from the origin, kernel truncation, and
the sampling of impulses (Poisson counts, region choice, area-uniform frequencies, uniform
orientations and weights). Fixed seeds throughout; statistical tolerances are quoted with the
sample size.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from scipy import stats
from spec_helpers import make_spec

from designer import spectrum as sp
from designer.params import noise_params, pixel_centers, poisson_cdf_table
from designer.reference import evaluate_points, generate_impulses, render_slice
from designer.spec import NoiseSpec

ISOTROPIC = [((16, 24), (0, 360), 1.0)]


def render(spec: NoiseSpec, window: tuple[float, float, float, float], size: int) -> np.ndarray:
    xs, ys = pixel_centers(window, size, size)
    params = noise_params(spec)
    return render_slice(params, xs, ys, 0.0 if params.dims == 3 else None)


def grid_points(
    window: tuple[float, float, float, float], width: int, height: int, z: float | None = None
) -> np.ndarray:
    """Pixel centres as (H * W, 2 or 3) points in row-major order."""
    xs, ys = pixel_centers(window, width, height)
    gx, gy = np.meshgrid(xs, ys)
    columns = [gx.ravel(), gy.ravel()]
    if z is not None:
        columns.append(np.full(gx.size, z))
    return np.stack(columns, axis=1)


# --------------------------------------------------------------------------------------------
# Determinism


def test_same_spec_gives_the_same_bytes() -> None:
    spec = make_spec(ISOTROPIC, seed=7)
    window = (-0.3, 0.2, 1.7, 2.2)
    first = render(spec, window, 128)
    second = render(make_spec(ISOTROPIC, seed=7), window, 128)  # fresh spec and params
    assert first.dtype == np.float32 and first.shape == (128, 128)
    assert first.tobytes() == second.tobytes()
    points = grid_points(window, 16, 16)
    assert evaluate_points(noise_params(spec), points).tobytes() == (
        evaluate_points(noise_params(spec), points).tobytes()
    )


@pytest.mark.parametrize("other_seed", [1, 8, 2**32 - 1])
def test_other_seed_gives_an_uncorrelated_image(other_seed: int) -> None:
    """Independent seeds: the correlation coefficient of two 256^2 images over [0, 4]^2 has a
    measured spread of 0.0065 (7 seed pairs), so |r| < 0.03 is > 4 of it; no circular shift of
    one image matches the other either (max normalised cross-correlation ~0.028 measured, vs 1
    for a shifted copy; bound 0.06)."""
    window = (0.0, 0.0, 4.0, 4.0)
    base = render(make_spec(ISOTROPIC, seed=0), window, 256).astype(np.float64)
    other = render(make_spec(ISOTROPIC, seed=other_seed), window, 256).astype(np.float64)
    assert abs(np.corrcoef(base.ravel(), other.ravel())[0, 1]) < 0.03
    a, b = base - base.mean(), other - other.mean()
    cross = np.fft.ifft2(np.fft.fft2(a) * np.conj(np.fft.fft2(b))).real
    assert cross.max() / (a.size * a.std() * b.std()) < 0.06
    shifted = np.roll(base, (5, 9), axis=(0, 1)) - base.mean()
    self_cross = np.fft.ifft2(np.fft.fft2(shifted) * np.conj(np.fft.fft2(a))).real
    assert self_cross.max() / (a.size * a.var()) == pytest.approx(1.0)


# --------------------------------------------------------------------------------------------
# Locality: gather (evaluate_points) == splat (render_slice)


@pytest.mark.parametrize(
    "spec",
    [
        make_spec([((12, 24), (10, 130), 1.0), ((30, 30), (200, 200), 0.5)], seed=3),
        make_spec([((16, 24), (0, 360), 1.0, (-90, 90))], dimension="solid", seed=5),
    ],
    ids=["2d", "solid"],
)
def test_evaluate_points_matches_render_slice(spec: NoiseSpec) -> None:
    """At pixel centres the two strategies agree to float32 rounding (< 1e-6), for a
    non-square, off-origin window; and a point alone, or in another order, gets the same value."""
    window = (-1.3, 0.7, 0.9, 2.2)
    width, height = 96, 64
    params = noise_params(spec)
    z = 0.37 if params.dims == 3 else None
    xs, ys = pixel_centers(window, width, height)
    image = render_slice(params, xs, ys, z)
    values = evaluate_points(params, grid_points(window, width, height, z))
    assert np.max(np.abs(values.reshape(height, width) - image)) < 1e-6
    assert np.std(image) > 0.5  # not trivially zero
    points = grid_points(window, width, height, z)
    order = np.random.default_rng(0).permutation(len(points))[:500]
    shuffled = evaluate_points(params, points[order])
    np.testing.assert_array_equal(shuffled, values[order])
    alone = evaluate_points(params, points[order[:1]])
    np.testing.assert_array_equal(alone, values[order[:1]])


# --------------------------------------------------------------------------------------------
# Precision far from the origin

FAR = 1.0e5 + 0.0123  # an offset that is not a multiple of a float32 ulp at 1e5 (2^-7)


@pytest.mark.parametrize("origin", [(FAR, 0.0), (-FAR, FAR)], ids=["x=1e5", "x=-1e5,y=1e5"])
def test_far_window_has_the_same_statistics(origin: tuple[float, float]) -> None:
    """4 seeds of 256^2 over a 4.1 x 4.1 window at ``origin`` vs at (0, 0).

    - variance (E[n^2]) within 5 % of 1 (one image's spread ~1.5 %, so the 4-image SE ~0.8 %)
      and |mean| < 0.02 (one image's spread of the mean ~5e-4);
    - no banding: adjacent columns and rows are never near-duplicates (a coordinate quantised
      to a float32 ulp at 1e5, 0.0078 units ~ half a pixel, would repeat columns); the minimum
      rms difference of adjacent columns / rows is ~1.05 at the origin, required > 0.5;
      the spread of the row and column means matches the origin's within [0.7, 1.4] (each
      ~0.064; sampling error ~10 %);
    - spectrum: fidelity to theory under the threshold, and no worse than at the origin + 0.04
      (seed-to-seed spread of the score ~0.005 at 256^2).
    """
    width = 4.1
    spacing = width / 256
    x0, y0 = origin
    far_window = (x0, y0, x0 + width, y0 + width)
    near_window = (0.0, 0.0, width, width)
    second, means, scores = [], [], []
    for seed in range(4):
        spec = make_spec(ISOTROPIC, seed=seed)
        far = render(spec, far_window, 256).astype(np.float64)
        near = render(spec, near_window, 256).astype(np.float64)
        second.append(np.mean(far**2))
        means.append(far.mean())
        for axis in (0, 1):
            far_diff = np.sqrt(np.mean(np.diff(far, axis=axis) ** 2, axis=axis))
            near_diff = np.sqrt(np.mean(np.diff(near, axis=axis) ** 2, axis=axis))
            assert far_diff.min() > 0.5 and near_diff.min() > 0.5
            ratio = far.mean(axis=axis).std() / near.mean(axis=axis).std()
            assert 0.7 < ratio < 1.4
        far_score = sp.spectrum_report(spec, far, spacing).fidelity
        near_score = sp.spectrum_report(spec, near, spacing).fidelity
        assert far_score < sp.FIDELITY_THRESHOLD
        assert far_score < near_score + 0.04
        scores.append(far_score)
    assert abs(np.mean(second) - 1.0) < 0.05
    assert abs(np.mean(means)) < 0.02


def test_far_window_is_the_same_pattern_shifted() -> None:
    """At x = 1e5, shifting the window by 8 pixels shifts the image by 8 columns (to 1e-5),
    and the render equals evaluate_points at the same float64 coordinates (to 1e-6).
    Sensitivity: rounding those coordinates to float32 changes the values by > 0.1."""
    spec = make_spec([((16, 24), (0, 360), 1.0)], seed=11)
    params = noise_params(spec)
    size, width = 128, 2.05
    step = width / size
    window = (FAR, FAR / 3, FAR + width, FAR / 3 + width)
    moved = (FAR + 8 * step, FAR / 3, FAR + width + 8 * step, FAR / 3 + width)
    image = render(spec, window, size)
    shifted = render(spec, moved, size)
    assert np.max(np.abs(shifted[:, :-8] - image[:, 8:])) < 1e-5
    points = grid_points(window, size, size)
    values = evaluate_points(params, points).reshape(size, size)
    assert np.max(np.abs(values - image)) < 1e-6
    rounded = evaluate_points(params, points.astype(np.float32).astype(np.float64))
    assert np.max(np.abs(rounded.reshape(size, size) - image)) > 0.1


# --------------------------------------------------------------------------------------------
# Truncation


def _isolated_impulse(spec: NoiseSpec) -> tuple[np.ndarray, float, np.ndarray, int]:
    """An impulse with no other within 3 r; returns (position, weight, frequency, index).

    Position in noise units, frequency vector in cycles per noise unit.
    """
    params = noise_params(spec)
    span = np.arange(-150, 150)
    cells = np.stack(np.meshgrid(span, span, indexing="ij"), axis=-1).reshape(-1, 2)
    impulses = generate_impulses(params, cells)
    assert 20 < len(impulses.weight) < 200  # ~ 0.0008 per cell x 90000 cells = 72
    positions = (impulses.cell + impulses.position.astype(np.float64)) * params.cell_size
    for index in range(len(positions)):
        distance = np.hypot(*(positions - positions[index]).T)
        distance[index] = np.inf
        inner = np.max(np.abs(positions[index])) < 140 * params.cell_size
        if distance.min() > 3 * params.radius and inner:
            frequency = impulses.frequency[index] / params.cell_size
            return positions[index], float(impulses.weight[index]), frequency, index
    raise AssertionError("no isolated impulse found")


def test_one_impulse_contributes_exactly_its_truncated_kernel() -> None:
    """A sparse process (n = 0.01 impulses per kernel) has isolated impulses. Around one:
    inside the radius r the noise is w exp(-pi a^2 d^2) cos(2 pi F <d, omega>) / sigma (to
    float32 rounding) and nonzero; beyond r it is exactly 0."""
    spec = make_spec([((20, 20), (30, 30), 1.0)], impulses=0.01, seed=2)
    params = noise_params(spec)
    centre, weight, frequency, _ = _isolated_impulse(spec)
    r = params.radius
    angles = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    inside_radii = r * np.array([0.0, 0.1, 0.5, 0.9, 0.999, 0.9999])
    outside_radii = r * np.array([1.0001, 1.001, 1.1, 1.5, 1.9])
    for radii, inside in ((inside_radii, True), (outside_radii, False)):
        offsets = radii[:, None, None] * np.stack([np.cos(angles), np.sin(angles)], -1)[None]
        offsets = offsets.reshape(-1, 2)
        values = evaluate_points(params, centre + offsets).astype(np.float64)
        if inside:
            d2 = np.sum(offsets**2, axis=1)
            kernel = np.exp(-np.pi * spec.kernel.bandwidth**2 * d2) * np.cos(
                2 * np.pi * offsets @ frequency
            )
            expected = weight * kernel / params.sigma
            # offsets are float32 in cell units (ulp <= 2.4e-7 below 4): phase error
            # <= 2 pi Fc 2.4e-7 ~ 2e-6 rad, so allow 1e-5 of the peak |w| / sigma
            peak = abs(weight) / params.sigma
            np.testing.assert_allclose(values, expected, rtol=1e-5, atol=1e-5 * peak)
            assert np.all(values != 0.0)
        else:
            assert np.all(values == 0.0)
    # the splat path: pixels beyond r are exactly 0, pixels within r nonzero
    half = 1.25 * r
    window = (centre[0] - half, centre[1] - half, centre[0] + half, centre[1] + half)
    xs, ys = pixel_centers(window, 101, 101)
    image = render_slice(params, xs, ys)
    distance = np.hypot(xs[None, :] - centre[0], ys[:, None] - centre[1])
    assert np.all(image[distance > r * 1.0001] == 0.0)
    assert np.all(image[distance < r * 0.9999] != 0.0)
    assert np.count_nonzero(distance < r * 0.9999) > 5000


# --------------------------------------------------------------------------------------------
# Poisson counts


@pytest.mark.parametrize("mean", [0.0008, 0.5, 1.0, 5.092958, 20.0, 40.0])
def test_poisson_cdf_table(mean: float) -> None:
    table = poisson_cdf_table(mean)
    assert table.dtype == np.float32
    assert np.all(np.diff(table) >= 0)  # monotone
    assert table[-1] == 1.0 and np.all(table[:-1] < 1.0)  # ends at the first 1.0
    exact = stats.poisson.cdf(np.arange(len(table)), mean)
    np.testing.assert_allclose(table[:-1], exact[:-1], rtol=0, atol=1.2e-7)  # float32 rounding
    assert 1.0 - exact[-1] < 6e-8  # the discarded tail


def test_poisson_cdf_table_rejects_bad_means() -> None:
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="mean"):
            poisson_cdf_table(bad)


@pytest.mark.parametrize("impulses", [64.0, 4.0])
def test_impulse_counts_are_poisson(impulses: float) -> None:
    """Counts of 100 000 cells: the mean within 3 standard errors sqrt(mu / N) of
    mean_per_cell, the variance within 4 standard errors sqrt((mu + 2 mu^2) / N) of mu, and the
    histogram consistent with Poisson(mu) (chi-square, bins with expected >= 5, p > 1e-3).
    Power: the same counts reject a Poisson of mean 1.05 mu (p < 1e-6)."""
    params = noise_params(make_spec(ISOTROPIC, impulses=impulses, seed=4))
    span = np.arange(-200, 300)
    cells = np.stack(np.meshgrid(span, np.arange(-100, 100), indexing="ij"), -1).reshape(-1, 2)
    counts = generate_impulses(params, cells).cell_count
    n, mu = len(counts), params.mean_per_cell
    assert n == 100_000
    assert abs(counts.mean() - mu) < 3 * math.sqrt(mu / n)
    assert abs(counts.var(ddof=1) - mu) < 4 * math.sqrt((mu + 2 * mu * mu) / n)

    def chi_square_p(rate: float) -> float:
        top = int(counts.max()) + 1
        expected = n * stats.poisson.pmf(np.arange(top), rate)
        expected[-1] += n * stats.poisson.sf(top - 1, rate)
        observed = np.bincount(counts, minlength=top).astype(float)
        # pool the tails into bins of expected >= 5
        keep = expected >= 5
        lo, hi = np.argmax(keep), len(keep) - np.argmax(keep[::-1]) - 1
        obs = np.concatenate(
            [[observed[: lo + 1].sum()], observed[lo + 1 : hi], [observed[hi:].sum()]]
        )
        exp = np.concatenate(
            [[expected[: lo + 1].sum()], expected[lo + 1 : hi], [expected[hi:].sum()]]
        )
        return float(stats.chisquare(obs, exp * obs.sum() / exp.sum()).pvalue)

    assert chi_square_p(mu) > 1e-3
    assert chi_square_p(1.05 * mu) < 1e-6


# --------------------------------------------------------------------------------------------
# Impulse sampling


def _impulses(spec: NoiseSpec, cells_per_side: int) -> Any:
    params = noise_params(spec)
    span = np.arange(cells_per_side)
    dims = params.dims
    cells = np.stack(np.meshgrid(*([span] * dims), indexing="ij"), -1).reshape(-1, dims)
    return params, generate_impulses(params, cells)


def test_region_choice_follows_weights() -> None:
    """~51 000 impulses over 3 regions of weights 1 : 2 : 5 with disjoint frequency bands:
    chi-square against (1/8, 2/8, 5/8), p > 1e-3; equal probabilities are rejected."""
    spec = make_spec(
        [((10, 12), (0, 360), 1.0), ((20, 22), (0, 360), 2.0), ((30, 32), (0, 360), 5.0)],
        seed=9,
    )
    params, impulses = _impulses(spec, 100)
    frequency = np.hypot(*impulses.frequency.T) / params.cell_size
    region = np.digitize(frequency, [15.0, 25.0])
    assert np.all(np.abs(frequency - np.array([11.0, 21.0, 31.0])[region]) <= 1.0 + 1e-9)
    observed = np.bincount(region, minlength=3)
    assert observed.sum() > 50_000
    expected = observed.sum() * np.array([1, 2, 5]) / 8
    assert stats.chisquare(observed, expected).pvalue > 1e-3
    assert stats.chisquare(observed, np.full(3, observed.sum() / 3)).pvalue < 1e-10


def test_frequency_is_area_uniform_and_orientation_uniform() -> None:
    """F^2 ~ U[F_min^2, F_max^2] (KS, p > 1e-3) and not F ~ U[F_min, F_max] (p < 1e-6);
    theta ~ U[20, 80] degrees; weights ~ U[-1, 1) in [-1, 1); positions ~ U[0, 1) per axis.
    ~51 000 impulses (KS resolution ~0.006)."""
    spec = make_spec([((10, 30), (20, 80), 1.0)], seed=13)
    params, impulses = _impulses(spec, 100)
    assert len(impulses.weight) > 50_000
    fx, fy = impulses.frequency.T / params.cell_size
    frequency = np.hypot(fx, fy)
    assert stats.kstest((frequency**2 - 100) / 800, "uniform").pvalue > 1e-3
    assert stats.kstest((frequency - 10) / 20, "uniform").pvalue < 1e-6
    theta = np.degrees(np.arctan2(fy, fx))
    assert stats.kstest((theta - 20) / 60, "uniform").pvalue > 1e-3
    weight = impulses.weight
    assert weight.min() >= -1.0 and weight.max() < 1.0
    assert stats.kstest((weight + 1) / 2, "uniform").pvalue > 1e-3
    for axis in range(2):
        position = impulses.position[:, axis].astype(np.float64)
        assert position.min() >= 0.0 and position.max() < 1.0
        assert stats.kstest(position, "uniform").pvalue > 1e-3


def test_solid_elevation_is_area_uniform_on_the_sphere_band() -> None:
    """Solid noise: sin(phi) ~ U[sin(-30), sin(60)] (KS) and not phi uniform; |omega| = 1."""
    spec = make_spec([((20, 20), (0, 360), 1.0, (-30, 60))], dimension="solid", seed=17)
    params, impulses = _impulses(spec, 40)  # 64 000 cells x 1.91 impulses per cell
    assert len(impulses.weight) > 50_000
    vector = impulses.frequency / params.cell_size
    np.testing.assert_allclose(np.linalg.norm(vector, axis=1), 20.0, rtol=1e-9)
    sin_phi = vector[:, 2] / 20.0
    lo, hi = math.sin(math.radians(-30)), math.sin(math.radians(60))
    assert stats.kstest((sin_phi - lo) / (hi - lo), "uniform").pvalue > 1e-3
    phi = np.degrees(np.arcsin(np.clip(sin_phi, -1, 1)))
    assert stats.kstest((phi + 30) / 90, "uniform").pvalue < 1e-6
    theta = np.degrees(np.arctan2(vector[:, 1], vector[:, 0])) % 360
    assert stats.kstest(theta / 360, "uniform").pvalue > 1e-3


def test_unique_rows_is_numpys_unique_along_rows() -> None:
    from designer.reference import unique_rows

    rng = np.random.default_rng(5)
    for rows in (
        rng.integers(-40, 40, size=(5000, 3)),
        rng.integers(-(2**40), 2**40, size=(300, 2)),  # a box too large to pack: the fallback
        rng.integers(10**6, 10**6 + 3, size=(64, 3)),  # far from the origin
        np.zeros((0, 2), dtype=np.int64),
    ):
        rows = rows.astype(np.int64)
        expected, expected_inverse = np.unique(rows, axis=0, return_inverse=True)
        unique, inverse = unique_rows(rows)
        assert np.array_equal(unique, expected)
        assert np.array_equal(inverse, expected_inverse.reshape(-1))
        assert np.array_equal(unique[inverse], rows)


def test_a_window_of_many_cells_per_pixel_renders_by_points_as_the_splat_would(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # 24 x 16 pixels over 60 noise units: ~1500 cells across, ~4000 cells per pixel. The splat
    # visits every cell of the window (a 1e7-unit window asked 2.3 GB and failed); such a
    # render now evaluates each pixel's neighbourhood. The same sum, to float rounding.
    from designer import reference
    from designer.params import SampleGrid

    spec = make_spec([((10, 20), (0, 360), 1.0)], bandwidth=12.0)
    grid = SampleGrid.of(spec, 24, 16, [0.0, 0.0, 60.0, 40.0], False)
    args = (grid.params, grid.x_centers, grid.y_centers, grid.depth)
    sparse = reference.render_slice(*args)
    monkeypatch.setattr(reference, "_SPARSE_CELLS_PER_PIXEL", float("inf"))
    splat = reference.render_slice(*args)
    assert np.std(splat) > 0.5
    assert np.abs(sparse - splat).max() < 1e-5
