"""Contract statistics of the numpy reference: unit variance, spectrum, orientation, frequency.

Every check uses fixed seeds, so the outcome is deterministic; each tolerance is justified by
the sample size and by the seed-to-seed spread measured while writing the test (quoted in the
comments). Renders are cached per (case, seed, size) and shared between tests.

Run ``python tests/test_statistics.py`` to print the calibration of
``designer.spectrum.FIDELITY_THRESHOLD`` (fidelity scores of correct and mismatched theories
over many seeds; a few minutes).
"""

from __future__ import annotations

import functools
import math
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from skimage.feature import structure_tensor
from spec_helpers import make_spec

from designer import spectrum as sp
from designer.params import noise_params, pixel_centers
from designer.reference import render_slice
from designer.spec import NoiseSpec


@dataclass(frozen=True)
class Case:
    """A spec (as raw regions) with the window it is rendered over."""

    regions: tuple[tuple[Any, ...], ...]
    bandwidth: float = 8.0
    dimension: str = "2d"
    z: float = 0.0
    pixel: float = 1 / 64  # pixel spacing, noise units

    def spec(
        self,
        seed: int = 0,
        frequency_scale: float = 1.0,
        rotation: float = 0.0,
        bandwidth_scale: float = 1.0,
    ) -> NoiseSpec:
        regions = [
            (
                tuple(f * frequency_scale for f in region[0]),
                tuple(t + rotation for t in region[1]),
                *region[2:],
            )
            for region in self.regions
        ]
        return make_spec(
            regions,
            bandwidth=self.bandwidth * bandwidth_scale,
            dimension=self.dimension,
            seed=seed,
            z=self.z,
            name="statistics",
        )


# Bands sit well below Nyquist (32 cycles/unit at 1/64 units per pixel) except for the tails.
CASES = {
    "isotropic": Case(regions=(((16, 24), (0, 360), 1.0),)),
    "direction": Case(regions=(((20, 20), (30, 30), 1.0),)),
    "mixture": Case(regions=(((12, 16), (0, 360), 1.0), ((24, 28), (60, 80), 2.0))),
    # F << a: the cross term exp(-2 pi F^2 / a^2) of sigma^2 is large (up to a factor 2)
    "lowpass": Case(regions=(((0, 4), (0, 360), 1.0),)),
    "solid": Case(regions=(((16, 24), (0, 360), 1.0, (-90, 90)),), dimension="solid", z=0.3),
    "solid-band": Case(regions=(((16, 24), (0, 120), 1.0, (20, 60)),), dimension="solid", z=-5.2),
    # Lagae's 2009 demo in pixel units (contract): a = 0.05 / px, F0 = 0.0625 c/px, 45 degrees
    "lagae": Case(regions=(((0.0625, 0.0625), (45, 45), 1.0),), bandwidth=0.05, pixel=1.0),
}


@functools.cache
def render_case(name: str, seed: int, size: int = 256) -> np.ndarray:
    """Render ``size`` x ``size`` pixels of a case from (0, 0) with the case's pixel spacing."""
    case = CASES[name]
    params = noise_params(case.spec(seed))
    extent = size * case.pixel
    xs, ys = pixel_centers((0.0, 0.0, extent, extent), size, size)
    return render_slice(params, xs, ys, case.z if params.dims == 3 else None)


# --------------------------------------------------------------------------------------------
# Mean and variance

# seeds and image size per case, chosen so that the standard error of the pooled variance is
# ~1 % or less (measured seed-to-seed spread of one image's variance: isotropic 1.5 %, direction
# 2.4 %, mixture 1.4 %, solid 1.3 % at 256^2; lowpass 4.1 % and lagae 6.1 % at 256^2, about
# halved at 512^2), so the contract's 5 % is >= 4 standard errors.
VARIANCE_SAMPLES = {
    "isotropic": (8, 256),
    "direction": (8, 256),
    "mixture": (8, 256),
    "solid": (8, 256),
    "solid-band": (8, 256),
    "lowpass": (8, 512),
    "lagae": (16, 512),
}


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(name, marks=[pytest.mark.slow] if VARIANCE_SAMPLES[name][1] > 256 else [])
        for name in VARIANCE_SAMPLES
    ],
)
def test_mean_zero_and_unit_variance(name: str) -> None:
    """E[n] = 0 and E[n^2] = 1 (contract: Normalisation), over 8 (lagae: 16) seeds.

    The standard error is estimated from the spread of the per-image values (independent
    seeds); the test requires it to be < 1.25 % so that the 5 % tolerance is >= 4 standard
    errors, and the mean to be within 4.5 standard errors (t with 7 dof: p ~ 0.3 %) of 0.
    """
    seeds, size = VARIANCE_SAMPLES[name]
    images = [render_case(name, seed, size) for seed in range(seeds)]
    second = np.array([np.mean(image.astype(np.float64) ** 2) for image in images])
    means = np.array([np.mean(image, dtype=np.float64) for image in images])
    variance = float(second.mean())
    variance_se = float(second.std(ddof=1) / math.sqrt(seeds))
    mean = float(means.mean())
    mean_se = float(means.std(ddof=1) / math.sqrt(seeds))
    assert variance_se < 0.0125, f"sample too small: SE {variance_se:.4f}"
    assert abs(variance - 1.0) < 0.05, f"variance {variance:.4f} (SE {variance_se:.4f})"
    assert abs(mean) < max(4.5 * mean_se, 1e-3), f"mean {mean:.4f} (SE {mean_se:.4f})"
    assert abs(mean) < 0.05


