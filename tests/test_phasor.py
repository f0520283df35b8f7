"""Phasor outputs on the numpy reference: profiles, channels, Re Z = N, and their statistics.

The statistical tests sample the noise at points on a grid whose spacing exceeds the kernel
diameter ``2 r``: no impulse reaches two points, so (the impulses being a Poisson process)
the samples are exactly independent and the textbook bounds of the Kolmogorov-Smirnov
statistic apply. Each bound is the 0.1 % critical value (``1.95 / sqrt(N)`` one-sample,
``1.95 sqrt((N1 + N2) / (N1 N2))`` two-sample): a correct implementation fails a given
seed with probability 0.001; the seeds are fixed, so the outcome is deterministic.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy import stats
from spec_helpers import make_spec

import designer
from designer.params import noise_params, pixel_centers
from designer.phasor import (
    CHANNELS,
    PROFILES,
    check_channels,
    output_channels,
    profile_index,
    profile_wave,
)
from designer.reference import evaluate_points, render_slice
from designer.spec import NoiseSpec, replace

ALL = ("value", "phase", "intensity")
# Isotropic ring well above the bandwidth (F / a = 4): Re Z and Im Z have equal variance
# (their difference is exp(-2 pi F^2 / a^2) ~ 1e-44), so Z is circular.
RING = (((14, 18), (0, 360), 1.0),)
BANDWIDTH = 4.0
SAMPLES = 10_000  # independent points: the KS bound 1.95 / sqrt(N) is 0.0195
KS_ONE = 1.95 / math.sqrt(SAMPLES)


def _phasor(spec: NoiseSpec, profile: str = "sine") -> NoiseSpec:
    return replace(spec, output={"mode": "phasor", "profile": profile})


def _independent_points(spec: NoiseSpec, count: int, seed: int) -> NDArray[np.float64]:
    """``count`` points on a square grid of spacing 2.05 r (kernels never reach two points),
    the grid jittered and offset at random (fixed seed)."""
    radius = noise_params(spec).radius
    side = math.ceil(math.sqrt(count))
    spacing = 2.05 * radius
    rng = np.random.default_rng(seed)
    index = np.stack(np.meshgrid(np.arange(side), np.arange(side)), axis=-1).reshape(-1, 2)
    jitter = rng.uniform(-0.01, 0.01, size=index.shape) * radius
    return (index[:count] * spacing + jitter[:count] + rng.uniform(-1e3, 1e3, size=2)).astype(
        np.float64
    )


@functools.cache
def _samples(profile: str, seed: int = 3) -> NDArray[np.float32]:
    """(value, phase, intensity) of a phasor spec at SAMPLES independent points."""
    spec = _phasor(make_spec(RING, bandwidth=BANDWIDTH, seed=seed), profile)
    points = _independent_points(spec, SAMPLES, seed)
    return designer.evaluate(spec, points, channels=ALL)


# --------------------------------------------------------------------------------------------
# The formulas


def test_profiles_at_known_angles() -> None:
    angles = np.array([0.0, 0.25, 0.5, 0.75, 1.0, -0.25, -0.5, -1.0]) * math.pi
    re, im = np.cos(angles), np.sin(angles)
    assert np.allclose(profile_wave(re, im, "sine"), np.sin(angles), atol=1e-15)
    assert profile_wave(re, im, "square").tolist() == [1, 1, 1, 1, 1, -1, -1, -1]
    assert np.allclose(
        profile_wave(re, im, "triangle"), [0, 0.5, 1, 0.5, 0, -0.5, -1, 0], atol=1e-15
    )
    assert np.allclose(
        profile_wave(re, im, "sawtooth"), [0, 0.25, 0.5, 0.75, 1, -0.25, -0.5, -1], atol=1e-15
    )
    # only the angle matters
    for profile in PROFILES:
        assert np.allclose(profile_wave(7 * re, 7 * im, profile), profile_wave(re, im, profile))


def test_profiles_on_a_dense_circle() -> None:
    angles = np.linspace(-math.pi, math.pi, 100_001)
    re, im = np.cos(angles), np.sin(angles)
    triangle = profile_wave(re, im, "triangle")
    assert np.allclose(triangle, (2 / math.pi) * np.arcsin(np.sin(angles)), atol=1e-9)
    assert np.allclose(profile_wave(re, im, "sawtooth")[1:-1], angles[1:-1] / math.pi)
    square = profile_wave(re, im, "square")
    assert set(np.unique(square).tolist()) == {-1.0, 1.0}
    assert np.array_equal(square[1:-1] > 0, np.sin(angles[1:-1]) >= 0)
    for profile in PROFILES:
        values = profile_wave(re, im, profile)
        assert values.min() >= -1.0 and values.max() <= 1.0


def test_zero_sum_has_defined_outputs() -> None:
    out = output_channels(np.zeros(1), np.zeros(1), 2.0, "sine", ALL)
    assert out.tolist() == [[0.0, 0.5, 0.0]]
    assert profile_wave(0.0, 0.0, "square").tolist() == 1.0
    assert profile_wave(0.0, 0.0, "sawtooth").tolist() == 0.0


def test_channels_are_checked() -> None:
    assert check_channels("value, phase") == ("value", "phase")
    assert check_channels(["intensity"]) == ("intensity",)
    with pytest.raises(ValueError, match=r"^channels: 'hue' is not allowed; allowed: value, "):
        check_channels(["value", "hue"])
    with pytest.raises(ValueError, match="names a channel twice"):
        check_channels(["phase", "phase"])
    with pytest.raises(ValueError, match="none given"):
        check_channels([])
    assert [profile_index(None), *map(profile_index, PROFILES)] == [0, 1, 2, 3, 4]
    assert CHANNELS == ALL


# --------------------------------------------------------------------------------------------
# Re Z = N, and the two CPU strategies


@pytest.mark.parametrize("dimension", ["2d", "solid", "surface"])
def test_real_part_is_the_gabor_output(dimension: str) -> None:
    regions = (((12, 20), (0, 360), 1.0, (-90, 90)),) if dimension != "2d" else RING
    gabor = make_spec(regions, bandwidth=6.0, dimension=dimension, seed=11, z=0.3)
    size = 48
    n = designer.render(gabor, size, size, backend="cpu")
    for profile in PROFILES:
        out = designer.render(_phasor(gabor, profile), size, size, backend="cpu", channels=ALL)
        assert out.shape == (size, size, 3) and out.dtype == np.float32
        angle = 2 * math.pi * (out[..., 1].astype(np.float64) - 0.5)
        real = out[..., 2] * np.cos(angle)
        # float32 rounding of the phase (~6e-8 turns) and intensity (values up to ~4)
        assert np.max(np.abs(real - n)) < 2e-5
        expected = profile_wave(real, out[..., 2] * np.sin(angle), profile)
        away = _away_from_jumps(out[..., 1], profile, 1e-4)
        assert np.max(np.abs(out[..., 0] - expected)[away]) < 1e-4


def _away_from_jumps(phase: NDArray[np.float32], profile: str, margin: float) -> NDArray[np.bool_]:
    """Where the phase channel (turns, 0.5 at arg Z = 0) is ``margin`` turns or more from a
    jump of the profile: arg Z = +-pi for square and sawtooth, also arg Z = 0 for square."""
    turns = phase.astype(np.float64)
    far = np.minimum(turns, 1.0 - turns) >= margin  # arg Z = +-pi: phase 0 or 1
    if profile == "square":
        far &= np.abs(turns - 0.5) >= margin
    return far


def test_gabor_value_unchanged_by_the_channels() -> None:
    spec = make_spec(RING, bandwidth=BANDWIDTH, seed=2)
    n = designer.render(spec, 40, 32, backend="cpu")
    out = designer.render(spec, 40, 32, backend="cpu", channels=("intensity", "value"))
    assert np.array_equal(out[..., 1], n)  # bit for bit
    points = np.random.default_rng(0).uniform(-2, 2, size=(300, 2))
    values = designer.evaluate(spec, points)
    both = designer.evaluate(spec, points, channels=("value", "phase"))
    assert np.array_equal(both[:, 0], values)


@pytest.mark.parametrize("dimension", ["2d", "solid", "surface"])
def test_gather_and_splat_agree_on_every_channel(dimension: str) -> None:
    regions = (((12, 20), (0, 120), 1.0, (-30, 60)),) if dimension != "2d" else RING
    spec = _phasor(
        make_spec(regions, bandwidth=6.0, dimension=dimension, seed=5, z=-0.7), "triangle"
    )
    params = noise_params(spec)
    xs, ys = pixel_centers((0.1, -0.4, 0.9, 0.2), 24, 18)
    depth = spec.view.z if params.dims == 3 else None
    image = render_slice(params, xs, ys, depth, channels=ALL)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    if params.dims == 3:
        grid = np.column_stack([grid, np.full(len(grid), spec.view.z)])
    points = evaluate_points(params, grid, channels=ALL).reshape(image.shape)
    assert np.max(np.abs(image[..., 2] - points[..., 2])) < 1e-5
    turn = image[..., 1] - points[..., 1]
    circular = np.abs(turn - np.round(turn))
    assert np.max(circular[image[..., 2] > 1e-3]) < 1e-5
    assert np.max(np.abs(image[..., 0] - points[..., 0])) < 1e-4  # triangle is continuous


# --------------------------------------------------------------------------------------------
# Statistics (independent samples, see the module docstring)


@pytest.mark.slow
def test_sine_profile_has_the_arcsine_distribution() -> None:
    values = _samples("sine")[:, 0].astype(np.float64)
    assert values.min() >= -1.0 and values.max() <= 1.0
    arcsine = stats.kstest(values, lambda v: 0.5 + np.arcsin(np.clip(v, -1, 1)) / math.pi)
    assert arcsine.statistic < KS_ONE, arcsine
    # the check can fail: the Gabor value (about normal) is far from arcsine-distributed
    gabor = _samples("sine")[:, 2] * np.cos(2 * math.pi * (_samples("sine")[:, 1] - 0.5))
    clipped = np.clip(gabor / 3.0, -1.0, 1.0)
    assert stats.kstest(clipped, lambda v: 0.5 + np.arcsin(v) / math.pi).statistic > 5 * KS_ONE


@pytest.mark.slow
def test_phase_is_uniform() -> None:
    phase = _samples("sine")[:, 1].astype(np.float64)
    assert phase.min() >= 0.0 and phase.max() <= 1.0
    uniform = stats.kstest(phase, "uniform")
    assert uniform.statistic < KS_ONE, uniform
    # the same in 16 bins: chi-square with 15 degrees of freedom, 0.1 % critical value 37.7
    counts = np.histogram(phase, bins=16, range=(0.0, 1.0))[0]
    chi2 = float(np.sum((counts - SAMPLES / 16) ** 2 / (SAMPLES / 16)))
    assert chi2 < stats.chi2.ppf(0.999, 15), chi2


@pytest.mark.slow
@pytest.mark.parametrize("profile", ["triangle", "sawtooth"])
def test_triangle_and_sawtooth_are_uniform_on_the_interval(profile: str) -> None:
    # a uniform phase makes both waves uniform on [-1, 1]
    values = _samples(profile)[:, 0].astype(np.float64)
    result = stats.kstest(values, stats.uniform(loc=-1.0, scale=2.0).cdf)
    assert result.statistic < KS_ONE, result


@pytest.mark.slow
def test_value_does_not_depend_on_the_intensity() -> None:
    samples = _samples("sine")
    value, intensity = samples[:, 0].astype(np.float64), samples[:, 2].astype(np.float64)
    low = intensity < np.median(intensity)
    bound = 1.95 * math.sqrt(2.0 / (SAMPLES / 2))  # two samples of N/2 each: 0.039
    split = stats.ks_2samp(value[low], value[~low])
    assert split.statistic < bound, split
    # |value| and intensity uncorrelated: the standard error of r is 1 / sqrt(N) = 0.01
    r = float(np.corrcoef(np.abs(value), intensity)[0, 1])
    assert abs(r) < 4.0 / math.sqrt(SAMPLES), r
    # the check can fail: the Gabor value's magnitude follows the intensity
    gabor = intensity * np.cos(2 * math.pi * (samples[:, 1] - 0.5))
    assert stats.ks_2samp(gabor[low], gabor[~low]).statistic > 3 * bound
    assert float(np.corrcoef(np.abs(gabor), intensity)[0, 1]) > 0.5


@pytest.mark.slow
def test_intensity_is_normalised_by_sigma() -> None:
    # circular Z with Var(Re Z) = sigma^2 = Var(Im Z): E[(|Z| / sigma)^2] = 2; the squared
    # intensity of a near-Gaussian Z is about exponential (sd 2), so the mean of N samples has
    # a standard error of 2 / sqrt(N) = 0.02; the bound is 5 of them
    intensity = _samples("sine")[:, 2].astype(np.float64)
    assert abs(float(np.mean(intensity**2)) - 2.0) < 0.1


@pytest.mark.slow
def test_square_profile_takes_two_values() -> None:
    spec = _phasor(make_spec(RING, bandwidth=BANDWIDTH, seed=8), "square")
    image = designer.render(spec, 96, 96, backend="cpu")
    assert set(np.unique(image).tolist()) == {-1.0, 1.0}
    values = _samples("square")[:, 0]
    assert set(np.unique(values).tolist()) == {-1.0, 1.0}
    # P(+1) = 1/2 with a uniform phase: binomial standard error 0.005, bound 4 of them
    assert abs(float(np.mean(values > 0)) - 0.5) < 0.02


@pytest.mark.parametrize("profile", PROFILES)
def test_evaluate_returns_the_phasor_value(profile: str) -> None:
    spec = _phasor(make_spec(RING, bandwidth=BANDWIDTH, seed=6), profile)
    xs, ys = pixel_centers((0.0, 0.0, 1.0, 1.0), 20, 16)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    values = designer.evaluate(spec, grid)
    assert values.shape == (len(grid),) and values.dtype == np.float32
    channels = designer.evaluate(spec, grid, channels=ALL)
    assert np.array_equal(values, channels[:, 0])
    expected = profile_wave(
        *(channels[:, 2] * f(2 * np.pi * (channels[:, 1] - 0.5)) for f in (np.cos, np.sin)),
        profile,
    )
    away = _away_from_jumps(channels[:, 1], profile, 1e-4)
    assert np.max(np.abs(values - expected)[away]) < 1e-4
    # and the render's value at the same pixel centres (splat vs gather)
    image = designer.render(spec, 20, 16, window=(0, 0, 1, 1), backend="cpu").reshape(-1)
    assert np.max(np.abs(image - values)[away]) < 1e-4


def _contract_sum(spec: NoiseSpec, points: NDArray[np.float64]) -> NDArray[np.complex128]:
    """``Z(x) = sum_i w_i exp(-pi a^2 |x - x_i|^2) exp(i 2 pi F_i <x - x_i, omega_i>)`` over
    the impulses within ``r`` (CONTRACT.md, "Phasor outputs"), summed here from the impulses
    alone: positions and frequencies converted to noise units, the kernel written from the
    contract's formula (not the reference's float32 cell-unit arithmetic)."""
    from designer.reference import generate_impulses

    params = noise_params(spec)
    side, a, radius = params.cell_size, spec.kernel.bandwidth, params.radius
    low = np.floor((points.min(axis=0) - radius) / side).astype(int)
    high = np.floor((points.max(axis=0) + radius) / side).astype(int)
    cells = np.array(
        [(i, j) for i in range(low[0], high[0] + 1) for j in range(low[1], high[1] + 1)]
    )
    impulses = generate_impulses(params, cells)
    centres = (impulses.cell + impulses.position.astype(np.float64)) * side  # (K, 2) units
    frequency = impulses.frequency / side  # F omega, cycles per unit
    sums = np.zeros(len(points), dtype=np.complex128)
    for index, point in enumerate(points):
        offset = point[None, :] - centres
        distance2 = np.sum(offset * offset, axis=1)
        near = distance2 < radius * radius
        phase = 2.0 * math.pi * np.sum(frequency[near] * offset[near], axis=1)
        envelope = np.exp(-math.pi * a * a * distance2[near])
        sums[index] = np.sum(impulses.weight[near] * envelope * np.exp(1j * phase))
    return sums


def test_imaginary_part_matches_an_independent_sum() -> None:
    """``Im Z`` (sign and phase origin included), as the phase and intensity channels and the
    sine profile carry it, equals the contract's complex sum computed independently, at
    scattered points (gather) and at pixel centres (splat). A conjugated sum (``Im Z``
    negated) or a phase measured from another origin fails this; ``Re Z`` alone would not."""
    spec = _phasor(make_spec([((6.0, 9.0), (20.0, 70.0), 1.0)], bandwidth=10.0, seed=5))
    sigma = noise_params(spec).sigma
    points = np.random.default_rng(11).uniform(0.0, 1.0, (40, 2))
    width, height = 12, 9
    xs, ys = np.meshgrid(*pixel_centers((0.0, 0.0, 1.0, 1.0), width, height))  # (H, W) each
    pixels = np.stack([xs.ravel(), ys.ravel()], axis=1)
    rendered = designer.render(
        spec, width, height, window=[0, 0, 1, 1], backend="cpu", channels=ALL
    )
    for where, channels in (
        (points, designer.evaluate(spec, points, channels=ALL)),
        (pixels, rendered.reshape(-1, len(ALL))),
    ):
        expected = _contract_sum(spec, where)
        value, phase, intensity = (channels[:, i].astype(np.float64) for i in range(3))
        angle = 2.0 * math.pi * (phase - 0.5)  # arg Z
        tolerance = 2e-4 * float(np.max(np.abs(expected)))
        assert np.max(np.abs(sigma * intensity * np.cos(angle) - expected.real)) < tolerance
        assert np.max(np.abs(sigma * intensity * np.sin(angle) - expected.imag)) < tolerance
        assert np.max(np.abs(value - np.sin(np.angle(expected)))) < 1e-3  # sine: Im Z / |Z|
        assert np.count_nonzero(expected.imag > 0) > 5 < np.count_nonzero(expected.imag < 0)
