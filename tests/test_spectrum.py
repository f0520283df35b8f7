"""Tests of designer.spectrum: grids and orientation, analytic spectrum, Welch estimate, summaries.

Statistical checks against rendered noise live in ``test_statistics.py``; here the analytic
parts are checked against independent computations (dense quadrature, Poisson summation, a
brute-force quadratic form) and the estimators against synthetic inputs with known answers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from spec_helpers import make_spec

from designer import spectrum as sp
from designer.normalization import contract_variance, impulse_density, noise_variance
from designer.params import pixel_centers
from designer.spec import NoiseSpec

SPECS = {
    "isotropic": make_spec([((16, 24), (0, 360), 1.0)]),
    "direction": make_spec([((20, 20), (30, 30), 1.0)]),
    "sector": make_spec([((8, 40), (10, 100), 1.0)]),
    "wide-sector": make_spec([((0, 40), (0, 350), 1.0)]),
    "mixture": make_spec([((12, 16), (0, 360), 1.0), ((28, 28), (60, 80), 2.0)]),
    "lowpass": make_spec([((0, 4), (0, 360), 1.0)]),
    "solid": make_spec([((16, 24), (0, 360), 1.0, (-90, 90))], dimension="solid"),
    "solid-band": make_spec([((16, 24), (0, 90), 1.0, (-30, 60))], dimension="solid"),
}


def _midpoint_spectrum(
    spec: NoiseSpec, points: np.ndarray, nf: int, nt: int, nphi: int
) -> np.ndarray:
    """Contract spectrum at ``points`` (N, 2) by a midpoint rule in (F, theta, phi)."""
    a = spec.kernel.bandwidth
    dims = 2 if spec.dimension == "2d" else 3
    probabilities = np.array([r.weight for r in spec.regions], dtype=float)
    probabilities /= probabilities.sum()
    f2 = np.sum(points**2, axis=1)
    rate = 2 * math.pi / a**2
    total = np.zeros(len(points))
    for probability, region in zip(probabilities, spec.regions, strict=True):
        f0, f1 = region.frequency
        if f1 > f0:
            freq = f0 + (np.arange(nf) + 0.5) / nf * (f1 - f0)
            w_freq = 2 * freq / (f1**2 - f0**2) * (f1 - f0) / nf
        else:
            freq, w_freq = np.array([f0]), np.array([1.0])
        t0, t1 = np.radians(region.orientation)
        theta = t0 + (np.arange(nt) + 0.5) / nt * (t1 - t0) if t1 > t0 else np.array([t0])
        w_theta = np.full(len(theta), 1.0 / len(theta))
        p0, p1 = np.radians(region.elevation) if dims == 3 else (0.0, 0.0)
        if p1 > p0:
            phi = p0 + (np.arange(nphi) + 0.5) / nphi * (p1 - p0)
            w_phi = np.cos(phi) * (p1 - p0) / nphi / (math.sin(p1) - math.sin(p0))
        else:
            phi, w_phi = np.array([p0]), np.array([1.0])
        ff, tt, pp = (v.ravel() for v in np.meshgrid(freq, theta, phi, indexing="ij"))
        weight = (w_freq[:, None, None] * w_theta[None, :, None] * w_phi[None, None, :]).ravel()
        vec = np.stack([ff * np.cos(pp) * np.cos(tt), ff * np.cos(pp) * np.sin(tt)], axis=1)
        for start in range(0, len(weight), 8192):
            v, w, fm = (arr[start : start + 8192] for arr in (vec, weight, ff))
            dot = points @ v.T
            base = f2[:, None] + np.sum(v * v, axis=1)[None, :]
            value = np.exp(-rate * (base - 2 * dot)) + np.exp(-rate * (base + 2 * dot))
            value += 2 * np.exp(-rate * (f2[:, None] + fm[None, :] ** 2))
            total += probability * (value @ w)
    c_d = 0.5 * (2 * a * a) ** (-dims / 2)
    return impulse_density(spec) / 3 * c_d / a**2 / noise_variance(spec) * total


def dense_spectrum(
    spec: NoiseSpec, fx: np.ndarray, fy: np.ndarray, nf: int, nt: int, nphi: int
) -> np.ndarray:
    """Contract spectrum by brute force, independent of the module's quadrature.

    The formula written out from the contract (|G|^2 expanded; for a solid slice the projected
    frequency vector), averaged by a midpoint rule in F (density 2F / (F_max^2 - F_min^2)),
    theta (uniform) and phi (density cos phi), Richardson-extrapolated from n and 2n nodes on
    every axis (midpoint error ~ h^2, so (4 S_2n - S_n) / 3 is accurate to ~h^4).
    """
    gx, gy = np.meshgrid(fx, fy)
    points = np.stack([gx.ravel(), gy.ravel()], axis=1)
    coarse = _midpoint_spectrum(spec, points, nf, nt, nphi)
    fine = _midpoint_spectrum(spec, points, 2 * nf, 2 * nt, 2 * nphi)
    return ((4 * fine - coarse) / 3).reshape(len(fy), len(fx))


# --------------------------------------------------------------------------------------------
# Grids and orientation


def test_frequency_grid_matches_fftfreq_with_anisotropic_spacing() -> None:
    fx, fy = sp.frequency_grid((6, 8), (0.5, 0.25))
    np.testing.assert_allclose(fx, np.fft.fftshift(np.fft.fftfreq(8, 0.5)))
    np.testing.assert_allclose(fy, np.fft.fftshift(np.fft.fftfreq(6, 0.25)))
    assert np.all(np.diff(fx) > 0) and np.all(np.diff(fy) > 0)
    assert fx[0] == -1.0 and fy[0] == -2.0  # -1 / (2 dx), -1 / (2 dy)
    fx_iso, fy_iso = sp.frequency_grid((4, 4), 0.1)
    np.testing.assert_allclose(fx_iso, fy_iso)
    with pytest.raises(ValueError, match="spacing"):
        sp.frequency_grid((4, 4), (0.1, -1.0))


@pytest.mark.parametrize("kx, ky", [(5, 3), (-4, 7), (6, -2), (0, 9)])
def test_cosine_peaks_at_its_wave_vector_with_y_up(kx: int, ky: int) -> None:
    """cos(2 pi (fx x + fy y)) sampled at the contract's pixel centres (y down the rows) peaks
    at +-(fx, fy) in the returned (fx, fy) coordinates, not at the mirrored (fx, -fy)."""
    width, height = 64, 64
    window = (0.0, 0.0, 2.0, 2.0)  # dx = dy = 1/32: bins of 0.5 cycles per unit
    xs, ys = pixel_centers(window, width, height)
    dfx, dfy = 1.0 / (window[2] - window[0]), 1.0 / (window[3] - window[1])
    fx0, fy0 = kx * dfx, ky * dfy
    image = np.cos(2 * np.pi * (fx0 * xs[None, :] + fy0 * ys[:, None]) + 0.3)
    fx, fy, spectrum = sp.measured_spectrum(image, (1 / 32, 1 / 32), segment=None)
    peaks = np.argwhere(spectrum > 0.2 * spectrum.max())
    found = {(fx[j], fy[i]) for i, j in peaks if abs(fx[j] - fx0) + abs(fy[i] - fy0) < 1e-9}
    mirrored = {(fx[j], fy[i]) for i, j in peaks if abs(fx[j] - fx0) + abs(fy[i] + fy0) < 1e-9}
    assert found, "no peak at the wave vector"
    if kx != 0 and ky != 0:  # (fx, -fy) is neither peak
        assert not mirrored, "peak at the vertically mirrored frequency"
    i, j = np.unravel_index(np.argmax(spectrum), spectrum.shape)
    assert {(round(fx[j], 9), round(fy[i], 9))} <= {(fx0, fy0), (-fx0, -fy0)}
    expected_angle = math.degrees(math.atan2(fy0, fx0)) % 180
    assert sp.dominant_orientation(fx, fy, spectrum) == pytest.approx(expected_angle, abs=0.5)


def test_analytic_single_direction_peaks_at_f_cos_sin() -> None:
    spec = make_spec([((20, 20), (30, 30), 1.0)])
    fx, fy = sp.frequency_grid((128, 128), 1 / 128)
    spectrum = sp.analytic_spectrum(spec, fx, fy, alias=False)
    i, j = np.unravel_index(np.argmax(np.where(fy[:, None] > 0, spectrum, 0)), spectrum.shape)
    assert fx[j] == pytest.approx(20 * math.cos(math.pi / 6), abs=0.5)
    assert fy[i] == pytest.approx(20 * math.sin(math.pi / 6), abs=0.5)
    # point symmetry S(f) = S(-f) on the grid (the fftshifted grid has -N/2 but not N/2)
    np.testing.assert_allclose(spectrum[1:, 1:], spectrum[1:, 1:][::-1, ::-1], rtol=1e-12)


# --------------------------------------------------------------------------------------------
# Analytic spectrum


@pytest.mark.parametrize("name", ["isotropic", "direction", "mixture", "lowpass", "solid"])
def test_analytic_spectrum_integrates_to_variance_ratio(name: str) -> None:
    """Unaliased, on a grid covering the support: integral = contract / truncated variance
    (~1.0025; the spectrum is the untruncated one), and contract_variance un-normalised."""
    spec = SPECS[name]
    f = np.linspace(-70, 70, 141)  # spacing 1 << peak width 2.3: the Riemann sum is exact
    df = f[1] - f[0]
    normalised = sp.analytic_spectrum(spec, f, f, alias=False)
    raw = sp.analytic_spectrum(spec, f, f, normalised=False, alias=False)
    ratio = contract_variance(spec) / noise_variance(spec)
    # 1e-5: full-turn regions are tabulated in |f| and interpolated (error ~1e-5 of the peak)
    assert normalised.sum() * df * df == pytest.approx(ratio, rel=1e-5)
    assert raw.sum() * df * df == pytest.approx(contract_variance(spec), rel=1e-5)
    assert 1.0 < ratio < 1.01


@pytest.mark.parametrize(
    "name", ["isotropic", "sector", "wide-sector", "mixture", "lowpass", "solid", "solid-band"]
)
def test_analytic_spectrum_matches_dense_quadrature(name: str) -> None:
    """Adaptive Gauss-Legendre / Bessel quadrature vs a brute-force midpoint rule on 17 x 17
    frequencies covering every spectrum's support: < 2e-4 of the peak pointwise and in L1
    (required accuracy: 1e-3). The reference's own error, measured by doubling its node counts,
    is <= 6e-5 of the peak (solid), ~1e-6 or less otherwise; the module's is <= 1e-5."""
    spec = SPECS[name]
    f = np.linspace(-48, 48, 17)
    nodes = (100, 200, 1) if spec.dimension == "2d" else (10, 48, 48)
    reference = dense_spectrum(spec, f, f, *nodes)
    spectrum = sp.analytic_spectrum(spec, f, f, alias=False)
    assert np.max(np.abs(spectrum - reference)) < 2e-4 * reference.max()
    assert np.sum(np.abs(spectrum - reference)) < 2e-4 * reference.sum()