# --------------------------------------------------------------------------------------------
# Spectrum vs theory

FIDELITY_SEEDS = range(4)


@pytest.mark.parametrize("name", ["isotropic", "direction", "mixture", "solid", "lagae"])
def test_measured_spectrum_matches_theory(name: str) -> None:
    """Welch spectrum of 256^2 renders vs the expected Welch spectrum of the spec.

    Correct specs score 0.03 - 0.09 at 256^2 (calibration over 20 seeds, see FIDELITY_THRESHOLD),
    so every one of 4 seeds must be under the threshold (0.15).
    """
    case = CASES[name]
    for seed in FIDELITY_SEEDS:
        report = sp.spectrum_report(case.spec(seed), render_case(name, seed), case.pixel)
        assert report.fidelity < sp.FIDELITY_THRESHOLD, (seed, report.fidelity)
        assert report.matches


@pytest.mark.parametrize(
    "name, frequency_scale, rotation",
    [
        ("isotropic", 1.3, 0.0),
        ("direction", 1.3, 0.0),
        ("direction", 1.0, 30.0),
        ("mixture", 1.3, 0.0),
        ("mixture", 1.0, 30.0),
        ("solid", 1.3, 0.0),
        ("lagae", 1.0, 30.0),
    ],
)
def test_mismatched_theory_exceeds_threshold(
    name: str, frequency_scale: float, rotation: float
) -> None:
    """Negative control: the same renders against a wrong theory (frequency x 1.3, or the
    orientation rotated by 30 degrees) score above the threshold. Calibrated minimum over 20
    seeds at 256^2: 0.36 (solid, x 1.3), 0.58 (isotropic), 0.64 (rotations): > 2 x threshold."""
    case = CASES[name]
    wrong = case.spec(0, frequency_scale=frequency_scale, rotation=rotation)
    for seed in FIDELITY_SEEDS:
        report = sp.spectrum_report(wrong, render_case(name, seed), case.pixel)
        assert report.fidelity > sp.FIDELITY_THRESHOLD, (seed, report.fidelity)
        assert not report.matches


# --------------------------------------------------------------------------------------------
# Orientation

ORIENTATION_SEEDS = range(8)
ORIENTATION_SIZE = 512


@functools.cache
def render_direction(angle: float, seed: int) -> np.ndarray:
    """One-direction noise, F = 16 over [0, 1]^2 at 512^2: 1/32 cycle per pixel, well
    oversampled, so the Sobel derivatives of the structure tensor are nearly isotropic."""
    spec = Case(regions=(((16, 16), (angle, angle), 1.0),)).spec(seed)
    xs, ys = pixel_centers((0.0, 0.0, 1.0, 1.0), ORIENTATION_SIZE, ORIENTATION_SIZE)
    return render_slice(noise_params(spec), xs, ys)


def structure_tensor_orientation(images: list[np.ndarray]) -> float:
    """Orientation (degrees, [0, 180), counter-clockwise from +x, y up) of the mean gradient
    structure tensor of images, computed with skimage.

    skimage's "rc" tensor is in (row, column) axes; rows run down, so with x = column and
    y = -row: A_xx = A_cc, A_yy = A_rr, A_xy = -A_rc. The gradients of a wave with wave vector
    along theta point along theta (across the stripes), so the tensor's principal axis is theta.
    """
    total = np.zeros(3)
    inner = np.s_[4:-4, 4:-4]  # clear of the reflected borders
    for image in images:
        a_rr, a_rc, a_cc = structure_tensor(
            image.astype(np.float64), sigma=1.0, mode="reflect", order="rc"
        )
        total += [a_cc[inner].mean(), -a_rc[inner].mean(), a_rr[inner].mean()]
    a_xx, a_xy, a_yy = total
    return (0.5 * math.degrees(math.atan2(2 * a_xy, a_xx - a_yy))) % 180.0


def _angle_error(measured: float, expected: float) -> float:
    return abs((measured - expected + 90.0) % 180.0 - 90.0)


