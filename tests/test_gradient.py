"""The analytic gradient of the noise (contract: Displacement): ``evaluate(..., gradient=True)``.

Checked against central differences of the value itself, on the numpy reference, for 2D,
solid and surface noise, anisotropic and isotropic designs, periodic noise, variation, the
anti-aliasing filter and the phasor profiles. The kernels are cut at ``t = 1e-6`` here so a
difference stencil does not straddle a truncation edge (at the default ``t = 0.05`` about one
point in three sees a cut within 2e-3 of it, whose step no derivative has).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray
from spec_helpers import make_spec

import designer
from designer.params import noise_params
from designer.reference import evaluate_filtered
from designer.spec import NoiseSpec, parse_spec, replace

STEP = 1e-3  # noise units (a fourth-order stencil: its error is ~1e-6 of the gradient here)
TOLERANCE = 1e-3  # relative to the gradient's norm at the point (see _assert_gradient_matches)
ANISOTROPIC = [((10, 14), (20, 40), 1.0)]
ISOTROPIC = [((6, 9), (0, 360), 1.0), ((14, 16), (0, 360), 0.4)]
SOLID = [((8, 12), (0, 360), 1.0, (-30, 60))]


def _points(count: int, dims: int, seed: int = 3) -> NDArray[np.float64]:
    return np.random.default_rng(seed).uniform(-1.5, 1.5, size=(count, dims))


def _central_differences(
    value: Any, points: NDArray[np.float64], size: float = STEP
) -> NDArray[np.float64]:
    """Fourth-order central differences ``(-v(p+2h) + 8 v(p+h) - 8 v(p-h) + v(p-2h)) / 12h``
    along each axis, shape (N, D): large enough a step that the values' float32 rounding
    stays ~1e-5 of the gradient, small enough that the stencil's own error does too."""
    columns = []
    for axis in range(points.shape[1]):
        step = np.zeros(points.shape[1])
        step[axis] = size

        def at(k: int, step: NDArray[np.float64] = step) -> NDArray[np.float64]:
            return np.asarray(value(points + k * step), dtype=np.float64)

        columns.append((-at(2) + 8.0 * at(1) - 8.0 * at(-1) + at(-2)) / (12.0 * size))
    return np.stack(columns, axis=1)


def _assert_gradient_matches(
    analytic: NDArray[np.float32], numeric: NDArray[np.float64], keep: Any = None
) -> None:
    error = np.linalg.norm(analytic.astype(np.float64) - numeric, axis=1)
    scale = np.linalg.norm(numeric, axis=1)
    keep = np.ones(len(error), dtype=bool) if keep is None else keep
    # relative to the local gradient, floored at a tenth of its rms over the points: near a
    # critical point of n the float32 values leave ~1e-3 absolute in the differences
    floor = 0.1 * float(np.sqrt(np.mean(scale[keep] ** 2)))
    relative = error[keep] / np.maximum(scale[keep], floor)
    assert keep.sum() > 0.5 * len(keep)
    assert float(relative.max()) < TOLERANCE, f"max relative error {relative.max():.2e}"


@pytest.mark.parametrize(
    ("regions", "dimension"),
    [(ANISOTROPIC, "2d"), (ISOTROPIC, "2d"), (SOLID, "solid"), (SOLID, "surface")],
)
def test_gradient_matches_central_differences(regions: Any, dimension: str) -> None:
    spec = make_spec(regions, dimension=dimension, truncation=1e-6, impulses=32, seed=4)
    dims = 2 if dimension == "2d" else 3
    points = _points(400, dims)
    normals = None
    if dimension == "surface":
        normals = np.random.default_rng(9).normal(size=(len(points), 3))
    out = designer.evaluate(spec, points, normals, gradient=True)
    assert out.shape == (len(points), 1 + dims) and out.dtype == np.float32
    np.testing.assert_array_equal(out[:, 0], designer.evaluate(spec, points, normals))
    numeric = _central_differences(lambda p: designer.evaluate(spec, p, normals), points)
    _assert_gradient_matches(out[:, 1:], numeric)


def test_gradient_of_solid_noise_on_its_plane_has_three_components() -> None:
    spec = make_spec(SOLID, dimension="solid", truncation=1e-6, impulses=32, z=0.25)
    flat = _points(50, 2)
    out = designer.evaluate(spec, flat, gradient=True)
    full = designer.evaluate(spec, np.column_stack([flat, np.full(50, 0.25)]), gradient=True)
    assert out.shape == (50, 4)
    np.testing.assert_array_equal(out, full)


def _data(spec: NoiseSpec) -> dict[str, Any]:
    return copy.deepcopy(designer.spec.spec_to_dict(spec))


def test_gradient_of_periodic_noise() -> None:
    data = _data(make_spec(ANISOTROPIC, truncation=1e-6, impulses=32, seed=2))
    data["view"] = {"window": [0, 0, 1, 0.75], "periodic": True}
    spec = parse_spec(data)
    assert noise_params(spec).periodic
    points = _points(300, 2)
    out = designer.evaluate(spec, points, gradient=True)
    numeric = _central_differences(lambda p: designer.evaluate(spec, p), points)
    _assert_gradient_matches(out[:, 1:], numeric)


