"""Variation across the plane (version 4): rotation, frequency-scale and mask fields.

Contract, "Variation across the plane". The CPU reference is checked here; the GPU's parity is
in ``tests/gpu/test_gpu_variation.py``.
"""

from __future__ import annotations

import copy
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio
import pytest
from skimage.feature import structure_tensor
from typer.testing import CliRunner

import designer
from designer import spectrum as sp
from designer.cli import app
from designer.fields import local_design, sample_bilinear
from designer.params import noise_params, pixel_centers
from designer.reference import evaluate_points, render_slice
from designer.spec import NoiseSpec, SpecError, load_spec, parse_spec

BASE: dict[str, Any] = {
    "format": "gabor-noise-spec",
    "version": 4,
    "name": "variation",
    "seed": 5,
    "kernel": {"bandwidth": 8.0, "impulses_per_kernel": 32},
    "regions": [
        {"frequency": [12, 12], "orientation": [0, 0]},
        {"frequency": [5, 8], "orientation": [0, 360], "weight": 0.5},
    ],
    "view": {"window": [0, 0, 3, 2]},
}


def make(**changes: Any) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    for key, value in changes.items():
        data[key] = value
    return data


def write_map(path: Path, pixels: np.ndarray, pixel_type: Any) -> None:
    """Write ``pixels`` (H, W) or (H, W, C) with OpenImageIO as ``pixel_type``."""
    array = pixels if pixels.ndim == 3 else pixels[:, :, None]
    height, width, channels = array.shape
    path.parent.mkdir(parents=True, exist_ok=True)
    out = oiio.ImageOutput.create(str(path))
    assert out is not None
    assert out.open(str(path), oiio.ImageSpec(width, height, channels, pixel_type))
    assert out.write_image(np.ascontiguousarray(array))
    out.close()


# ---- version 3 output where nothing varies -----------------------------------------------------


def identity_fields() -> dict[str, Any]:
    data = make(variation={"rotation": {"constant": 0}, "frequency_scale": {"constant": 1}})
    for region in data["regions"]:
        region["mask"] = {"constant": 1}
    return data


@pytest.mark.parametrize("periodic", [False, True])
def test_identity_constant_fields_render_as_before_bit_for_bit(periodic: bool) -> None:
    plain, varied = make(), identity_fields()
    for data in (plain, varied):
        data["view"]["periodic"] = periodic
    before, after = parse_spec(plain), parse_spec(varied)
    assert noise_params(after).variation is None
    for antialias in (False, True):
        a = designer.render(before, 96, 64, backend="cpu", antialias=antialias)
        b = designer.render(after, 96, 64, backend="cpu", antialias=antialias)
        assert np.array_equal(a, b)
    points = np.random.default_rng(1).uniform(-5, 5, (300, 2))
    assert np.array_equal(designer.evaluate(before, points), designer.evaluate(after, points))
    channels = ("value", "phase", "intensity")
    phasor = {"mode": "phasor", "profile": "triangle"}
    p0, p1 = (parse_spec({**d, "output": phasor}) for d in (plain, varied))
    assert np.array_equal(
        designer.render(p0, 64, 48, backend="cpu", channels=channels),
        designer.render(p1, 64, 48, backend="cpu", channels=channels),
    )


def test_constant_fields_render_their_frozen_design_bit_for_bit() -> None:
    data = make(variation={"rotation": {"constant": 30}, "frequency_scale": {"constant": 1.5}})
    data["regions"][1]["mask"] = {"constant": 0.25}
    spec = parse_spec(data)
    frozen = local_design(spec, (0.0, 0.0))
    assert frozen is not None and frozen.variation is None
    assert frozen.regions[0].orientation == (30.0, 30.0)
    assert frozen.regions[0].frequency == (18.0, 18.0)
    assert frozen.regions[1].weight == 0.125
    a = designer.render(spec, 80, 60, backend="cpu")
    b = designer.render(frozen, 80, 60, backend="cpu")
    assert np.array_equal(a, b)


def test_without_variation_nothing_is_dumped_and_the_file_round_trips(tmp_path: Path) -> None:
    spec = parse_spec(make())
    assert "variation" not in designer.spec.spec_to_dict(spec)
    assert "mask" not in designer.spec.spec_to_dict(spec)["regions"][0]
    varied = parse_spec(identity_fields())
    path = tmp_path / "v.json"
    designer.save_spec(varied, path)
    assert load_spec(path) == varied