@pytest.mark.slow
@pytest.mark.parametrize("angle", [30.0, 120.0])
def test_dominant_orientation_of_one_direction(angle: float) -> None:
    """Spectral orientation and skimage structure-tensor orientation within 1 degree.

    Measured spread of one 512^2 image's orientation (either estimator, 24 seeds): 0.8 - 0.9
    degree; averaged over 8 seeds the standard error is ~0.3 degree, so 1 degree is > 3 of
    them. The Sobel anisotropy at 1/32 cycle per pixel biases the tensor by < 0.1 degree.
    The analytic (expected Welch) orientation is exact to 0.01 degree.
    """
    images = [render_direction(angle, seed) for seed in ORIENTATION_SEEDS]
    pixel = 1.0 / ORIENTATION_SIZE
    spectra = [sp.measured_spectrum(image, pixel) for image in images]
    fx, fy = spectra[0][0], spectra[0][1]
    average = np.mean([spectrum for _, _, spectrum in spectra], axis=0)
    spectral = sp.dominant_orientation(fx, fy, average)
    assert _angle_error(spectral, angle) < 1.0, spectral
    tensor = structure_tensor_orientation(images)
    assert _angle_error(tensor, angle) < 1.0, tensor
    spec = Case(regions=(((16, 16), (angle, angle), 1.0),)).spec()
    _, _, expected = sp.expected_welch_spectrum(spec, average.shape, pixel)
    assert _angle_error(sp.dominant_orientation(fx, fy, expected), angle) < 0.01
    # the mirrored orientation (rows read as y up) would be 180 - angle: 150 or 60
    assert _angle_error(spectral, 180.0 - angle) > 30.0


# --------------------------------------------------------------------------------------------
# Mean radial frequency


@pytest.mark.parametrize("name", ["isotropic", "direction", "mixture", "solid"])
def test_mean_radial_frequency_matches_analytic(name: str) -> None:
    """Power-weighted mean |f| of the Welch spectrum (averaged over 4 seeds at 256^2) within
    2 % of the analytic spectrum's (unaliased, on a fine grid covering its support), and within
    1 % of the expected Welch spectrum's.

    Measured spread of one image's value over 8 seeds: 0.13 - 0.32 %, so the 4-seed average is
    good to ~0.15 %. Leakage and aliasing move the Welch value by < 0.15 % from the continuous
    one; the kernel truncation, which the theory leaves out, by up to ~0.4 % (solid slice).
    Measured: 0.06 - 0.52 % from the analytic value.
    """
    case = CASES[name]
    spec = case.spec()
    spectra = [sp.measured_spectrum(render_case(name, seed), case.pixel) for seed in range(4)]
    fx, fy = spectra[0][0], spectra[0][1]
    average = np.mean([spectrum for _, _, spectrum in spectra], axis=0)
    measured = sp.mean_radial_frequency(fx, fy, average)
    fine = np.linspace(-60, 60, 241)
    analytic = sp.mean_radial_frequency(
        fine, fine, sp.analytic_spectrum(spec, fine, fine, alias=False)
    )
    assert measured == pytest.approx(analytic, rel=0.02)
    _, _, expected = sp.expected_welch_spectrum(spec, average.shape, case.pixel)
    assert measured == pytest.approx(sp.mean_radial_frequency(fx, fy, expected), rel=0.01)


# --------------------------------------------------------------------------------------------
# Calibration of FIDELITY_THRESHOLD (not a test)


def calibrate(seeds: int = 20, sizes: tuple[int, ...] = (256, 512)) -> None:
    """Print fidelity score ranges of correct and mismatched theories over seeds."""
    mismatches = {
        "correct": {},
        "F x 1.3": {"frequency_scale": 1.3},
        "F x 1.1": {"frequency_scale": 1.1},
        "rotated 30": {"rotation": 30.0},
        "rotated 10": {"rotation": 10.0},
        "a x 2": {"bandwidth_scale": 2.0},
        "a x 1.3": {"bandwidth_scale": 1.3},
    }
    for size in sizes:
        for name, case in CASES.items():
            scores: dict[str, list[float]] = {key: [] for key in mismatches}
            for seed in range(seeds):
                image = render_case(name, seed, size)
                _, _, measured = sp.measured_spectrum(image, case.pixel)
                for key, change in mismatches.items():
                    theory = case.spec(seed, **change)
                    _, _, expected = sp.expected_welch_spectrum(theory, measured.shape, case.pixel)
                    scores[key].append(sp.fidelity(measured, expected))
                render_case.cache_clear()
            summary = ", ".join(
                f"{key} {min(v):.3f}-{max(v):.3f} (mean {np.mean(v):.3f})"
                for key, v in scores.items()
            )
            print(f"{size} {name}: {summary}", flush=True)


if __name__ == "__main__":
    calibrate(int(sys.argv[1]) if len(sys.argv) > 1 else 20)
