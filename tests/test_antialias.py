"""Anti-aliased renders on the numpy reference (contract: Anti-aliasing).

The filter is analytic per kernel (``designer.params.PixelFilter``); these tests check it
against what it must equal: the Gaussian-filtered noise of a heavily supersampled render,
the filtered spectrum and variance of the contract, and a noise above Nyquist fading to 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage
from spec_helpers import make_spec

import designer
from designer.params import CELLS_PER_RADIUS, noise_params, pixel_centers, pixel_filter
from designer.reference import evaluate_points, render_slice
from designer.spec import parse_spec
from designer.spectrum import (
    analytic_autocorrelation,
    analytic_spectrum,
    filtered_variance,
    spectrum_report,
)


def _filtered_reference(spec, window, size, supersample=8, pad=6):
    """The point-sampled noise on a grid ``supersample`` times finer (plus a margin of
    ``pad`` pixels), convolved with the contract's Gaussian (std h / 2) and read at the
    pixel centres of the coarse grid: the definition of the filtered render, by brute force."""
    params = noise_params(spec)
    x0, y0, x1, y1 = window
    h = (x1 - x0) / size
    fine = (size + 2 * pad) * supersample
    xs, ys = pixel_centers((x0 - pad * h, y0 - pad * h, x1 + pad * h, y1 + pad * h), fine, fine)
    dense = render_slice(params, xs, ys).astype(np.float64)
    blurred = ndimage.gaussian_filter(dense, supersample / 2.0, mode="constant", truncate=8.0)
    centre = (pad + np.arange(size)) * supersample + (supersample - 1) / 2.0
    rows, cols = np.meshgrid(centre, centre, indexing="ij")
    return ndimage.map_coordinates(blurred, [rows, cols], order=3)


@pytest.mark.parametrize(
    ("truncation", "max_error", "rms_error"),
    [
        # t = 0.001: the truncated and untruncated kernels agree to 1e-3, so the analytic
        # filter and the brute-force one must agree to about that (measured 1.8e-3 max).
        (0.001, 5e-3, 1e-3),
        # t = 0.05 (the default): the brute force filters the *truncated* kernel, whose 5 %
        # step at the cut spreads energy the analytic filter (of the untruncated kernel,
        # truncated after) does not have: measured 0.063 max, 0.017 rms in units of sigma.
        (0.05, 0.1, 0.03),
    ],
)
def test_filtered_render_matches_supersampled_gaussian_filter(
    truncation: float, max_error: float, rms_error: float
) -> None:
    # F = 16 at h = 1/64 is half the Nyquist frequency: the filter removes about half the
    # variance, so the comparison is of a strong signal, not of two near-zero images.
    spec = make_spec([((16, 16), (0, 360), 1.0)], bandwidth=8.0, truncation=truncation, seed=3)
    window, size = (0.0, 0.0, 0.5, 0.5), 32
    filtered = designer.render(spec, size, size, window=window, backend="cpu", antialias=True)
    reference = _filtered_reference(spec, window, size)
    error = filtered - reference
    assert np.abs(error).max() <= max_error
    assert math.sqrt(float(np.mean(error**2))) <= rms_error
    assert 0.5 < filtered.std() < 0.9  # the filter did act, and did not erase the noise


def test_noise_far_above_nyquist_fades_instead_of_aliasing() -> None:
    # F = 100 cycles per unit at 32 pixels per unit: 6 times the Nyquist frequency (16).
    spec = make_spec([((100, 100), (0, 360), 1.0)], bandwidth=8.0, seed=5)
    window = (0.0, 0.0, 4.0, 4.0)
    aliased = designer.render(spec, 128, 128, window=window, backend="cpu")
    filtered = designer.render(spec, 128, 128, window=window, backend="cpu", antialias=True)
    assert 0.8 < aliased.var() < 1.2  # the point samples alias into a false pattern
    assert filtered.var() <= 0.01
    assert filtered_variance(spec, (1 / 64, 1 / 64)) < 1e-12


def test_filtered_variance_is_the_integral_of_the_filtered_spectrum() -> None:
    # Two derivations: filtered_variance is R(0) of the filtered autocorrelation (spatial
    # closed form per node); the spectrum is S(f) H(f) summed on a fine frequency grid.
    for regions, sigma in (
        ([((16, 16), (0, 360), 1.0)], (1 / 128, 1 / 128)),
        ([((10, 20), (30, 60), 2.0), ((4, 6), (0, 360), 1.0)], (1 / 128, 1 / 40)),
    ):
        spec = make_spec(regions, bandwidth=8.0)
        frequencies = np.linspace(-120.0, 120.0, 961)
        spectrum = analytic_spectrum(
            spec, frequencies, frequencies, alias=False, pixel_filter=sigma
        )
        integral = float(spectrum.sum()) * (frequencies[1] - frequencies[0]) ** 2
        assert filtered_variance(spec, sigma) == pytest.approx(integral, rel=1e-6)
        unfiltered = filtered_variance(spec, (0.0, 0.0))
        assert unfiltered == pytest.approx(1.0, abs=0.004)  # contract vs truncated sigma
        assert filtered_variance(spec, sigma) < 0.8 * unfiltered


def test_filtered_autocorrelation_is_the_unfiltered_one_convolved() -> None:
    # R_filtered = R * (Gaussian of covariance 2 Sigma), checked by direct convolution on a
    # fine lag grid (an anisotropic filter: the ring node is expanded into directions).
    spec = make_spec([((6, 6), (0, 360), 1.0)], bandwidth=4.0)
    sigma = (0.02, 0.05)
    lags = np.arange(-160, 161) * 0.0025
    unfiltered = analytic_autocorrelation(spec, lags, lags)
    filtered = analytic_autocorrelation(spec, lags, lags, pixel_filter=sigma)
    step = lags[1] - lags[0]
    convolved = ndimage.gaussian_filter(
        unfiltered, (math.sqrt(2) * sigma[1] / step, math.sqrt(2) * sigma[0] / step), truncate=6
    )
    centre = slice(120, 201)  # away from the grid's edge, where the convolution is cut
    assert np.abs(filtered[centre, centre] - convolved[centre, centre]).max() < 2e-3


def test_filtered_variance_matches_renders() -> None:
    # 4 seeds of 256^2 pixels over 4 x 4 units (32 kernel widths per side): the variance of
    # one render scatters by about 2 % (measured 1.1 % on 512^2), so the 4-seed mean is
    # within about 1 % of the expectation; 4 % is beyond 3.5 standard errors.
    regions = [((12, 20), (20, 50), 1.0)]
    sigma = (4.0 / 256 / 2,) * 2
    expected = filtered_variance(make_spec(regions, bandwidth=8.0), sigma)
    variances = [
        designer.render(
            make_spec(regions, bandwidth=8.0, seed=seed),
            256,
            256,
            window=(0.0, 0.0, 4.0, 4.0),
            backend="cpu",
            antialias=True,
        ).var()
        for seed in range(4)
    ]
    assert 0.3 < expected < 0.8
    assert float(np.mean(variances)) == pytest.approx(expected, rel=0.04)


def test_spectrum_of_filtered_render_matches_filtered_theory() -> None:
    # A band up to 30 cycles per unit at 64 pixels per unit (Nyquist 32): the filter keeps
    # the low end and damps the top by exp(-4 pi^2 (h/2)^2 F^2) ~ 0.11. Measured (2 seeds):
    # 0.057-0.065 against the filtered theory, 0.24-0.25 against the unfiltered one, on
    # either side of the 0.15 threshold by more than its seed-to-seed scatter.
    spec = make_spec([((8, 30), (0, 360), 1.0)], bandwidth=8.0, seed=11)
    size, window = 256, (0.0, 0.0, 4.0, 4.0)
    spacing = (window[2] - window[0]) / size
    image = designer.render(spec, size, size, window=window, backend="cpu", antialias=True)
    filtered = spectrum_report(spec, image, spacing, pixel_filter=(spacing / 2, spacing / 2))
    plain = spectrum_report(spec, image, spacing)
    assert filtered.matches
    assert not plain.matches  # the check can tell: the unfiltered theory does not fit
    assert filtered.fidelity < plain.fidelity


def test_pixel_filter_parameters() -> None:
    params = noise_params(make_spec([((8, 8), (0, 360), 1.0)], bandwidth=8.0))
    tiny = pixel_filter(params, (1e-9, 1e-9))
    assert tiny.shrink == (1.0, 1.0) and tiny.reach == (CELLS_PER_RADIUS, CELLS_PER_RADIUS)
    wide = pixel_filter(params, (params.cell_size * 4, params.cell_size))
    m_x, m_y = wide.shrink
    assert m_x < m_y < 1.0
    assert m_x == pytest.approx(1.0 / (1.0 + 2.0 * params.envelope_rate * 2.0**2), rel=1e-6)
    # every impulse whose filtered envelope exceeds t lies within reach cells
    assert wide.reach[0] >= CELLS_PER_RADIUS / math.sqrt(m_x) and wide.reach[0] > wide.reach[1]
    with pytest.raises(ValueError, match="spacing x"):
        pixel_filter(params, (0.0, 1.0))


def test_filtered_periodic_render_stays_exactly_periodic() -> None:
    spec = parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 3,
            "name": "tile",
            "kernel": {"bandwidth": 8.0, "impulses_per_kernel": 32},
            "regions": [{"frequency": [10, 30], "orientation": [0, 360], "weight": 1.0}],
            "view": {"window": [0, 0, 1, 1], "periodic": True},
        }
    )
    # 48 pixels over the period, then the same pixels shifted by one period along x and y
    here = designer.render(spec, 48, 48, window=(0, 0, 1, 1), backend="cpu", antialias=True)
    there = designer.render(spec, 48, 48, window=(1, -1, 2, 0), backend="cpu", antialias=True)
    assert np.array_equal(here, there)
    assert 0.05 < here.var() < 0.9


def _write_spec(path, frequency=(100, 100)) -> None:
    spec = make_spec([(frequency, (0, 360), 1.0)], bandwidth=8.0, seed=2)
    from designer.spec import save_spec

    save_spec(replace_window(spec, (0.0, 0.0, 2.0, 2.0)), path)


def replace_window(spec, window):
    from designer.spec import replace

    return replace(spec, view={**spec.view.model_dump(mode="json"), "window": list(window)})


def test_cli_render_antialias_writes_the_filtered_image(tmp_path) -> None:
    from typer.testing import CliRunner

    from designer.cli import app
    from designer.imageio import read_image, read_render_info

    spec_path = tmp_path / "fine.json"
    _write_spec(spec_path)  # F = 100 over 2 units at 64 pixels: Nyquist 16
    runner = CliRunner()
    for flag, name in (("--antialias", "aa.exr"), ("--no-antialias", "plain.exr")):
        result = runner.invoke(
            app,
            [
                "render",
                str(spec_path),
                "-o",
                str(tmp_path / name),
                "--size",
                "64",
                "--backend",
                "cpu",
                flag,
            ],
        )
        assert result.exit_code == 0, result.output
    filtered, _ = read_image(tmp_path / "aa.exr")
    plain, _ = read_image(tmp_path / "plain.exr")
    spec = designer.load_spec(spec_path)
    expected = designer.render(spec, 64, 64, backend="cpu", antialias=True)
    assert np.array_equal(filtered[..., 0], expected)
    assert filtered.var() <= 0.01 < 0.5 < plain.var()
    assert read_render_info(tmp_path / "aa.exr").get("antialias") is True
    assert "antialias" not in read_render_info(tmp_path / "plain.exr")
    # --from re-renders as the image was rendered (filtered) unless told otherwise
    again = runner.invoke(
        app,
        [
            "render",
            "--from",
            str(tmp_path / "aa.exr"),
            "-o",
            str(tmp_path / "again.exr"),
            "--backend",
            "cpu",
        ],
    )
    assert again.exit_code == 0, again.output
    assert np.array_equal(read_image(tmp_path / "again.exr")[0], filtered)


def test_gallery_antialias_is_part_of_the_cache_key(tmp_path) -> None:
    from designer.gallery import build_gallery

    presets = tmp_path / "presets"
    presets.mkdir()
    _write_spec(presets / "fine.json", frequency=(8, 30))  # Nyquist 8 at 32 px over 2 units
    out = tmp_path / "gallery"
    kwargs = {"size": 32, "backend": "cpu", "progress": False}
    plain = build_gallery([presets], out, **kwargs)
    assert [p.status for p in plain.presets] == ["rendered"]
    filtered = build_gallery([presets], out, antialias=True, **kwargs)
    assert [p.status for p in filtered.presets] == ["rendered"]  # not the plain cache
    again = build_gallery([presets], out, antialias=True, **kwargs)
    assert [p.status for p in again.presets] == ["cached"]
    from designer.imageio import read_image, read_render_info

    exr = out / "test" / "test.exr"  # named after the spec
    assert read_image(exr)[0].var() <= 0.25  # mostly above Nyquist: filtered down
    assert read_render_info(exr).get("antialias") is True


def test_bake_antialias_filters_the_height_and_keeps_it_tileable() -> None:
    from designer.baking import bake_maps
    from designer.spec import replace

    spec = replace_window(
        make_spec([((8, 30), (0, 360), 1.0)], bandwidth=8.0, seed=2), (0, 0, 2, 2)
    )
    maps = bake_maps(spec, 32, backend="cpu", antialias=True)
    periodic = replace(spec, view={**spec.view.model_dump(mode="json"), "periodic": True})
    expected = designer.render(periodic, 32, 32, backend="cpu", antialias=True)
    assert np.array_equal(maps.height, expected)
    plain = bake_maps(spec, 32, backend="cpu")
    assert maps.height.var() < 0.5 * plain.height.var()


def test_general_footprint_filter_equals_the_axis_aligned_one() -> None:
    from designer.reference import evaluate_filtered

    spec = make_spec([((10, 20), (30, 60), 1.0)], bandwidth=8.0, seed=3)
    params = noise_params(spec)
    width, height, window = 48, 32, (0.0, 0.0, 3.0, 1.0)
    h_x, h_y = 3.0 / width, 1.0 / height
    xs, ys = pixel_centers(window, width, height)
    grid = render_slice(params, xs, ys, None, pixel_filter(params, (h_x, h_y)))
    columns, rows = np.meshgrid(xs, ys)
    points = np.stack([columns.ravel(), rows.ravel()], axis=1)
    values = evaluate_filtered(params, points, np.diag([(h_x / 2) ** 2, (h_y / 2) ** 2]))
    # float64 vs float32 truncation tests and kernels: ~1e-7 (measured 6e-8)
    assert np.abs(values.reshape(height, width) - grid).max() < 1e-5
    assert grid.std() > 0.1


def test_general_footprint_filter_matches_brute_force_convolution() -> None:
    from designer.reference import evaluate_filtered

    # A rotated, elongated footprint (what a pixel on a tilted surface covers). Brute force:
    # the unfiltered noise averaged over a 24 x 24 Gauss-Hermite rule of the same Gaussian.
    # t = 0.001 so that filtering before or after the truncation agree (see the test above
    # with the supersampled render): measured 8e-4.
    spec = make_spec([((10, 20), (30, 60), 1.0)], bandwidth=8.0, seed=3, truncation=0.001)
    params = noise_params(spec)
    theta = 0.6
    rotation = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    covariance = rotation @ np.diag([0.03**2, 0.008**2]) @ rotation.T
    points = np.random.default_rng(0).uniform(0.0, 2.0, (50, 2))
    filtered = evaluate_filtered(params, points, covariance)
    nodes, weights = np.polynomial.hermite_e.hermegauss(24)
    weights = weights / weights.sum()
    factor = np.linalg.cholesky(covariance)
    grid_i, grid_j = np.meshgrid(nodes, nodes, indexing="ij")
    shifts = np.stack([grid_i.ravel(), grid_j.ravel()], axis=1) @ factor.T  # (576, 2)
    products = np.outer(weights, weights).ravel()
    samples = evaluate_points(params, (points[:, None, :] + shifts[None]).reshape(-1, 2))
    brute = samples.reshape(len(points), -1).astype(np.float64) @ products
    assert np.abs(filtered - brute).max() < 3e-3
    assert filtered.std() < 0.3 * evaluate_points(params, points).std()  # it did filter
