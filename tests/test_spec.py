"""Tests of the noise spec model, its error messages, I/O, migration hook and JSON Schema."""

from __future__ import annotations

import itertools
import json
import math
import os
import stat
from pathlib import Path
from typing import Any

import pytest
from pydantic import ValidationError

from designer import spec as spec_module
from designer.spec import (
    CURRENT_VERSION,
    DEFAULT_COLORMAP,
    DEFAULT_MATERIAL,
    DEFAULT_OUTPUT,
    MIGRATIONS,
    NAMED_COLORMAPS,
    OUTPUT_MODES,
    PHASOR_PROFILES,
    SCHEMA_PATH,
    Colormap,
    Kernel,
    Material,
    NoiseSpec,
    Output,
    Region,
    SpecError,
    document,
    dumps_spec,
    json_schema,
    load_spec,
    migrate,
    parse_spec,
    replace,
    save_spec,
    schema,
    spec_to_dict,
)

DATA = Path(__file__).parent / "data"
GOOD = DATA / "good_spec.json"
BAD = DATA / "bad_specs"

CONTRACT_KEYS = [
    "format",
    "version",
    "name",
    "description",
    "seed",
    "dimension",
    "kernel",
    "regions",
    "colormap",
    "view",
    "material",
    "output",
    "animation",
]


def minimal(**changes: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "format": "gabor-noise-spec",
        "version": CURRENT_VERSION,
        "name": "test",
        "regions": [{"frequency": [24, 32]}],
    }
    data.update(changes)
    return data


# --------------------------------------------------------------------------------------------
# A good spec


def test_good_spec_values_and_defaults() -> None:
    spec = load_spec(GOOD)
    assert spec.name == "wood-grain"
    assert spec.seed == 7
    assert spec.kernel == Kernel(bandwidth=12.0, truncation=0.05, impulses_per_kernel=64.0)
    assert spec.dimension == "2d"
    assert spec.regions[0].frequency == (24.0, 32.0)
    assert spec.regions[0].orientation == (-10.0, 10.0)
    assert spec.regions[1].orientation == (0.0, 360.0)  # default: isotropic
    assert spec.regions[1].elevation == (0.0, 0.0)
    assert spec.colormap == Colormap(name="wood")
    assert spec.view.window == (-1.0, -0.5, 1.0, 0.5)
    assert spec.view.z == 0.0


def test_integers_are_accepted_as_numbers() -> None:
    spec = load_spec(GOOD)
    assert type(spec.kernel.bandwidth) is float
    assert type(spec.regions[0].weight) is float
    assert type(spec.regions[0].frequency[0]) is float
    assert type(spec.seed) is int


def test_integral_float_is_accepted_as_integer() -> None:
    spec = parse_spec(minimal(seed=3.0, version=4.0))
    assert spec.seed == 3
    assert type(spec.seed) is int
    assert spec.version == 4


def test_round_trip(tmp_path: Path) -> None:
    spec = load_spec(GOOD)
    path = tmp_path / "spec.json"
    save_spec(spec, path)
    again = load_spec(path)
    assert again == spec
    text = path.read_text(encoding="utf-8")
    assert text == dumps_spec(spec)
    assert text.endswith("}\n")
    assert text.startswith('{\n  "format": "gabor-noise-spec",\n')
    assert parse_spec(text) == spec
    save_spec(again, path)
    assert path.read_text(encoding="utf-8") == text  # stable: saving again changes nothing


def test_saved_file_has_every_field(tmp_path: Path) -> None:
    path = tmp_path / "spec.json"
    save_spec(parse_spec(minimal()), path)
    data = json.loads(path.read_text(encoding="utf-8"))
    assert list(data) == CONTRACT_KEYS
    assert data["kernel"] == {"bandwidth": 16.0, "truncation": 0.05, "impulses_per_kernel": 64.0}
    assert data["regions"] == [
        {
            "frequency": [24.0, 32.0],
            "orientation": [0.0, 360.0],
            "weight": 1.0,
            "elevation": [0.0, 0.0],
        }
    ]
    assert data["colormap"] == {"stops": [[0.0, "#000000"], [1.0, "#ffffff"]]}
    assert data["view"] == {"window": [0.0, 0.0, 1.0, 1.0], "z": 0.0, "periodic": False}
    assert data["description"] == ""
    assert data["seed"] == 0
    assert data["dimension"] == "2d"
    assert data["material"] == {
        "mapping": "surface",
        "albedo": "colormap",
        "roughness": [0.35, 0.8],
        "metalness": [0.0, 0.0],
        "height": 0.004,
        "scale": 1.0,
        "uv_scale": 1.0,
        "displacement": {"amplitude": 0.0, "midlevel": 0.0},
    }


def test_spec_to_dict_order_and_lists() -> None:
    data = spec_to_dict(load_spec(GOOD))
    assert list(data) == CONTRACT_KEYS
    assert list(data["kernel"]) == ["bandwidth", "truncation", "impulses_per_kernel"]
    assert list(data["regions"][0]) == ["frequency", "orientation", "weight", "elevation"]
    assert list(data["view"]) == ["window", "z", "periodic"]
    assert isinstance(data["regions"], list)
    assert isinstance(data["regions"][0]["frequency"], list)
    assert isinstance(data["view"]["window"], list)
    assert data["colormap"] == {"name": "wood"}  # only the one that is set
    json.dumps(data, allow_nan=False)  # JSON-ready