# ---- the reference: points, splats, filtered -----------------------------------------------------


def varied_spec() -> NoiseSpec:
    data = make(
        variation={
            "rotation": {"linear": {"from": [0, 0], "to": [3, 0], "values": [0, 80]}},
            "frequency_scale": {"radial": {"center": [1.5, 1], "radius": 1.5, "values": [1, 2]}},
        }
    )
    data["regions"][0]["mask"] = {"linear": {"from": [0, 0], "to": [0, 2], "values": [1, 0]}}
    return parse_spec(data)


def test_points_and_splats_agree_with_variation() -> None:
    params = noise_params(varied_spec())
    assert params.variation is not None
    xs, ys = pixel_centers((0, 0, 3, 2), 72, 48)
    image = render_slice(params, xs, ys)
    grid_x, grid_y = np.meshgrid(xs, ys)
    points = evaluate_points(params, np.stack([grid_x.ravel(), grid_y.ravel()], axis=1))
    np.testing.assert_allclose(image.ravel(), points, atol=1e-5)
    complex_image = render_slice(params, xs, ys, channels=("value", "intensity"))
    np.testing.assert_allclose(complex_image[:, :, 0], image, atol=1e-5)


def test_antialiased_variation_matches_the_general_filter() -> None:
    spec = varied_spec()
    params = noise_params(spec)
    width, height = 60, 40
    grid = designer.params.SampleGrid.of(spec, width, height, antialias=True, params=params)
    assert grid.pixel_filter is not None
    image = render_slice(params, grid.x_centers, grid.y_centers, antialias=grid.pixel_filter)
    grid_x, grid_y = np.meshgrid(grid.x_centers, grid.y_centers)
    h = (3 / width, 2 / height)
    covariance = np.diag([(h[0] / 2) ** 2, (h[1] / 2) ** 2])
    points = np.stack([grid_x.ravel(), grid_y.ravel()], axis=1)
    filtered = designer.reference.evaluate_filtered(params, points, covariance)
    np.testing.assert_allclose(image.ravel(), filtered, atol=2e-3)


def test_a_point_alone_is_the_same_in_any_batch() -> None:
    params = noise_params(varied_spec())
    points = np.random.default_rng(2).uniform(0, 3, (200, 2))
    whole = evaluate_points(params, points)
    alone = np.concatenate([evaluate_points(params, points[i : i + 1]) for i in range(0, 200, 37)])
    np.testing.assert_array_equal(whole[::37], alone)


def test_masks_of_zero_everywhere_give_zero() -> None:
    data = make()
    for region in data["regions"]:
        region["mask"] = {"linear": {"from": [5, 0], "to": [6, 0], "values": [0, 1]}}
    image = designer.render(parse_spec(data), 40, 30, backend="cpu")
    assert np.all(image == 0.0)


# ---- orientation follows a vortex ------------------------------------------------------------


def orientation_error_degrees(image: np.ndarray, window: tuple[float, ...], center: Any) -> Any:
    """Per-pixel |measured - expected| gradient orientation (mod 180), degrees, and radius."""
    a_rr, a_rc, a_cc = structure_tensor(image.astype(np.float64), sigma=4.0, order="rc")
    # gradient orientation in (x right, y up): rows run down, so the row axis is -y
    measured = 0.5 * np.arctan2(-2.0 * a_rc, a_cc - a_rr)
    height, width = image.shape
    xs, ys = pixel_centers(window, width, height)  # type: ignore[arg-type]
    grid_x, grid_y = np.meshgrid(xs, ys)
    expected = np.arctan2(grid_y - center[1], grid_x - center[0])
    difference = np.degrees(measured - expected)
    error = np.abs((difference + 90.0) % 180.0 - 90.0)
    radius = np.hypot(grid_x - center[0], grid_y - center[1])
    return error, radius


def vortex_spec() -> NoiseSpec:
    return parse_spec(
        make(
            kernel={"bandwidth": 3.0, "impulses_per_kernel": 32},
            regions=[{"frequency": [6, 6], "orientation": [0, 0]}],
            variation={"rotation": {"vortex": {"center": [0, 0]}}},
            view={"window": [-2, -2, 2, 2]},
        )
    )