def test_full_turn_closed_form_matches_quadrature_of_almost_full_turn() -> None:
    """[0, 360] uses the Bessel closed form; [0, 359.9999] the Gauss-Legendre path."""
    full = make_spec([((10, 30), (0, 360), 1.0)], bandwidth=6.0)
    almost = make_spec([((10, 30), (0, 359.9999), 1.0)], bandwidth=6.0)
    f = np.linspace(-40, 40, 33)
    a = sp.analytic_spectrum(full, f, f, alias=False)
    b = sp.analytic_spectrum(almost, f, f, alias=False)
    assert np.max(np.abs(a - b)) < 1e-4 * a.max()
    # isotropic: a function of |f| only
    radius = np.hypot(*np.meshgrid(f, f))
    order = np.argsort(radius.ravel())
    same_radius = np.isclose(np.diff(radius.ravel()[order]), 0)
    values = a.ravel()[order]
    np.testing.assert_allclose(values[1:][same_radius], values[:-1][same_radius], rtol=1e-10)


def test_alias_sums_the_nine_periodic_copies() -> None:
    spec = SPECS["sector"]
    fx, fy = sp.frequency_grid((16, 24), (1 / 48, 1 / 32))  # Nyquist 24 and 16: strong aliasing
    aliased = sp.analytic_spectrum(spec, fx, fy, alias=True)
    manual = sum(
        sp.analytic_spectrum(spec, fx + kx * 48, fy + ky * 32, alias=False)
        for kx in (-1, 0, 1)
        for ky in (-1, 0, 1)
    )
    np.testing.assert_allclose(aliased, manual, rtol=1e-12)
    explicit = sp.analytic_spectrum(spec, fx, fy, alias=True, spacing=(1 / 48, 1 / 32))
    np.testing.assert_allclose(explicit, aliased, rtol=1e-12)
    assert np.max(aliased - sp.analytic_spectrum(spec, fx, fy, alias=False)) > 0.05 * aliased.max()