def test_gradient_under_variation() -> None:
    data: dict[str, Any] = {
        "format": "gabor-noise-spec",
        "version": 4,
        "name": "varied",
        "seed": 5,
        "kernel": {"bandwidth": 8.0, "impulses_per_kernel": 32, "truncation": 1e-6},
        "regions": [
            {"frequency": [12, 12], "orientation": [0, 0]},
            {"frequency": [5, 8], "orientation": [0, 360], "weight": 0.5},
        ],
        "variation": {
            "rotation": {"linear": {"from": [0, 0], "to": [3, 0], "values": [0, 80]}},
            "frequency_scale": {"radial": {"center": [1.5, 1], "radius": 1.5, "values": [1, 2]}},
        },
    }
    data["regions"][0]["mask"] = {"linear": {"from": [0, 0], "to": [0, 2], "values": [1, 0]}}
    spec = parse_spec(data)
    assert noise_params(spec).variation is not None
    points = _points(300, 2)
    out = designer.evaluate(spec, points, gradient=True)
    numeric = _central_differences(lambda p: designer.evaluate(spec, p), points)
    _assert_gradient_matches(out[:, 1:], numeric)


@pytest.mark.parametrize("dimension", ["2d", "solid"])
def test_gradient_of_animated_noise(dimension: str) -> None:
    regions = ANISOTROPIC if dimension == "2d" else SOLID
    still = make_spec(regions, dimension=dimension, truncation=1e-6, impulses=32, seed=8)
    spec = replace(still, animation={"phase_speed": 1.5, "drift": [0.25, -0.5]})
    dims = 2 if dimension == "2d" else 3
    points = _points(300, dims)
    out = designer.evaluate(spec, points, time=0.7, gradient=True)
    assert not np.array_equal(out, designer.evaluate(spec, points, time=0.0, gradient=True))
    np.testing.assert_array_equal(out[:, 0], designer.evaluate(spec, points, time=0.7))
    numeric = _central_differences(lambda p: designer.evaluate(spec, p, time=0.7), points)
    _assert_gradient_matches(out[:, 1:], numeric)


@pytest.mark.parametrize(("regions", "dimension"), [(ANISOTROPIC, "2d"), (SOLID, "surface")])
def test_gradient_of_the_filtered_noise(regions: Any, dimension: str) -> None:
    spec = make_spec(regions, dimension=dimension, truncation=1e-6, impulses=32, seed=7)
    params = noise_params(spec)
    dims = params.dims
    points = _points(200, dims, seed=11)
    rng = np.random.default_rng(12)
    basis = rng.normal(size=(len(points), dims, dims)) * 0.01
    covariance = np.einsum("nij,nkj->nik", basis, basis)  # anisotropic footprints
    normals = rng.normal(size=(len(points), 3)) if params.surface else None
    out = evaluate_filtered(params, points, covariance, normals, gradient=True)
    assert out.shape == (len(points), 1 + dims)
    np.testing.assert_array_equal(out[:, 0], evaluate_filtered(params, points, covariance, normals))
    numeric = _central_differences(
        lambda p: evaluate_filtered(params, p, covariance, normals), points
    )
    _assert_gradient_matches(out[:, 1:], numeric)


@pytest.mark.parametrize("profile", ["sine", "triangle", "sawtooth", "square"])
def test_gradient_of_phasor_profiles(profile: str) -> None:
    spec = replace(
        make_spec(ISOTROPIC, truncation=1e-6, impulses=32, seed=6),
        output={"mode": "phasor", "profile": profile},
    )
    points = _points(400, 2)
    out = designer.evaluate(spec, points, gradient=True)
    np.testing.assert_array_equal(out[:, 0], designer.evaluate(spec, points))
    phase, intensity = designer.evaluate(spec, points, channels=("phase", "intensity")).T
    angle = (phase - 0.5) * 2.0 * np.pi
    # away from where the profile has no derivative: Z = 0, the jumps and kinks
    keep = intensity > 0.2
    if profile == "square":  # piecewise constant: 0 wherever it has a derivative
        np.testing.assert_array_equal(out[:, 1:], 0.0)
        return
    if profile == "sawtooth":
        keep &= np.abs(angle) < np.pi - 0.2
    if profile == "triangle":
        keep &= np.abs(np.abs(angle) - np.pi / 2) > 0.2
    # arg Z turns fast (its gradient ~ |grad Z| / |Z|): a finer step keeps the stencil exact
    numeric = _central_differences(lambda p: designer.evaluate(spec, p), points, 1e-4)
    _assert_gradient_matches(out[:, 1:], numeric, keep)


def test_gradient_refuses_channels() -> None:
    spec = make_spec(ANISOTROPIC)
    with pytest.raises(ValueError, match="gradient"):
        designer.evaluate(spec, _points(3, 2), channels=("value",), gradient=True)