def test_structure_tensor_reads_the_orientation_of_plain_stripes() -> None:
    spec = parse_spec(
        make(
            kernel={"bandwidth": 3.0, "impulses_per_kernel": 32},
            regions=[{"frequency": [6, 6], "orientation": [30, 30]}],
        )
    )
    window = (-2.0, -2.0, 2.0, 2.0)
    image = designer.render(spec, 256, 256, window=window, backend="cpu")
    a_rr, a_rc, a_cc = structure_tensor(image.astype(np.float64), sigma=4.0, order="rc")
    measured = np.degrees(0.5 * np.arctan2(-2.0 * a_rc, a_cc - a_rr))
    assert abs(float(np.median(measured)) - 30.0) < 3.0


def test_vortex_rotation_turns_the_stripes_around_the_centre() -> None:
    window = (-2.0, -2.0, 2.0, 2.0)
    image = designer.render(vortex_spec(), 256, 256, window=window, backend="cpu")
    error, radius = orientation_error_degrees(image, window, (0.0, 0.0))
    outside = (radius > 0.5) & (radius < 1.9)
    assert float(np.median(error[outside])) <= 5.0
    plain = designer.render(
        parse_spec(
            make(
                kernel=vortex_spec().kernel.model_dump(),
                regions=[{"frequency": [6, 6], "orientation": [0, 0]}],
            )
        ),
        256,
        256,
        window=window,
        backend="cpu",
    )
    plain_error, _ = orientation_error_degrees(plain, window, (0.0, 0.0))
    assert float(np.median(plain_error[outside])) > 20.0  # the check can fail


# ---- a linear mask between two regions ----------------------------------------------------------

MASK_WINDOW = (0.0, 0.0, 16.0, 8.0 / 3.0)
MASK_SIZE = (1536, 256)  # dx = 1/96 noise units


def mask_spec(seed: int) -> NoiseSpec:
    """Region A (F 12, 0 deg) left of x = 6, region B (F 20, 60 deg) right of x = 10."""
    ramp = {"from": [6, 0], "to": [10, 0]}
    return parse_spec(
        make(
            seed=seed,
            kernel={"bandwidth": 6.0, "impulses_per_kernel": 32},
            regions=[
                {
                    "frequency": [12, 12],
                    "orientation": [0, 0],
                    "mask": {"linear": {**ramp, "values": [1, 0]}},
                },
                {
                    "frequency": [20, 20],
                    "orientation": [60, 60],
                    "mask": {"linear": {**ramp, "values": [0, 1]}},
                },
            ],
            view={"window": list(MASK_WINDOW)},
        )
    )


def test_linear_mask_local_spectra_and_variance() -> None:
    """Windowed spectra near each end (256 x 256 pixels = 2.67 x 2.67 units, fully inside the
    constant ends, 64-pixel Welch segments) match the frozen design's theory
    (fidelity < FIDELITY_THRESHOLD = 0.15) and not the other end's; the variance of the two
    end zones and of the ramp's centre is 1 within 5 % over 4 seeds."""
    width, height = MASK_SIZE
    spacing = (
        (MASK_WINDOW[2] - MASK_WINDOW[0]) / width,
        (MASK_WINDOW[3] - MASK_WINDOW[1]) / height,
    )
    xs, _ = pixel_centers(MASK_WINDOW, width, height)  # type: ignore[arg-type]
    zones = {"left": xs < 5.5, "middle": (xs > 7.5) & (xs < 8.5), "right": xs > 10.5}
    sums = dict.fromkeys(zones, 0.0)
    counts = dict.fromkeys(zones, 0)
    for seed in range(4):
        spec = mask_spec(seed)
        image = designer.render(spec, width, height, backend="cpu")
        for name, columns in zones.items():
            sums[name] += float(np.sum(image[:, columns].astype(np.float64) ** 2))
            counts[name] += int(image[:, columns].size)
        if seed == 0:
            left = local_design(spec, (1.3, 1.3))
            right = local_design(spec, (14.7, 1.3))
            assert left is not None and right is not None
            crops = {"left": image[:, :256], "right": image[:, -256:]}
            own = {"left": left, "right": right}
            other = {"left": right, "right": left}
            for name, crop in crops.items():
                assert sp.spectrum_report(own[name], crop, spacing).fidelity < sp.FIDELITY_THRESHOLD
                assert sp.spectrum_report(other[name], crop, spacing).fidelity > 0.3
    for name in zones:
        variance = sums[name] / counts[name]
        assert abs(variance - 1.0) < 0.05, (name, variance)