def test_specs_are_frozen_hashable_values() -> None:
    a = load_spec(GOOD)
    b = parse_spec(GOOD.read_text(encoding="utf-8"))
    assert a == b
    assert hash(a) == hash(b)
    assert len({a, b}) == 1
    with pytest.raises(ValidationError):
        a.seed = 3  # type: ignore[misc]
    with pytest.raises(ValidationError):
        a.kernel.bandwidth = 3.0  # type: ignore[misc]


def test_parse_spec_does_not_modify_its_input() -> None:
    data = minimal(kernel={"bandwidth": 8})
    before = json.loads(json.dumps(data))
    parse_spec(data)
    assert data == before


def test_utf8_bom_is_accepted(tmp_path: Path) -> None:
    path = tmp_path / "bom.json"
    path.write_bytes(b"\xef\xbb\xbf" + json.dumps(minimal(name="caf\u00e9")).encode("utf-8"))
    assert load_spec(path).name == "caf\u00e9"


# --------------------------------------------------------------------------------------------
# Malformed specs: the exact one-line message, naming the file

BAD_CASES: dict[str, str] = {
    "bad_json.json": "bad_json.json: invalid JSON at line 4 column 3: Expecting ',' delimiter",
    "empty.json": "empty.json: invalid JSON at line 1 column 1: Expecting value",
    "duplicate_key.json": "duplicate_key.json: invalid JSON: duplicate key 'seed' in an object",
    "top_level_array.json": (
        "top_level_array.json: top level is a JSON array; expected a JSON object"
    ),
    "missing_format.json": "missing_format.json: format: missing required field",
    "missing_version.json": "missing_version.json: version: missing required field",
    "missing_name.json": "missing_name.json: name: missing required field",
    "missing_regions.json": "missing_regions.json: regions: missing required field",
    "format_wrong.json": (
        "format_wrong.json: format: 'noise' is not allowed; expected 'gabor-noise-spec'"
    ),
    "version_newer.json": "version_newer.json: version: 5 is newer than this tool supports (4)",
    "version_string.json": (
        "version_string.json: version: wrong type str ('1'); expected an integer"
    ),
    "version_old.json": "version_old.json: version: 0 is not supported; allowed: 1 to 4",
    "name_blank.json": "name_blank.json: name: '   ' is empty; expected a non-empty name",
    "name_not_string.json": "name_not_string.json: name: wrong type int (42); expected a string",
    "bandwidth_string.json": (
        "bandwidth_string.json: kernel.bandwidth: wrong type str ('16'); expected a number"
    ),
    "bandwidth_bool.json": (
        "bandwidth_bool.json: kernel.bandwidth: wrong type bool (True); expected a number"
    ),
    "bandwidth_negative.json": (
        "bandwidth_negative.json: kernel.bandwidth: -1.0 is out of range; allowed: >= 1e-09"
    ),
    "bandwidth_nan.json": (
        "bandwidth_nan.json: kernel.bandwidth: nan is not allowed; expected a finite number"
    ),
    "bandwidth_infinite.json": (
        "bandwidth_infinite.json: kernel.bandwidth: inf is not allowed; expected a finite number"
    ),
    "truncation_zero.json": (
        "truncation_zero.json: kernel.truncation: 0 is out of range; allowed: (0, 0.5]"
    ),
    "truncation_large.json": (
        "truncation_large.json: kernel.truncation: 0.7 is out of range; allowed: (0, 0.5]"
    ),
    "impulses_too_many.json": (
        "impulses_too_many.json: kernel.impulses_per_kernel: 257 is out of range; allowed: (0, 256]"
    ),
    "kernel_unknown_field.json": (
        "kernel_unknown_field.json: kernel.bandwdith: unknown field; "
        "allowed fields: bandwidth, truncation, impulses_per_kernel"
    ),
    "kernel_not_object.json": (
        "kernel_not_object.json: kernel: wrong type int (16); expected an object"
    ),
    "top_unknown_field.json": (
        "top_unknown_field.json: colour: unknown field; allowed fields: format, version, name, "
        "description, seed, dimension, kernel, regions, colormap, view, material, output, "
        "animation, variation"
    ),
    "region_unknown_field.json": (
        "region_unknown_field.json: regions[1].freqency: unknown field; "
        "allowed fields: frequency, orientation, weight, elevation, mask"
    ),
    "regions_empty.json": "regions_empty.json: regions: 0 regions; allowed: 1 to 16",
    "regions_17.json": "regions_17.json: regions: 17 regions; allowed: 1 to 16",
    "regions_not_list.json": (
        "regions_not_list.json: regions: wrong type dict ({'frequency': [24, 32]}); "
        "expected a list of regions"
    ),
    "frequency_reversed.json": (
        "frequency_reversed.json: regions[1].frequency: F_min 40 > F_max 20"
    ),
    "frequency_negative.json": (
        "frequency_negative.json: regions[0].frequency: F_min -1 is out of range; allowed: >= 0"
    ),
    "frequency_length.json": (
        "frequency_length.json: regions[0].frequency: [24] has 1 item; expected 2: [F_min, F_max]"
    ),
    "frequency_item_type.json": (
        "frequency_item_type.json: regions[0].frequency: F_max has wrong type str ('32'); "
        "expected a number"
    ),
    "orientation_span.json": (
        "orientation_span.json: regions[0].orientation: span 400 degrees > 360 "
        "(theta_min -20, theta_max 380)"
    ),
    "orientation_reversed.json": (
        "orientation_reversed.json: regions[0].orientation: theta_min 90 > theta_max 10"
    ),
    "elevation_range.json": (
        "elevation_range.json: regions[0].elevation: phi_max 95 is out of range; allowed: -90 to 90"
    ),
    "weight_negative.json": (
        "weight_negative.json: regions[0].weight: -0.5 is out of range; allowed: >= 0"
    ),
    "weights_zero.json": (
        "weights_zero.json: regions: all weights are 0; at least one region needs weight > 0"
    ),
    "seed_too_large.json": (
        "seed_too_large.json: seed: 4294967296 is out of range; allowed: 0 to 4294967295"
    ),
    "seed_negative.json": (
        "seed_negative.json: seed: -1 is out of range; allowed: 0 to 4294967295"
    ),
    "seed_float.json": "seed_float.json: seed: wrong type float (1.5); expected an integer",
    "seed_bool.json": "seed_bool.json: seed: wrong type bool (True); expected an integer",
    "dimension_wrong.json": (
        "dimension_wrong.json: dimension: '3d' is not allowed; expected '2d', 'solid' or 'surface'"
    ),
    "window_empty_x.json": "window_empty_x.json: view.window: x0 1 >= x1 1; need x0 < x1",
    "window_reversed_y.json": "window_reversed_y.json: view.window: y0 2 >= y1 1; need y0 < y1",
    "window_length.json": (
        "window_length.json: view.window: [0, 0, 1] has 3 items; expected 4: [x0, y0, x1, y1]"
    ),
    "colour_hex.json": (
        "colour_hex.json: colormap.stops[1]: colour '#ggg' is not a hex colour; "
        "expected '#rgb' or '#rrggbb'"
    ),
    "colormap_both.json": (
        "colormap_both.json: colormap: has both 'stops' and 'name'; expected exactly one"
    ),
    "colormap_neither.json": (
        "colormap_neither.json: colormap: has neither 'stops' nor 'name'; expected exactly one"
    ),
    "colormap_unknown_name.json": (
        "colormap_unknown_name.json: colormap.name: 'rainbow' is not a known colormap; "
        "allowed: grey, viridis, magma, wood, marble, ocean, terrain"
    ),
    "stops_order.json": (
        "stops_order.json: colormap.stops[2]: position 0.4 < previous position 0.6; "
        "positions must be non-decreasing"
    ),
    "stops_one.json": "stops_one.json: colormap.stops: 1 stop; allowed: at least 2",
    "stop_position.json": (
        "stop_position.json: colormap.stops[1]: position 1.5 is out of range; allowed: 0 to 1"
    ),
    "material_roughness_range.json": (
        "material_roughness_range.json: material.roughness: r_max 1.5 is out of range; "
        "allowed: 0 to 1"
    ),
    "material_roughness_reversed.json": (
        "material_roughness_reversed.json: material.roughness: r_min 0.9 > r_max 0.1"
    ),
    "material_albedo.json": (
        "material_albedo.json: material.albedo: 'red' is not allowed; expected 'colormap' or a "
        "hex colour '#rgb' or '#rrggbb'"
    ),
    "material_mapping.json": (
        "material_mapping.json: material.mapping: 'cube' is not allowed; "
        "expected 'uv', 'surface' or 'solid'"
    ),
    "material_unknown_field.json": (
        "material_unknown_field.json: material.colour: unknown field; allowed fields: mapping, "
        "albedo, roughness, metalness, height, scale, uv_scale, displacement"
    ),
    "material_in_v1.json": (
        "material_in_v1.json: material: unknown field in version 1; material needs version 2"
    ),
    "periodic_in_v2.json": (
        "periodic_in_v2.json: view.periodic: unknown field in version 2; periodic needs version 3"
    ),
    "periodic_not_bool.json": (
        "periodic_not_bool.json: view.periodic: wrong type int (1); expected a boolean "
        "(true or false)"
    ),
    "output_mode.json": (
        "output_mode.json: output.mode: 'phasr' is not allowed; expected 'gabor' or 'phasor'"
    ),
    "output_profile.json": (
        "output_profile.json: output.profile: 'saw' is not allowed; "
        "expected 'sine', 'square', 'triangle' or 'sawtooth'"
    ),
    "output_unknown_field.json": (
        "output_unknown_field.json: output.contrast: unknown field; allowed fields: mode, profile"
    ),
    "output_not_object.json": (
        "output_not_object.json: output: wrong type str ('phasor'); expected an object"
    ),
    "output_in_v2.json": (
        "output_in_v2.json: output: unknown field in version 2; output needs version 3"
    ),
    "animation_in_v3.json": (
        "animation_in_v3.json: animation: unknown field in version 3; animation needs version 4"
    ),
    "variation_in_v3.json": (
        "variation_in_v3.json: variation: unknown field in version 3; variation needs version 4"
    ),
    "mask_in_v3.json": (
        "mask_in_v3.json: regions[1].mask: unknown field in version 3; mask needs version 4"
    ),
    "displacement_amplitude.json": (
        "displacement_amplitude.json: material.displacement.amplitude: 1.5 is out of range; "
        "allowed: -1 to 1"
    ),
    "displacement_midlevel.json": (
        "displacement_midlevel.json: material.displacement.midlevel: -11 is out of range; "
        "allowed: -10 to 10"
    ),
    "displacement_unknown_field.json": (
        "displacement_unknown_field.json: material.displacement.scale: unknown field; "
        "allowed fields: amplitude, midlevel"
    ),
    "displacement_in_v3.json": (
        "displacement_in_v3.json: material.displacement: unknown field in version 3; "
        "displacement needs version 4"
    ),
    # r = sqrt(-ln 0.05 / pi) / 8 = 0.12206..., shown rounded up so that the bound passes
    "period_too_small.json": (
        "period_too_small.json: view.window: period 0.05 x 1 is too small for the kernel; "
        "allowed: >= 0.123 per axis (2 cells of r/2)"
    ),
    "three_problems.json": (
        "three_problems.json: seed: -1 is out of range; allowed: 0 to 4294967295 "
        "(and 2 more problems)"
    ),
}