@pytest.mark.parametrize("name", ["sector", "mixture", "solid-band"])
def test_autocorrelation_is_the_inverse_transform_of_the_spectrum(name: str) -> None:
    """Poisson summation: d^2 sum_tau R(tau d) exp(-2 pi i f tau d) = aliased S(f) on the DFT
    grid, when the lag grid covers the support of R (exp(-pi a^2 |d|^2 / 2) < 1e-9 beyond)."""
    spec = SPECS[name]
    count, spacing = 32, 1 / 40
    lags = (np.arange(count) - count // 2) * spacing
    correlation = sp.analytic_autocorrelation(spec, lags, lags)
    assert correlation[count // 2, count // 2] == pytest.approx(
        contract_variance(spec) / noise_variance(spec), rel=1e-9
    )
    transform = np.fft.fftshift(np.fft.fft2(np.fft.ifftshift(correlation))).real * spacing**2
    fx, fy = sp.frequency_grid((count, count), spacing)
    spectrum = sp.analytic_spectrum(spec, fx, fy, alias=True)
    assert np.max(np.abs(transform - spectrum)) < 1e-6 * spectrum.max()


def test_surface_plane_spectrum_keeps_the_painted_frequency() -> None:
    """Surface noise on z = const projects each direction into the plane with its full F.

    One direction 60 degrees out of the plane: the solid slice shows F cos(60) = 10, the
    surface plane F = 20. A 512^2 render (seed 3, window 4 units) must match the surface
    theory (score < FIDELITY_THRESHOLD, calibrated in test_statistics) and not the solid one.
    """
    from designer.reference import render_slice

    regions = [((20, 20), (30, 30), 1.0, (60, 60))]
    surface = make_spec(regions, bandwidth=6.0, dimension="surface", seed=3)
    solid = make_spec(regions, bandwidth=6.0, dimension="solid", seed=3)
    from designer.params import noise_params

    size, width = 512, 4.0
    xs, ys = pixel_centers((0.0, 0.0, width, width), size, size)
    image = render_slice(noise_params(surface), xs, ys, 0.0)
    spacing = width / size
    assert sp.spectrum_report(surface, image, spacing).fidelity < sp.FIDELITY_THRESHOLD
    assert sp.spectrum_report(solid, image, spacing).fidelity > 2 * sp.FIDELITY_THRESHOLD
    fx, fy = sp.frequency_grid((size, size), spacing)
    expected = sp.analytic_spectrum(surface, fx, fy)
    peak = np.unravel_index(np.argmax(expected), expected.shape)
    assert math.hypot(fx[peak[1]], fy[peak[0]]) == pytest.approx(20.0, abs=2 * (fx[1] - fx[0]))


# --------------------------------------------------------------------------------------------
# Welch estimate and its expectation


@pytest.mark.parametrize("segment", [None, 64, 32])
def test_welch_normalisation_on_white_noise(segment: int | None) -> None:
    """White noise of variance v: E[S] = v dx dy in every bin, so sum S dfx dfy = v.

    256 x 192 samples: the mean over bins has relative error ~ 1 / sqrt(N) ~ 0.5 %.
    """
    rng = np.random.default_rng(1)
    image = 3.0 * rng.standard_normal((192, 256))
    dx, dy = 0.5, 0.25
    fx, fy, spectrum = sp.measured_spectrum(image, (dx, dy), segment=segment)
    expected_shape = (192, 256) if segment is None else (segment, segment)
    assert spectrum.shape == expected_shape == (len(fy), len(fx))
    total = spectrum.sum() * (fx[1] - fx[0]) * (fy[1] - fy[0])
    # Hann-weighted variance: N_eff ~ 0.26 N per segment (sum w^2)^2 / sum w^4; relative sd
    # sqrt(2 / N_eff) ~ 1.2 % for one 192 x 256 segment, < 0.5 % averaged over Welch segments
    assert total == pytest.approx(image.var(), rel=0.05 if segment is None else 0.02)
    # flat: each quadrant's mean level is v dx dy (one periodogram bin is exponentially
    # distributed; a quadrant averages >= 1000 effectively independent values: ~3 % at 1 sd)
    rows, cols = spectrum.shape
    for quadrant in (np.s_[: rows // 2, : cols // 2], np.s_[rows // 2 :, cols // 2 :]):
        assert spectrum[quadrant].mean() / (9.0 * dx * dy) == pytest.approx(1.0, abs=0.12)


def test_welch_segment_is_clipped_to_the_image_and_mean_is_removed() -> None:
    rng = np.random.default_rng(2)
    image = 100.0 + rng.standard_normal((40, 50))
    fx, fy, spectrum = sp.measured_spectrum(image, 1.0, segment=64)
    assert spectrum.shape == (40, 50) and len(fx) == 50 and len(fy) == 40
    # the offset of 100 is gone: the DC bin is not ~ 100^2 * N
    assert spectrum[20, 25] < 10 * np.median(spectrum)
    with pytest.raises(ValueError, match="segment"):
        sp.measured_spectrum(image, 1.0, segment=1)
    with pytest.raises(ValueError, match="2-D"):
        sp.measured_spectrum(image[0], 1.0)


def test_expected_welch_matches_brute_force_quadratic_form() -> None:
    """E|DFT(w (x - mean x))|^2 = a_k^H P C P a_k with C the pixel covariance, P the
    mean-removal projector and a_k the windowed Fourier vector: an 8 x 6 segment with
    anisotropic spacing, computed with explicit matrices."""
    spec = SPECS["sector"]
    rows, cols, dx, dy = 6, 8, 1 / 40, 1 / 30
    _, _, expected = sp.expected_welch_spectrum(spec, (rows, cols), (dx, dy))
    iy, ix = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    iy, ix = iy.ravel(), ix.ravel()
    lag_x = np.arange(-(cols - 1), cols) * dx
    lag_y = np.arange(-(rows - 1), rows) * dy
    table = sp.analytic_autocorrelation(spec, lag_x, lag_y)
    covariance = table[
        (iy[None, :] - iy[:, None]) + rows - 1, (ix[None, :] - ix[:, None]) + cols - 1
    ]
    n = rows * cols
    projector = np.eye(n) - np.full((n, n), 1.0 / n)
    hann_y = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(rows) / rows)
    hann_x = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(cols) / cols)
    window = (hann_y[:, None] * hann_x[None, :]).ravel()
    brute = np.empty((rows, cols))
    middle = projector @ covariance @ projector
    for ky in range(rows):
        for kx in range(cols):
            vector = window * np.exp(-2j * np.pi * (ky * iy / rows + kx * ix / cols))
            brute[ky, kx] = np.real(np.conj(vector) @ middle @ vector)
    brute = np.fft.fftshift(brute) * dx * dy / np.sum(window**2)
    np.testing.assert_allclose(expected, brute, rtol=1e-9, atol=1e-12 * brute.max())


def test_expected_welch_tends_to_the_analytic_spectrum_for_long_segments() -> None:
    """With 256-pixel segments the Hann leakage (+-2 bins of 0.25 cycles/unit) is small compared
    with the spectral width (a / (2 sqrt pi) = 2.3): TV distance < 0.01 to the aliased analytic
    spectrum, while 16-pixel segments (bins of 4 cycles/unit) are visibly smoothed (> 0.05)."""
    spec = SPECS["mixture"]
    spacing = 1 / 64
    fx, fy, long = sp.expected_welch_spectrum(spec, (256, 256), spacing)
    analytic = sp.analytic_spectrum(spec, fx, fy, alias=True)
    assert sp.fidelity(long, analytic) < 0.01
    assert long.sum() * (fx[1] - fx[0]) ** 2 == pytest.approx(1.0, abs=0.01)
    fx, fy, short = sp.expected_welch_spectrum(spec, (16, 16), spacing)
    assert sp.fidelity(short, sp.analytic_spectrum(spec, fx, fy, alias=True)) > 0.05


# --------------------------------------------------------------------------------------------
# Profiles and summaries


def test_radial_profile_of_a_ring_indicator() -> None:
    fx, fy = sp.frequency_grid((128, 128), 1 / 128)
    radius = np.hypot(*np.meshgrid(fx, fy))
    spectrum = ((radius >= 20) & (radius < 30)).astype(float)
    centres, profile = sp.radial_profile(fx, fy, spectrum, bins=np.arange(0, 61, 5.0))
    np.testing.assert_allclose(centres, np.arange(2.5, 60, 5))
    np.testing.assert_allclose(profile[[4, 5]], 1.0)  # bins [20, 25) and [25, 30)
    np.testing.assert_allclose(profile[[0, 1, 2, 3, 6, 7, 8, 9, 10, 11]], 0.0)
    centres, profile = sp.radial_profile(fx, fy, spectrum, bins=16)
    assert centres[-1] == pytest.approx(64 - 2, abs=1e-9)  # up to min Nyquist = 64
    _, sparse = sp.radial_profile(fx, fy, spectrum, bins=np.array([0.0, 0.1, 0.2, 0.3]))
    assert sparse[0] == 0.0 and np.isnan(sparse[1]) and np.isnan(sparse[2])  # empty bins


def test_angular_profile_folds_orientations() -> None:
    fx, fy = sp.frequency_grid((128, 128), 1 / 128)
    gx, gy = np.meshgrid(fx, fy)
    angle = np.degrees(np.arctan2(gy, gx)) % 360
    wedge = ((angle >= 40) & (angle < 50)) | ((angle >= 220) & (angle < 230))
    spectrum = wedge.astype(float)
    centres, profile = sp.angular_profile(fx, fy, spectrum, bins=18, f_range=(10, 60))
    np.testing.assert_allclose(centres, np.arange(5, 180, 10))
    assert profile[4] == pytest.approx(1.0)  # [40, 50)
    np.testing.assert_allclose(np.delete(profile, 4), 0.0)
    # only one half-plane: the fold puts it in the same bin
    half = (wedge & (gy > 0)).astype(float)
    _, half_profile = sp.angular_profile(fx, fy, half, bins=18, f_range=(10, 60))
    assert half_profile[4] == pytest.approx(0.5, abs=0.05)


def test_angular_profile_and_orientation_of_analytic_spectra() -> None:
    fx, fy = sp.frequency_grid((128, 128), 1 / 128)
    for angle in (0.0, 30.0, 90.0, 120.0, 179.0):
        spec = make_spec([((20, 20), (angle, angle), 1.0)])
        spectrum = sp.analytic_spectrum(spec, fx, fy, alias=False)
        # 5-degree bins (~1.7 grid cells wide at |f| = 20): the peak is in the bin of angle
        centres, profile = sp.angular_profile(fx, fy, spectrum, bins=36, f_range=(10, 30))
        peak = centres[np.nanargmax(profile)]
        assert abs((peak - angle + 90) % 180 - 90) <= 2.5
        orientation = sp.dominant_orientation(fx, fy, spectrum)
        assert 0.0 <= orientation < 180.0
        difference = (orientation - angle + 90) % 180 - 90
        assert abs(difference) < 0.05
        assert sp.spectral_anisotropy(fx, fy, spectrum) > 0.9
    isotropic = sp.analytic_spectrum(SPECS["isotropic"], fx, fy, alias=False)
    assert sp.spectral_anisotropy(fx, fy, isotropic) < 1e-6


def test_mean_radial_frequency_of_rings_and_analytic_spectra() -> None:
    fx, fy = sp.frequency_grid((256, 256), 1 / 256)
    radius = np.hypot(*np.meshgrid(fx, fy))
    ring = np.exp(-0.5 * ((radius - 40) / 0.5) ** 2)
    assert sp.mean_radial_frequency(fx, fy, ring) == pytest.approx(40, rel=2e-3)
    # a narrow isotropic band well above a: mean |f| ~ E[F] = 2/3 (F1^3 - F0^3) / (F1^2 - F0^2)
    spec = make_spec([((40, 60), (0, 360), 1.0)], bandwidth=2.0)
    spectrum = sp.analytic_spectrum(spec, fx, fy, alias=False)
    expected = 2 / 3 * (60**3 - 40**3) / (60**2 - 40**2)
    assert sp.mean_radial_frequency(fx, fy, spectrum) == pytest.approx(expected, rel=2e-3)


def test_fidelity_is_a_total_variation_distance() -> None:
    rng = np.random.default_rng(3)
    p = rng.random((8, 8))
    q = rng.random((8, 8))
    assert sp.fidelity(p, p) == 0.0
    assert sp.fidelity(p, 7.5 * p) == pytest.approx(0.0, abs=1e-15)  # shape only
    assert sp.fidelity(p, q) == pytest.approx(sp.fidelity(q, p))
    manual = 0.5 * np.abs(p / p.sum() - q / q.sum()).sum()
    assert sp.fidelity(p, q) == pytest.approx(manual)
    disjoint_a = np.zeros((4, 4))
    disjoint_b = np.zeros((4, 4))
    disjoint_a[0, 0], disjoint_b[3, 3] = 1.0, 2.0
    assert sp.fidelity(disjoint_a, disjoint_b) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="shapes"):
        sp.fidelity(p, q[:4])
    with pytest.raises(ValueError, match="non-negative"):
        sp.fidelity(p, -q)
    with pytest.raises(ValueError, match="positive"):
        sp.fidelity(p, np.zeros_like(q))