# ---- image fields ------------------------------------------------------------------------------


def test_bilinear_sampling_between_pixel_centres() -> None:
    pixels = np.array([[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]])  # row 0 at the top (y up)
    window = (0.0, 0.0, 3.0, 2.0)  # pixel centres at x = 0.5, 1.5, 2.5 and y = 1.5, 0.5
    points = [(0.5, 1.5), (1.0, 1.5), (1.5, 1.0), (2.5, 0.5), (0.0, 2.0), (3.0, 0.0)]
    clamp = sample_bilinear(pixels, window, "clamp", points)
    np.testing.assert_allclose(clamp, [0.0, 0.5, 2.5, 5.0, 0.0, 5.0])
    repeat = sample_bilinear(pixels, window, "repeat", points)
    np.testing.assert_allclose(repeat[:4], clamp[:4])
    # beyond the edges "repeat" blends the opposite edge: x = 0 is halfway from 2 to 0 (top row)
    # and y = 2 halfway between the rows
    np.testing.assert_allclose(repeat[4], 0.25 * (0 + 2 + 3 + 5))
    shifted = sample_bilinear(pixels, window, "repeat", [(x + 3.0, y - 4.0) for x, y in points])
    np.testing.assert_allclose(shifted, repeat)


@pytest.mark.parametrize(
    ("pixel_type", "scale"), [(oiio.UINT8, 255), (oiio.UINT16, 65535), (oiio.FLOAT, None)]
)
def test_image_fields_in_a_subfolder(tmp_path: Path, pixel_type: Any, scale: Any) -> None:
    """8/16-bit maps map [0, 1] to range; float maps are taken as they are."""
    values = np.array([[0.5, 1.0], [1.5, 2.0]])  # frequency scales
    stored = values if scale is None else np.round((values - 0.5) / 1.5 * scale)
    dtype = {oiio.UINT8: np.uint8, oiio.UINT16: np.uint16, oiio.FLOAT: np.float32}[pixel_type]
    write_map(tmp_path / "maps" / "scale.tif", stored.astype(dtype), pixel_type)
    data = make(
        variation={
            "frequency_scale": {
                "image": "maps/scale.tif",
                "range": [0.5, 2.0],
                "window": [0, 0, 2, 2],
            }
        }
    )
    (tmp_path / "spec.json").write_text(json.dumps(data))
    spec = load_spec(tmp_path / "spec.json")
    assert spec.source == os.fspath(tmp_path / "spec.json")
    frozen = local_design(spec, (0.5, 1.5))  # the top-left pixel's centre
    assert frozen is not None
    assert frozen.regions[0].frequency[0] == pytest.approx(6.0, rel=1e-6)
    frozen = local_design(spec, (1.0, 1.0))  # the middle: mean of the four
    assert frozen is not None
    assert frozen.regions[0].frequency[0] == pytest.approx(12 * 1.25, rel=1e-6)
    image = designer.render(spec, 48, 32, backend="cpu")
    assert np.all(np.isfinite(image)) and 0.7 < float(image.std()) < 1.3
    moved = designer.spec.replace(spec, name="moved")  # keeps the spec file's folder
    assert moved.source == spec.source


def test_rotation_image_blends_through_zero(tmp_path: Path) -> None:
    write_map(tmp_path / "rot.exr", np.array([[179.0, 1.0]], dtype=np.float32), oiio.FLOAT)
    data = make(
        variation={"rotation": {"image": str(tmp_path / "rot.exr"), "window": [0, 0, 2, 1]}}
    )
    spec = parse_spec(data)  # float maps are taken as they are: 179 and 1 degrees
    frozen = local_design(spec, (1.0, 0.5))
    assert frozen is not None
    assert abs(frozen.regions[0].orientation[0]) < 1e-4  # ... is 0, not 90


