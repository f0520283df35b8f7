"""Statistics of solid and surface noise with the numpy reference (no GL).

Variance tolerance. Every output is normalised to unit variance analytically, so the
measured second moment ``mean(n^2)`` (the mean is 0 by symmetry of the weights, so no mean
is estimated) must be 1. Samples are taken at points more than two kernel radii apart (they
share no impulse, so they are independent) over several seeds; the standard error of
``mean(n^2)`` is then ``std(n^2) / sqrt(N)`` (~1.1 % for N ~ 20 000 and the measured
kurtosis ~3.4 of this sparse noise). The contract's 5 % tolerance is thus >= 4 standard errors;
each test also asserts that its standard error is below 1.25 %, so the tolerance keeps that
meaning if someone shrinks the sample.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray
from skimage.feature import structure_tensor

from designer.params import noise_params
from designer.reference import evaluate_points
from designer.spec import NoiseSpec, parse_spec, replace

TOLERANCE = 0.05
MAX_STANDARD_ERROR = TOLERANCE / 4


def make_spec(dimension: str, region: dict[str, Any], **kernel: float) -> NoiseSpec:
    return parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 3,
            "name": f"{dimension}-test",
            "dimension": dimension,
            "kernel": {"bandwidth": 8.0, "impulses_per_kernel": 32.0, **kernel},
            "regions": [region],
        }
    )


ISOTROPIC = {"frequency": [10.0, 14.0], "orientation": [0, 360], "elevation": [-90, 90]}
STRIPES = {"frequency": [16.0, 16.0], "orientation": [0.0, 0.0], "elevation": [0.0, 0.0]}
BAND = {"frequency": [8.0, 16.0], "orientation": [20.0, 70.0], "elevation": [-30.0, 45.0]}


def second_moment(values: NDArray[np.float32]) -> tuple[float, float]:
    """``mean(n^2)`` and its standard error (independent samples)."""
    squared = values.astype(np.float64) ** 2
    return float(squared.mean()), float(squared.std() / math.sqrt(len(squared)))


def check_unit_variance(values: NDArray[np.float32]) -> None:
    variance, error = second_moment(values)
    assert error < MAX_STANDARD_ERROR, f"sample too small: standard error {error:.4f}"
    assert abs(variance - 1.0) < TOLERANCE, f"variance {variance:.4f} +- {error:.4f}"
    mean_error = float(values.std() / math.sqrt(len(values)))
    assert abs(float(values.mean())) < 5 * mean_error + 1e-3


def grid_points(spacing: float, count: int) -> NDArray[np.float64]:
    axis = np.arange(count) * spacing
    return np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)


def fibonacci_sphere(count: int) -> NDArray[np.float64]:
    """``count`` nearly evenly spread unit vectors."""
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    azimuth = math.pi * (1.0 + math.sqrt(5.0)) * k
    rho = np.sqrt(1.0 - z * z)
    return np.stack([rho * np.cos(azimuth), rho * np.sin(azimuth), z], axis=1)


def over_seeds(
    spec: NoiseSpec, points: NDArray[np.float64], normals: Any, seeds: range
) -> NDArray[np.float32]:
    return np.concatenate(
        [evaluate_points(noise_params(replace(spec, seed=s)), points, normals) for s in seeds]
    )


def test_solid_variance_is_one() -> None:
    spec = make_spec("solid", ISOTROPIC)
    radius = noise_params(spec).radius
    points = grid_points(2.05 * radius, 10) + 0.37  # 1000 independent points per seed
    check_unit_variance(over_seeds(spec, points, None, range(20)))


@pytest.mark.parametrize("region", [ISOTROPIC, BAND], ids=["isotropic", "band"])
def test_surface_variance_on_a_sphere(region: dict[str, Any]) -> None:
    spec = make_spec("surface", region)
    radius = noise_params(spec).radius
    directions = fibonacci_sphere(800)
    sphere_radius = 20.0 * radius  # nearest neighbours > 2 kernel radii apart: independent
    gaps = np.linalg.norm(directions[:, None] - directions[None], axis=2) * sphere_radius
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() > 2.0 * radius
    points = np.array([0.3, -1.2, 2.5]) + sphere_radius * directions
    check_unit_variance(over_seeds(spec, points, directions, range(25)))


@pytest.mark.parametrize("region", [ISOTROPIC, STRIPES], ids=["isotropic", "stripes"])
def test_surface_variance_on_planes(region: dict[str, Any]) -> None:
    spec = make_spec("surface", region)
    radius = noise_params(spec).radius
    values = []
    # Planes through the origin with normals from +z to nearly +x (the stripes' direction).
    for tilt in (0.0, 40.0, 75.0, 89.0):
        angle = math.radians(tilt)
        normal = np.array([math.sin(angle), 0.0, math.cos(angle)])
        e1 = np.array([math.cos(angle), 0.0, -math.sin(angle)])
        e2 = np.array([0.0, 1.0, 0.0])
        s, t = np.meshgrid(np.arange(32) * 2.05 * radius, np.arange(32) * 2.05 * radius)
        points = s.reshape(-1, 1) * e1 + t.reshape(-1, 1) * e2
        values.append(over_seeds(spec, points, normal, range(5)))
    check_unit_variance(np.concatenate(values))


# --------------------------------------------------------------------------------------------
# The surface pattern follows the surface


def plane_image(
    spec: NoiseSpec, tilt: float, size: int = 128, extent: float = 1.5
) -> NDArray[np.float32]:
    """Noise on the plane through (0.3, 0.2, 0.1) whose normal is +z rotated by ``tilt``
    degrees about +y, sampled in the plane's own frame: columns along
    ``e1 = (cos a, 0, -sin a)`` (the stripes' direction x projected into the plane), rows
    along ``e2 = y``."""
    angle = math.radians(tilt)
    normal = np.array([math.sin(angle), 0.0, math.cos(angle)])
    e1 = np.array([math.cos(angle), 0.0, -math.sin(angle)])
    e2 = np.array([0.0, 1.0, 0.0])
    coordinate = (np.arange(size) + 0.5) * extent / size
    s, t = np.meshgrid(coordinate, coordinate)
    points = np.array([0.3, 0.2, 0.1]) + s.reshape(-1, 1) * e1 + t.reshape(-1, 1) * e2
    normals = normal if spec.dimension == "surface" else None
    return evaluate_points(noise_params(spec), points, normals).reshape(size, size)


def mean_frequency_along_columns(image: NDArray[np.float32], extent: float) -> float:
    """Power-weighted mean |frequency| (cycles per noise unit) of the oscillation along rows."""
    power = (np.abs(np.fft.rfft(image - image.mean(), axis=1)) ** 2).mean(axis=0)
    frequency = np.arange(len(power)) / extent
    return float(np.sum(frequency * power) / np.sum(power))


@pytest.mark.parametrize("tilt", [0.0, 30.0, 60.0, 80.0])
def test_surface_stripes_follow_the_projected_direction(tilt: float) -> None:
    spec = make_spec("surface", STRIPES, bandwidth=4.0)
    extent = 1.5
    image = plane_image(spec, tilt, extent=extent)
    # Structure tensor averaged over the image: the gradient points along e1 (columns).
    a_rr, a_rc, a_cc = (float(a.mean()) for a in structure_tensor(image, sigma=2.0, order="rc"))
    gradient_angle = 0.5 * math.degrees(math.atan2(2.0 * a_rc, a_cc - a_rr))
    assert abs(gradient_angle) < 3.0
    assert a_rr < 0.05 * a_cc  # almost no variation along e2: stripes run along e2
    # The oscillation along e1 keeps the full frequency F = 16 at every tilt, where a planar
    # slice of solid noise has F cos(tilt) (the spectral blobs have width a = 4; one FFT bin
    # is 1 / 1.5 cycles per unit).
    assert mean_frequency_along_columns(image, extent) == pytest.approx(16.0, abs=1.5)


def test_solid_stripes_on_a_tilted_plane_are_stretched() -> None:
    """The contrast that surface noise fixes: solid noise sliced by a plane tilted 60 degrees
    oscillates along e1 at F cos 60 = 8 cycles per unit, not 16."""
    solid = make_spec("solid", STRIPES, bandwidth=4.0)
    image = plane_image(solid, 60.0)
    assert mean_frequency_along_columns(image, 1.5) == pytest.approx(8.0, abs=1.5)