def test_spectrum_report_on_a_synthetic_field_with_known_spectrum() -> None:
    """A Gaussian field synthesised from the expected Welch spectrum's source (the aliased
    analytic spectrum on the full-image grid) matches its spec and not a rotated one."""
    spec = make_spec([((16, 24), (20, 60), 1.0)], bandwidth=6.0)
    size, spacing = 256, 1 / 64
    fx, fy = sp.frequency_grid((size, size), spacing)
    target = sp.analytic_spectrum(spec, fx, fy, alias=True)
    rng = np.random.default_rng(4)
    noise = np.fft.fft2(rng.standard_normal((size, size)))
    amplitude = np.sqrt(np.fft.ifftshift(target) / (spacing * spacing))
    field = np.fft.ifft2(noise * amplitude).real[::-1]  # rows down, as rendered
    report = sp.spectrum_report(spec, field, spacing)
    assert report.segment == (64, 64) and report.measured.shape == report.analytic.shape
    assert report.fidelity < sp.FIDELITY_THRESHOLD and report.matches
    assert report.analytic_orientation == pytest.approx(40.0, abs=0.5)
    assert report.measured_orientation == pytest.approx(40.0, abs=3.0)
    assert report.measured_mean_frequency == pytest.approx(report.analytic_mean_frequency, rel=0.02)
    assert report.analytic_anisotropy > 0.3
    rotated = make_spec([((16, 24), (50, 90), 1.0)], bandwidth=6.0)
    assert not sp.spectrum_report(rotated, field, spacing).matches