def test_linear_rotation_turns_the_shorter_way() -> None:
    data = make(
        variation={"rotation": {"linear": {"from": [0, 0], "to": [1, 0], "values": [170, 10]}}}
    )
    spec = parse_spec(data)
    middle = local_design(spec, (0.5, 0.0))
    assert middle is not None
    assert middle.regions[0].orientation[0] == pytest.approx(180.0)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"variation": {"frequency_scale": {"constant": 0}}},
            "variation.frequency_scale.constant: 0 is out of range; allowed: > 0",
        ),
        (
            {"variation": {"frequency_scale": {"constant": float("nan")}}},
            "variation.frequency_scale.constant: nan is not allowed; expected a finite number",
        ),
        (
            {"variation": {"frequency_scale": {"vortex": {"center": [0, 0]}}}},
            "variation.frequency_scale: vortex is a rotation field",
        ),
        (
            {"regions": [{"frequency": [4, 4], "mask": {"constant": 1.5}}]},
            "regions[0].mask.constant: 1.5 is out of range; allowed: 0 to 1",
        ),
        (
            {"regions": [{"frequency": [4, 4], "mask": {"image": "m.png", "range": [0, 2]}}]},
            "regions[0].mask.range: hi 2 is out of range; allowed: 0 to 1",
        ),
        (
            {
                "view": {"periodic": True},
                "variation": {
                    "rotation": {"radial": {"center": [0, 0], "radius": 1, "values": [0, 1]}}
                },
            },
            "variation.rotation: a radial field is not periodic",
        ),
        (
            {
                "view": {"window": [0, 0, 2, 2], "periodic": True},
                "variation": {
                    "rotation": {"image": "r.png", "wrap": "repeat", "window": [0, 0, 1, 1]}
                },
            },
            "variation.rotation: a image field is not periodic",
        ),
        (
            {"dimension": "solid", "variation": {"rotation": {"constant": 1}}},
            "variation.rotation: solid specs take no variation or masks",
        ),
        (
            {"variation": {"rotation": {"constant": 1, "linear": {}}}},
            "variation.rotation: has constant and linear",
        ),
    ],
)
def test_bad_fields_are_one_line_naming_the_field(change: dict[str, Any], message: str) -> None:
    with pytest.raises(SpecError) as caught:
        parse_spec(make(**change))
    text = str(caught.value)
    assert "\n" not in text
    assert message in text, text


def test_periodic_spec_takes_a_repeating_image_of_its_period(tmp_path: Path) -> None:
    write_map(tmp_path / "r.png", np.array([[0, 128], [255, 64]], dtype=np.uint8), oiio.UINT8)
    data = make(
        view={"window": [0, 0, 2, 2], "periodic": True},
        variation={"rotation": {"image": "r.png", "wrap": "repeat", "range": [0, 180]}},
    )
    (tmp_path / "p.json").write_text(json.dumps(data))
    spec = load_spec(tmp_path / "p.json")
    points = np.random.default_rng(3).uniform(0, 2, (64, 2))
    here = designer.evaluate(spec, points)
    there = designer.evaluate(spec, points + np.array([2.0, -4.0]))
    np.testing.assert_allclose(here, there, atol=1e-5)


def map_problem_cases(tmp_path: Path) -> dict[str, tuple[dict[str, Any], str]]:
    write_map(tmp_path / "nan.exr", np.array([[np.nan, 1.0]], dtype=np.float32), oiio.FLOAT)
    write_map(tmp_path / "zero.exr", np.array([[0.0, 1.0]], dtype=np.float32), oiio.FLOAT)
    write_map(tmp_path / "big.exr", np.array([[0.5, 1.5]], dtype=np.float32), oiio.FLOAT)
    write_map(tmp_path / "grey.png", np.array([[0, 255]], dtype=np.uint8), oiio.UINT8)
    mask = {"frequency": [4, 4]}
    return {
        "missing": (
            {"variation": {"rotation": {"image": "maps/none.png"}}},
            "variation.rotation.image: cannot read",
        ),
        "nan": (
            {"variation": {"rotation": {"image": "nan.exr"}}},
            "variation.rotation.image: ",
        ),
        "scale": (
            {"variation": {"frequency_scale": {"image": "zero.exr"}}},
            "variation.frequency_scale.image: ",
        ),
        "mask": (
            {"regions": [{**mask, "mask": {"image": "big.exr"}}]},
            "regions[0].mask.image: ",
        ),
        "channel": (
            {"variation": {"rotation": {"image": "grey.png", "channel": 2}}},
            "variation.rotation.channel: ",
        ),
    }