@pytest.mark.parametrize(("filename", "expected"), sorted(BAD_CASES.items()))
def test_bad_spec_message(filename: str, expected: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(BAD)  # so the message names the file as given: "x.json: ..."
    with pytest.raises(SpecError) as caught:
        load_spec(filename)
    error = caught.value
    assert str(error) == expected
    assert "\n" not in str(error)
    assert isinstance(error, ValueError)
    assert error.source == filename
    assert error.lines()[0] == expected.split(" (and ")[0]


def test_every_bad_file_has_a_case() -> None:
    assert {path.name for path in BAD.iterdir()} == set(BAD_CASES)


def test_all_problems_are_listed() -> None:
    with pytest.raises(SpecError) as caught:
        load_spec(BAD / "three_problems.json")
    source = str(BAD / "three_problems.json")
    assert caught.value.lines() == [
        f"{source}: seed: -1 is out of range; allowed: 0 to 4294967295",
        f"{source}: kernel.bandwidth: 0 is out of range; allowed: >= 1e-09",
        f"{source}: regions[0].frequency: F_min 32 > F_max 24",
    ]
    assert [(p.field, p.value) for p in caught.value.problems] == [
        ("seed", -1),
        ("kernel.bandwidth", 0),
        ("regions[0].frequency", [32, 24]),
    ]


def test_one_more_problem_is_singular() -> None:
    with pytest.raises(SpecError) as caught:
        parse_spec(minimal(kernel={"bandwidth": True, "bandwdith": 3}), "x.json")
    assert str(caught.value) == (
        "x.json: kernel.bandwidth: wrong type bool (True); expected a number (and 1 more problem)"
    )
    assert len(caught.value.lines()) == 2


def test_problem_records() -> None:
    with pytest.raises(SpecError) as caught:
        parse_spec(minimal(name=None, colormap={"name": "rainbow"}))
    problems = caught.value.problems
    assert [(p.field, p.value) for p in problems] == [
        ("name", None),
        ("colormap.name", "rainbow"),
    ]
    assert problems[0].message == "wrong type null; expected a string"
    with pytest.raises(SpecError) as caught:
        parse_spec("[1, 2]")
    (problem,) = caught.value.problems
    assert problem.field == ""
    assert problem.value == [1, 2]
    assert str(caught.value) == "<spec>: top level is a JSON array; expected a JSON object"


def test_null_is_rejected_in_colormap() -> None:
    with pytest.raises(SpecError) as caught:
        parse_spec(minimal(colormap={"stops": None}), "x.json")
    assert str(caught.value) == (
        "x.json: colormap.stops: wrong type null; expected a list of [position, colour] stops"
    )


def test_newer_version_hides_other_problems() -> None:
    with pytest.raises(SpecError) as caught:
        parse_spec(minimal(version=5, name="", future_field=1))
    assert caught.value.lines() == ["<spec>: version: 5 is newer than this tool supports (4)"]


def test_missing_file() -> None:
    with pytest.raises(SpecError) as caught:
        load_spec(BAD / "no_such_file.json")
    assert str(caught.value) == (
        f"{BAD / 'no_such_file.json'}: cannot read file: No such file or directory"
    )


def test_not_utf8(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    Path("latin1.json").write_bytes(b'{"name": "caf\xe9"}')
    with pytest.raises(SpecError) as caught:
        load_spec("latin1.json")
    assert str(caught.value) == "latin1.json: not UTF-8 text: byte 0xe9 at offset 13"


# --------------------------------------------------------------------------------------------
# Atomic save


@pytest.mark.parametrize("failing", ["json.dumps", "os.fsync", "os.chmod", "os.replace"])
def test_failed_save_leaves_original(
    failing: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "spec.json"
    original = b'{"original": true}\n'
    path.write_bytes(original)
    spec = load_spec(GOOD)

    def boom(*args: object, **kwargs: object) -> None:
        raise OSError("simulated failure")

    module_name, function_name = failing.split(".")
    # the modules as the spec's writer sees them (json in designer.spec.document; os through
    # designer.atomic, which is the same module object)
    monkeypatch.setattr(getattr(document, module_name), function_name, boom)
    with pytest.raises(OSError, match="simulated failure"):
        save_spec(spec, path)
    monkeypatch.undo()
    assert path.read_bytes() == original
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spec.json"]  # no temp file left


def test_save_keeps_permissions(tmp_path: Path) -> None:
    path = tmp_path / "spec.json"
    path.write_text("{}\n", encoding="utf-8")
    os.chmod(path, 0o640)
    save_spec(load_spec(GOOD), path)
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert load_spec(path) == load_spec(GOOD)


def test_save_new_file_is_not_private(tmp_path: Path) -> None:
    path = tmp_path / "new.json"
    save_spec(load_spec(GOOD), path)
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


# --------------------------------------------------------------------------------------------
# Versions and migration


def test_migration_hook(monkeypatch: pytest.MonkeyPatch) -> None:
    def v0_to_v1(raw: dict[str, Any]) -> dict[str, Any]:
        # Pretend version 0 had a top-level "bandwidth" and "bands" instead of "regions".
        raw["kernel"] = {"bandwidth": raw.pop("bandwidth")}
        raw["regions"] = [{"frequency": band} for band in raw.pop("bands")]
        return raw

    monkeypatch.setitem(MIGRATIONS, 0, v0_to_v1)
    old = {
        "format": "gabor-noise-spec",
        "version": 0,
        "name": "old",
        "bandwidth": 8,
        "bands": [[1, 2]],
    }
    snapshot = json.loads(json.dumps(old))
    spec = parse_spec(old)
    assert spec.version == CURRENT_VERSION
    assert spec.kernel.bandwidth == 8.0
    assert spec.regions == (Region(frequency=(1.0, 2.0)),)
    assert old == snapshot  # the input is not modified
    migrated = migrate(old, "old.json")
    assert migrated["version"] == CURRENT_VERSION == 4
    assert "bands" not in migrated


def test_migrations_apply_in_order(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[int] = []

    def step(version: int) -> Any:
        def upgrade(raw: dict[str, Any]) -> dict[str, Any]:
            assert raw["version"] == version
            calls.append(version)
            return raw

        return upgrade

    monkeypatch.setitem(MIGRATIONS, -1, step(-1))
    monkeypatch.setitem(MIGRATIONS, 0, step(0))
    assert migrate(minimal(version=-1))["version"] == CURRENT_VERSION
    assert calls == [-1, 0]
    with pytest.raises(SpecError) as caught:
        migrate(minimal(version=-2), "x.json")
    assert str(caught.value) == "x.json: version: -2 is not supported; allowed: -1 to 4"


def test_current_version_is_not_copied() -> None:
    raw = minimal()
    assert migrate(raw) is raw


def test_newer_version_from_migrate() -> None:
    with pytest.raises(SpecError) as caught:
        migrate(minimal(version=7), "x.json")
    assert str(caught.value) == "x.json: version: 7 is newer than this tool supports (4)"


# --------------------------------------------------------------------------------------------
# replace, colormaps, helpers


def test_replace_revalidates() -> None:
    spec = load_spec(GOOD)
    changed = replace(spec, seed=5, kernel=Kernel(bandwidth=8))
    assert changed.seed == 5
    assert changed.kernel.bandwidth == 8.0
    assert spec.seed == 7  # the original is untouched
    assert spec.with_changes(name="other").name == "other"
    with pytest.raises(SpecError) as caught:
        replace(spec, seed=-1)
    assert str(caught.value) == "<spec>: seed: -1 is out of range; allowed: 0 to 4294967295"
    with pytest.raises(SpecError) as caught:
        replace(spec, regions=[{"frequency": [5, 1]}])
    assert str(caught.value) == "<spec>: regions[0].frequency: F_min 5 > F_max 1"
    with pytest.raises(SpecError, match="bogus: unknown field"):
        replace(spec, bogus=1)


def test_default_colormap_is_grey() -> None:
    spec = parse_spec(minimal())
    assert spec.colormap == DEFAULT_COLORMAP
    assert spec.colormap.resolved_stops() == ((0.0, (0.0, 0.0, 0.0)), (1.0, (1.0, 1.0, 1.0)))
    assert Colormap(name="grey").resolved_stops() == spec.colormap.resolved_stops()


def test_resolved_stops_short_hex() -> None:
    colormap = Colormap(stops=((0, "#abc"), (0.5, "#FF8000"), (1, "#fff")))
    assert colormap.resolved_stops() == (
        (0.0, (0xAA / 255, 0xBB / 255, 0xCC / 255)),
        (0.5, (1.0, 128 / 255, 0.0)),
        (1.0, (1.0, 1.0, 1.0)),
    )


def test_named_colormaps() -> None:
    assert set(NAMED_COLORMAPS) == {
        "grey",
        "viridis",
        "magma",
        "wood",
        "marble",
        "ocean",
        "terrain",
    }
    for name, stops in NAMED_COLORMAPS.items():
        resolved = Colormap(name=name).resolved_stops()
        # each table is a valid stop list, and the name resolves to exactly that table
        assert Colormap(stops=stops).resolved_stops() == resolved, name
        assert [position for position, _ in resolved] == [float(p) for p, _ in stops]
        assert resolved[0][0] == 0.0
        assert resolved[-1][0] == 1.0
        positions = [position for position, _ in resolved]
        assert all(a < b for a, b in itertools.pairwise(positions)), name
        assert all(0.0 <= c <= 1.0 for _, rgb in resolved for c in rgb)
        assert len({rgb for _, rgb in resolved}) == len(resolved), f"{name}: repeated colour"


@pytest.mark.parametrize("name", ["viridis", "magma", "terrain"])
def test_named_colormaps_sample_matplotlib(name: str) -> None:
    """viridis, magma and terrain are matplotlib's maps sampled at the stops: checked against
    matplotlib itself (finely resampled, so that its 256-entry table does not shift the
    piecewise-linear terrain), to the hex rounding of 0.5 / 255."""
    import matplotlib

    reference = matplotlib.colormaps[name].resampled(4097)
    for position, rgb in Colormap(name=name).resolved_stops():
        expected = reference(position)[:3]
        worst = max(abs(c - e) for c, e in zip(rgb, expected, strict=True))
        assert worst <= 0.5 / 255 + 1e-9, (name, position, rgb, expected)


def test_region_and_spec_helpers() -> None:
    spec = load_spec(GOOD)
    assert not spec.regions[0].is_isotropic
    assert spec.regions[1].is_isotropic
    assert not spec.regions[1].is_spherically_isotropic
    assert Region(frequency=(1, 2), elevation=(-90, 90)).is_spherically_isotropic
    assert spec.region_probabilities == pytest.approx((3 / 3.5, 0.5 / 3.5))
    assert spec.dims == 2
    assert replace(spec, dimension="solid").dims == 3
    assert spec.kernel.radius == pytest.approx(math.sqrt(-math.log(0.05) / math.pi) / 12.0)


def test_orientation_accepts_any_real_range() -> None:
    spec = parse_spec(minimal(regions=[{"frequency": [1, 2], "orientation": [-370, -10]}]))
    assert spec.regions[0].orientation == (-370.0, -10.0)
    assert spec.regions[0].is_isotropic


def test_degenerate_and_zero_values_are_allowed() -> None:
    spec = parse_spec(
        minimal(
            kernel={"truncation": 0.5, "impulses_per_kernel": 256},
            regions=[
                {"frequency": [0, 0], "orientation": [45, 45], "weight": 0},
                {"frequency": [3, 3], "weight": 1e-9, "elevation": [-90, 90]},
            ],
            seed=4294967295,
            dimension="surface",
        )
    )
    assert spec.regions[0].frequency == (0.0, 0.0)
    assert spec.seed == 2**32 - 1


# --------------------------------------------------------------------------------------------
# JSON Schema


def test_schema_file_in_sync() -> None:
    expected = json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"
    actual = SCHEMA_PATH.read_text(encoding="utf-8") if SCHEMA_PATH.exists() else ""
    assert actual == expected, (
        f"{SCHEMA_PATH} is out of date; regenerate it with: python -m designer.spec --write-schema"
    )


def test_schema_content() -> None:
    schema = json_schema()
    assert schema["$id"] == spec_module.SCHEMA_ID
    assert schema["title"] == "Gabor noise spec, version 4"
    assert schema["required"] == ["format", "version", "name", "regions"]
    assert list(schema["properties"]) == [*CONTRACT_KEYS, "variation"]  # optional, version 4
    assert schema["additionalProperties"] is False
    assert schema["properties"]["regions"]["maxItems"] == 16
    assert schema["properties"]["format"]["const"] == "gabor-noise-spec"
    colormap = schema["$defs"]["Colormap"]
    assert colormap["oneOf"] == [{"required": ["stops"]}, {"required": ["name"]}]
    assert colormap["properties"]["name"]["enum"] == list(NAMED_COLORMAPS)


def test_main_writes_schema(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "schema.json"
    assert schema.main(["--write-schema", str(path)]) == 0
    assert json.loads(path.read_text(encoding="utf-8")) == json_schema()
    assert str(path) in capsys.readouterr().out
    assert schema.main([]) == 0
    assert json.loads(capsys.readouterr().out) == json_schema()


def test_direct_construction_validates() -> None:
    with pytest.raises(ValidationError):
        Kernel(bandwidth=-1)
    spec = NoiseSpec(
        format="gabor-noise-spec",
        version=CURRENT_VERSION,
        name="direct",
        regions=(Region(frequency=(1, 2)),),
    )
    assert spec == parse_spec(minimal(name="direct", regions=[{"frequency": [1, 2]}]))


@pytest.mark.parametrize("colour", ["#fff\n", "fff", "#ffff", "#12345g", ""])
def test_bad_colours(colour: str) -> None:
    with pytest.raises(SpecError) as caught:
        parse_spec(minimal(colormap={"stops": [[0, "#000"], [1, colour]]}), "x.json")
    assert str(caught.value) == (
        f"x.json: colormap.stops[1]: colour {colour!r} is not a hex colour; "
        "expected '#rgb' or '#rrggbb'"
    )


# --------------------------------------------------------------------------------------------
# Version 2: the material section and the migration from version 1

PRESETS = Path(__file__).parent.parent / "presets"


def test_v1_file_is_migrated_with_default_material(tmp_path: Path) -> None:
    raw = minimal(version=1, seed=4)
    spec = parse_spec(raw)
    assert spec.version == 4
    assert spec.material == DEFAULT_MATERIAL == Material()
    assert spec == parse_spec(minimal(seed=4))  # same as the v2 file without material
    migrated = migrate(raw)
    assert migrated is not raw
    assert migrated["version"] == 4
    # the version 2 default material: displacement (version 4) is filled in by validation
    assert migrated["material"] == {
        key: value for key, value in spec_to_dict(spec)["material"].items() if key != "displacement"
    }
    assert "material" not in raw  # the input is not modified
    path = tmp_path / "v1.json"
    path.write_text(json.dumps(raw), encoding="utf-8")
    save_spec(load_spec(path), path)
    saved = json.loads(path.read_text(encoding="utf-8"))
    assert saved["version"] == 4
    assert saved["material"]["mapping"] == "surface"


def test_presets_still_load() -> None:
    presets = sorted(PRESETS.glob("*.json"))
    assert presets
    for path in presets:
        spec = load_spec(path)
        assert spec.version == CURRENT_VERSION
        if json.loads(path.read_text(encoding="utf-8"))["version"] == 1:
            assert spec.material == DEFAULT_MATERIAL


def test_material_values() -> None:
    spec = parse_spec(
        minimal(
            material={
                "mapping": "uv",
                "albedo": "#c0a080",
                "roughness": [0.1, 0.1],
                "metalness": [0, 1],
                "height": 0,
                "scale": 2,
                "uv_scale": 0.5,
            }
        )
    )
    material = spec.material
    assert material.mapping == "uv"
    assert material.albedo_rgb == (0xC0 / 255, 0xA0 / 255, 0x80 / 255)
    assert material.roughness == (0.1, 0.1)
    assert material.metalness == (0.0, 1.0)
    assert type(material.height) is float
    assert material.scale == 2.0
    assert material.uv_scale == 0.5
    assert DEFAULT_MATERIAL.albedo_rgb is None
    assert list(spec_to_dict(spec)["material"]) == [
        "mapping",
        "albedo",
        "roughness",
        "metalness",
        "height",
        "scale",
        "uv_scale",
        "displacement",
    ]
    partial = parse_spec(minimal(material={"metalness": [0.5, 1]})).material
    assert partial.metalness == (0.5, 1.0)
    assert partial.roughness == DEFAULT_MATERIAL.roughness


@pytest.mark.parametrize(
    ("material", "expected"),
    [
        ({"height": 0.2}, "material.height: 0.2 is out of range; allowed: 0 to 0.1"),
        ({"scale": 0}, "material.scale: 0 is out of range; allowed: (0, 1000000]"),
        ({"uv_scale": -1}, "material.uv_scale: -1 is out of range; allowed: (0, 1000000]"),
        ({"metalness": [0, 2]}, "material.metalness: m_max 2 is out of range; allowed: 0 to 1"),
        (
            {"roughness": 0.5},
            "material.roughness: wrong type float (0.5); expected a list [r_min, r_max]",
        ),
        ({"albedo": 3}, "material.albedo: wrong type int (3); expected a string"),
        ("shiny", "material: wrong type str ('shiny'); expected an object"),
    ],
)
def test_bad_material(material: object, expected: str) -> None:
    with pytest.raises(SpecError) as caught:
        parse_spec(minimal(material=material), "x.json")
    assert str(caught.value) == f"x.json: {expected}"


def test_replace_material() -> None:
    spec = load_spec(GOOD)
    changed = replace(spec, material=spec.material.model_copy(update={"height": 0.01}))
    assert changed.material.height == 0.01
    assert replace(spec, material={"mapping": "solid"}).material.mapping == "solid"
    with pytest.raises(SpecError, match=r"material\.height: 1 is out of range"):
        replace(spec, material={"height": 1})


def test_schema_has_material() -> None:
    schema = json_schema()
    material = schema["$defs"]["Material"]
    assert material["additionalProperties"] is False
    assert material["properties"]["mapping"]["enum"] == ["uv", "surface", "solid"]
    assert material["properties"]["roughness"]["default"] == [0.35, 0.8]
    assert material["properties"]["height"]["maximum"] == 0.1
    assert schema["properties"]["version"]["const"] == 4
    assert SCHEMA_PATH.name == "noise-spec-v4.schema.json"


def test_v2_file_is_migrated_not_periodic() -> None:
    raw = minimal(version=2, seed=5)
    spec = parse_spec(raw)
    assert spec.version == 4
    assert spec.view.periodic is False
    assert spec.seed == 5
    assert spec_to_dict(spec)["view"]["periodic"] is False


def test_periodic_bound_is_the_kernel_radius() -> None:
    # a = 8, t = 0.05: r = 0.12206...; a period of r passes, one 1 % below is refused on
    # the axis that is too small, whichever it is
    radius = math.sqrt(-math.log(0.05) / math.pi) / 8
    ok = parse_spec(
        minimal(kernel={"bandwidth": 8}, view={"window": [0, 0, radius, 1], "periodic": True})
    )
    assert ok.view.period == (radius, 1.0)
    with pytest.raises(SpecError, match=r"view\.window: period 1 x 0\.12\d+ is too small"):
        parse_spec(
            minimal(
                kernel={"bandwidth": 8},
                view={"window": [0, 0, 1, 0.99 * radius], "periodic": True},
            )
        )
    # the same window is fine when the noise is not periodic
    parse_spec(minimal(kernel={"bandwidth": 8}, view={"window": [0, 0, 1, 0.99 * radius]}))


def test_schema_has_periodic() -> None:
    view = json_schema()["$defs"]["View"]
    assert view["properties"]["periodic"]["default"] is False
    assert view["properties"]["periodic"]["type"] == "boolean"
    assert (SCHEMA_PATH.parent / "noise-spec-v2.schema.json").exists()  # older ones kept


def test_output_defaults_and_round_trip() -> None:
    spec = parse_spec(minimal())
    assert spec.output == DEFAULT_OUTPUT
    assert (spec.output.mode, spec.output.profile) == ("gabor", "sine")
    assert not spec.output.phasor
    assert spec.output.display_span == 6.0
    assert spec_to_dict(spec)["output"] == {"mode": "gabor", "profile": "sine"}
    for profile in PHASOR_PROFILES:
        phasor = parse_spec(minimal(output={"mode": "phasor", "profile": profile}))
        assert phasor.output.phasor
        assert phasor.output.profile == profile
        assert phasor.output.display_span == 2.0
        assert parse_spec(dumps_spec(phasor)) == phasor
    # profile alone keeps the mode "gabor" (the profile is then unused, but kept)
    kept = parse_spec(minimal(output={"profile": "square"}))
    assert (kept.output.mode, kept.output.profile) == ("gabor", "square")
    assert replace(spec, output={"mode": "phasor"}).output == Output(mode="phasor")


def test_v1_and_v2_files_migrate_to_the_gabor_output() -> None:
    for version in (1, 2):
        spec = parse_spec(minimal(version=version))
        assert spec.version == 4
        assert spec.output == DEFAULT_OUTPUT
    with pytest.raises(SpecError, match=r"^x\.json: output: unknown field in version 2"):
        parse_spec(minimal(version=1, output={"mode": "phasor"}), "x.json")


def test_schema_has_output() -> None:
    schema = json_schema()
    output = schema["$defs"]["Output"]
    assert output["additionalProperties"] is False
    assert output["properties"]["mode"]["enum"] == list(OUTPUT_MODES)
    assert output["properties"]["mode"]["default"] == "gabor"
    assert output["properties"]["profile"]["enum"] == list(PHASOR_PROFILES)
    assert "output" not in schema["required"]


# ---- text that is not Unicode (found by fuzzing: issue 29) -----------------------------------


@pytest.mark.parametrize(
    ("escape", "field"),
    [
        ('"description": "worn \\udc80 stone"', "description"),
        ('"name": "\\ud800"', "name"),
        (
            '"colormap": {"stops": [[0.0, "#000000"], [1.0, "#ffffff"]], "x\\udfff": 1}',
            "colormap.'x\\udfff'",
        ),
    ],
)
def test_a_lone_surrogate_is_one_line_naming_the_field(escape: str, field: str) -> None:
    """JSON may escape a lone UTF-16 surrogate; the text it decodes to is not Unicode and no
    file can hold it (the EXR writer raised RuntimeError, exit 1). It is refused on reading."""
    text = json.dumps(
        {
            "format": "gabor-noise-spec",
            "version": 4,
            "name": "t",
            "regions": [{"frequency": [4, 8], "orientation": [0, 360]}],
        }
    )
    key = escape.split(":")[0].strip('"')
    if key in ("description", "name"):
        text = text.replace('"name": "t"', escape if key == "name" else f'"name": "t", {escape}')
    else:
        text = text[:-1] + ", " + escape + "}"
    with pytest.raises(SpecError) as caught:
        parse_spec(text, "bad.json")
    line = str(caught.value)
    assert "\n" not in line
    assert line.startswith(f"bad.json: {field}: text holds a lone UTF-16 surrogate")
    assert "allowed: Unicode text" in line


def test_a_surrogate_pair_is_one_character_and_loads() -> None:
    text = json.dumps(
        {
            "format": "gabor-noise-spec",
            "version": 4,
            "name": "t",
            "description": "\U0001f600 stone",
            "regions": [{"frequency": [4, 8], "orientation": [0, 360]}],
        }
    )
    assert "\\ud83d\\ude00" in text  # json.dumps escapes it as a pair
    assert parse_spec(text).description.startswith("\U0001f600")


def test_cli_render_of_a_lone_surrogate_exits_2_writing_nothing(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from designer.cli import app

    spec_file = tmp_path / "bad.json"
    spec_file.write_text(
        '{"format": "gabor-noise-spec", "version": 4, "name": "t", "description": "\\udc80", '
        '"regions": [{"frequency": [4, 8], "orientation": [0, 360]}]}'
    )
    out = tmp_path / "out.exr"
    result = CliRunner().invoke(
        app, ["render", str(spec_file), "-o", str(out), "--size", "16", "--backend", "cpu"]
    )
    assert result.exit_code == 2, result.output
    assert "description: text holds a lone UTF-16 surrogate" in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]


def test_a_lone_surrogate_under_an_odd_key_stays_one_line() -> None:
    """Fuzz spec seed 1215: the path to the surrogate ran through keys holding newlines and
    control characters; they are shown as their repr, as every problem shows such names."""
    text = (
        '{"format": "gabor-noise-spec", "regions": [{"frequency": [{"a\\nb\\u0007": "\\ud800"}]}]}'
    )
    with pytest.raises(SpecError) as caught:
        parse_spec(text, "odd.json")
    line = str(caught.value)
    assert "\n" not in line
    assert line.startswith("odd.json: regions[0].frequency[0].'a\\nb\\x07': text holds a lone")