@pytest.mark.parametrize("case", ["missing", "nan", "scale", "mask", "channel"])
def test_bad_maps_are_one_line_errors_and_cli_exit_2_writing_nothing(
    tmp_path: Path, case: str
) -> None:
    change, field = map_problem_cases(tmp_path)[case]
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(make(**change)))
    spec = load_spec(path)  # the spec itself is valid: maps are read when rendering
    with pytest.raises(SpecError) as caught:
        designer.render(spec, 16, 16, backend="cpu")
    text = str(caught.value)
    assert "\n" not in text and field in text, text
    assert text.startswith(os.fspath(path)), text
    if case == "nan":
        assert "NaN" in text
    output = tmp_path / "out.png"
    result = CliRunner().invoke(
        app, ["render", os.fspath(path), "-o", os.fspath(output), "--backend", "cpu"]
    )
    assert result.exit_code == 2, result.output
    assert field in result.output
    assert not output.exists()
    assert not [name for name in os.listdir(tmp_path) if name.startswith("out")]


def test_local_design_of_a_spec_without_variation_is_itself() -> None:
    spec = parse_spec(make())
    assert local_design(spec, (1.0, 2.0)) is spec
    assert math.isfinite(noise_params(spec).sigma)


# ---- command line: render and bake with maps beside the spec ----------------------------------


def spec_with_map(tmp_path: Path, periodic: bool) -> Path:
    folder = tmp_path / "design"
    write_map(folder / "maps" / "rot.png", np.array([[0, 64], [128, 255]], np.uint8), oiio.UINT8)
    data = make(
        view={"window": [0, 0, 2, 2], "periodic": periodic},
        variation={"rotation": {"image": "maps/rot.png", "range": [0, 180], "wrap": "repeat"}},
    )
    path = folder / "spec.json"
    path.write_text(json.dumps(data))
    return path


def test_cli_render_reads_maps_beside_the_spec_from_another_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = spec_with_map(tmp_path, periodic=False)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    result = CliRunner().invoke(
        app, ["render", os.fspath(path), "-o", "out.exr", "--size", "32x32", "--backend", "cpu"]
    )
    assert result.exit_code == 0, result.output
    written, _ = designer.imageio.read_image(elsewhere / "out.exr")
    expected = designer.render(load_spec(path), 32, 32, backend="cpu")
    np.testing.assert_array_equal(written[:, :, 0], expected)


def test_bake_writes_an_effective_spec_whose_maps_resolve(tmp_path: Path) -> None:
    path = spec_with_map(tmp_path, periodic=True)
    out = tmp_path / "baked"
    result = CliRunner().invoke(
        app, ["bake", os.fspath(path), "-o", os.fspath(out), "--size", "32", "--backend", "cpu"]
    )
    assert result.exit_code == 0, result.output
    (effective_file,) = out.glob("*.json")
    effective = load_spec(effective_file)
    assert effective.variation is not None and effective.variation.rotation is not None
    assert effective.variation.rotation.image == "../design/maps/rot.png"
    original = load_spec(path)
    np.testing.assert_array_equal(
        designer.render(effective, 24, 24, backend="cpu"),
        designer.render(original, 24, 24, backend="cpu"),
    )


def test_material_preview_maps_a_varied_spec_frozen_at_the_view_centre() -> None:
    from designer.material.preview import mapping_spec

    spec = varied_spec()
    surface = mapping_spec(spec, "surface")
    assert surface.dimension == "surface" and not surface.has_variation
    frozen = local_design(spec, (1.5, 1.0))
    assert frozen is not None
    assert surface.regions[0].orientation == frozen.regions[0].orientation
    assert mapping_spec(spec, "uv") is spec


def test_gallery_renders_a_preset_with_maps_and_its_copy_still_reads_them(tmp_path: Path) -> None:
    presets = tmp_path / "presets"
    write_map(presets / "maps" / "rot.png", np.array([[0, 64], [128, 255]], np.uint8), oiio.UINT8)
    data = make(name="varied", variation={"rotation": {"image": "maps/rot.png", "range": [0, 180]}})
    (presets / "varied.json").write_text(json.dumps(data))
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app,
        ["gallery", os.fspath(presets), "-o", os.fspath(out), "--size", "48", "--backend", "cpu"],
    )
    assert result.exit_code == 0, result.output
    (copy_file,) = out.glob("*/varied.json")
    copied = load_spec(copy_file)
    original = load_spec(presets / "varied.json")
    np.testing.assert_array_equal(
        designer.render(copied, 24, 16, backend="cpu"),
        designer.render(original, 24, 16, backend="cpu"),
    )


def test_gallery_copies_the_maps_so_its_folder_is_whole(tmp_path: Path) -> None:
    """The gallery copies a preset's maps into ``NAME/maps/`` and its copy of the spec reads
    them: the gallery moved elsewhere still renders; the page shows the maps."""
    presets = tmp_path / "presets"
    write_map(presets / "maps" / "rot.png", np.array([[0, 64], [128, 255]], np.uint8), oiio.UINT8)
    data = make(
        name="varied",
        variation={"rotation": {"image": "maps/rot.png", "range": [0, 180]}},
        regions=[
            {"frequency": [12, 12], "orientation": [0, 0]},
            {"frequency": [20, 20], "orientation": [60, 60], "mask": {"image": "maps/rot.png"}},
        ],
    )
    (presets / "varied.json").write_text(json.dumps(data))
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app,
        ["gallery", os.fspath(presets), "-o", os.fspath(out), "--size", "48", "--backend", "cpu"],
    )
    assert result.exit_code == 0, result.output
    copy_data = json.loads((out / "varied" / "varied.json").read_text())
    assert copy_data["variation"]["rotation"]["image"] == "maps/rotation.png"
    assert copy_data["regions"][1]["mask"]["image"] == "maps/mask1.png"
    for name in ("rotation.png", "mask1.png"):
        copied = (out / "varied" / "maps" / name).read_bytes()
        assert copied == (presets / "maps" / "rot.png").read_bytes()
    index = (out / "index.html").read_text(encoding="utf-8")
    assert 'src="varied/maps/rotation.png"' in index and "varied/maps/mask1.png" in index
    moved = tmp_path / "moved"
    os.rename(out, moved)
    os.rename(presets, tmp_path / "gone")  # the originals are not needed any more
    np.testing.assert_array_equal(
        designer.render(load_spec(moved / "varied" / "varied.json"), 24, 16, backend="cpu"),
        designer.render(load_spec(tmp_path / "gone" / "varied.json"), 24, 16, backend="cpu"),
    )


def test_validate_reads_the_maps(tmp_path: Path) -> None:
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(make(variation={"rotation": {"image": "maps/none.png"}})))
    result = CliRunner().invoke(app, ["validate", os.fspath(path)])
    assert result.exit_code == 2
    assert "variation.rotation.image: cannot read" in result.output
    write_map(tmp_path / "maps" / "none.png", np.zeros((2, 2), np.uint8), oiio.UINT8)
    result = CliRunner().invoke(app, ["validate", os.fspath(path)])
    assert result.exit_code == 0, result.output


def test_save_spec_elsewhere_keeps_the_maps_reachable(tmp_path: Path) -> None:
    path = spec_with_map(tmp_path, periodic=False)
    spec = load_spec(path)
    elsewhere = tmp_path / "other" / "deeper" / "copy.json"
    elsewhere.parent.mkdir(parents=True)
    designer.save_spec(spec, elsewhere)
    copy_spec = load_spec(elsewhere)
    assert copy_spec.variation is not None and copy_spec.variation.rotation is not None
    assert copy_spec.variation.rotation.image == "../../design/maps/rot.png"
    np.testing.assert_array_equal(
        designer.render(copy_spec, 20, 20, backend="cpu"),
        designer.render(spec, 20, 20, backend="cpu"),
    )
    designer.save_spec(spec, path)  # saved in place: the path is unchanged
    assert load_spec(path).variation == spec.variation
