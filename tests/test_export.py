"""Exported shaders as text (no GL): targets, baking, self-containedness, the CLI command.

The GL checks (the exported functions against ``designer.evaluate``, ShaderToy in its
prelude, glslangValidator) are in ``tests/gpu/test_gpu_export.py``; the WebGL page in a
browser in ``tests/test_export_browser.py``.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import designer
from designer import export
from designer.cli import app
from designer.gpu.blocks import scalar_uniforms
from designer.gpu.shaderlib import ShaderIncludeError, flatten
from designer.params import noise_params
from designer.spec import NoiseSpec, load_spec, parse_spec

ROOT = Path(__file__).resolve().parents[1]

SPEC: dict[str, Any] = {
    "format": "gabor-noise-spec",
    "version": 1,
    "name": "export-test",
    "seed": 7,
    "kernel": {"bandwidth": 10.0, "impulses_per_kernel": 30},
    "regions": [
        {"frequency": [8, 12], "orientation": [0, 360], "weight": 1},
        {"frequency": [20, 20], "orientation": [45, 45], "weight": 3},
    ],
    "colormap": {"name": "viridis"},
}


def _spec(**changes: Any) -> NoiseSpec:
    return parse_spec({**SPEC, **changes})


def _floats(text: str, name: str) -> np.ndarray:
    """The float32 values of ``const float|vecN name[...] = ...(...);`` in exported text."""
    match = re.search(rf"const \w+ {name}(?:\[\d+\])? = (.*?);", text, re.DOTALL)
    assert match is not None, name
    body = re.sub(r"\b[iu]?vec\d\(|float\[\d+\]\(|vec\d\[\d+\]\(", "", match.group(1))
    numbers = re.findall(r"-?\d+\.\d+(?:e[-+]?\d+)?|-?\d+e[-+]?\d+", body)
    return np.array([float(v) for v in numbers]).astype(np.float32)


# --------------------------------------------------------------------------------------------
# targets and file names


def test_targets_suffixes_and_file_names() -> None:
    # issue 28 added hlsl, wgsl, osl and mtlx after the first three
    assert export.TARGET_NAMES[:3] == ("glsl", "shadertoy", "webgl")
    assert [t.suffix for t in export.TARGETS][:3] == [".glsl", ".shadertoy.glsl", ".html"]
    assert [t.extension for t in export.TARGETS][:3] == [".glsl", ".glsl", ".html"]
    assert all(t.label for t in export.TARGETS)
    assert export.target_for_path("out/Wood.SHADERTOY.glsl").name == "shadertoy"
    assert export.target_for_path("wood.glsl").name == "glsl"
    assert export.target_for_path("wood.frag").name == "glsl"
    assert export.target_for_path("a/b/wood.htm").name == "webgl"
    with pytest.raises(ValueError, match=r"wood\.txt: cannot tell the export target"):
        export.target_for_path("wood.txt")
    spec = _spec(name="my wood / grain")
    assert export.default_filename(spec, "shadertoy") == "my-wood-grain.shadertoy.glsl"
    assert export.default_filename(spec, export.TARGETS[2]) == "my-wood-grain.html"
    with pytest.raises(ValueError, match="target: 'metal' is not allowed; expected one of glsl"):
        designer.export_shader(spec, "metal")


# --------------------------------------------------------------------------------------------
# the glsl target


@pytest.mark.parametrize(
    ("dimension", "signatures"),
    [
        ("2d", ["float gn_noise(vec2 p)", "float gn_noise(ivec2 cell, vec2 frac)"]),
        ("solid", ["float gn_noise(vec3 p)", "float gn_noise(ivec3 cell, vec3 frac)"]),
        (
            "surface",
            ["float gn_noise(vec3 p, vec3 normal)", "float gn_noise(ivec3 cell, vec3 frac, vec3 "],
        ),
    ],
)
def test_glsl_export_is_self_contained(dimension: str, signatures: list[str]) -> None:
    text = designer.export_shader(_spec(dimension=dimension), "glsl")
    code = re.sub(r"//[^\n]*", "", text)
    for forbidden in (r"#\s*include", r"#\s*version", r"\buniform\b", r"\blayout\b", r"#line",
                      r"\bbuffer\b", r"\bsampler\w*\b", r"\btexelFetch\b"):
        assert re.search(forbidden, code) is None, forbidden
    for signature in [*signatures, "vec3 gn_noise_colormap("]:
        assert signature in code
    assert "\\\n" not in text  # no line continuation (GLSL 3.30 has none)
    # `precise` is spelled GN_PRECISE, defined as the keyword only where the version has it
    assert re.findall(r"^.*\bprecise\b.*$", code, re.M) == ["#define GN_PRECISE precise"]
    assert text.startswith("// export-test: sparse Gabor noise")
    assert "#ifndef GN_EXPORTED_NOISE" in text and text.rstrip().endswith("GN_EXPORTED_NOISE")
    # every GN_ macro used is defined in the file (nothing left to the renderer's loader)
    defined = set(re.findall(r"#define (GN_\w+)", text))
    constants = set(re.findall(r"const \w+ (GN_\w+)", code))
    used = set(re.findall(r"\b(GN_[A-Z0-9_]+)\b", re.sub(r"#(?:if|ifn?def).*", "", code)))
    assert used <= defined | constants, used - defined - constants


def test_glsl_export_bakes_the_renderers_numbers() -> None:
    spec = _spec()
    params = noise_params(spec)
    text = designer.export_shader(spec, "glsl")
    cdf = _floats(text, "_gn_poisson_cdf")
    assert cdf.tobytes() == params.poisson_cdf.tobytes()  # bit for bit
    assert f"_gn_poisson_cdf[{len(params.poisson_cdf)}]" in text
    assert "const ivec4 _gn_region_info = ivec4(2, 0, 0, 0);" in text
    frequency = _floats(text, "_gn_region_frequency").reshape(2, 4)
    np.testing.assert_array_equal(
        frequency[:, 0], np.float32(params.regions.fc2_min)
    )  # Fc_min^2 in cycles per cell
    assert _floats(text, "GN_INV_SIGMA")[0] == np.float32(1.0 / params.sigma)
    assert _floats(text, "GN_CELL_SIZE")[0] == np.float32(params.cell_size)
    seed_hash = re.search(r"const uint GN_SEED_HASH = (\d+)u;", text)
    assert seed_hash is not None
    assert int(seed_hash.group(1)) == int(scalar_uniforms(params)["u_seed_hash"])
    stops = _floats(text, "GN_COLORMAP_STOPS").reshape(-1, 4)
    resolved = spec.colormap.resolved_stops()
    assert len(stops) == len(resolved)
    np.testing.assert_array_equal(stops[:, 3], np.float32([p for p, _ in resolved]))
    # the spec's switches: two regions, one fixed orientation -> no GN_SINGLE_REGION
    assert "#define GN_SINGLE_REGION" not in text
    assert "#define GN_SINGLE_REGION" in designer.export_shader(
        _spec(regions=[SPEC["regions"][0]]), "glsl"
    )


def test_glsl_header_says_how_to_call_it_and_embeds_the_spec() -> None:
    spec = _spec(description="Two rings.\nSecond line.")
    text = designer.export_shader(spec, "glsl")
    header = text[: text.index("#ifndef GN_EXPORTED_NOISE")]
    assert all(line.startswith("//") for line in header.strip().splitlines())
    for needle in ("Two rings.", "Second line.", "gn_noise(vec2 p)", "GN_CELL_SIZE",
                   "seed 7", "bandwidth a = 10", "[20, 20] x [45, 45], weight 3", "Precision",
                   "sigma = "):
        assert needle in header, needle
    embedded = "".join(
        line[2:].strip() + " " for line in header.splitlines()[header.splitlines().index(
            "// The spec (gabor-noise-spec JSON):") + 1:]
    )
    assert parse_spec(json.loads(embedded)) == spec


_DEFINITION = re.compile(r"^(?:[A-Za-z_]\w*[ \t]+)+(?P<name>[A-Za-z_]\w*)\s*\([^;{]*\)\s*\{",
                         re.MULTILINE)


def _exported_programs() -> dict[str, str]:
    """The GLSL of every target and dimension (periodic too), comments removed."""
    programs = {}
    for dimension in ("2d", "solid", "surface"):
        for name, spec in (("", _spec(dimension=dimension)),
                           (" periodic", _periodic(dimension=dimension))):
            for target in ("glsl", "shadertoy"):
                programs[f"{target} {dimension}{name}"] = designer.export_shader(spec, target)
            page = designer.export_shader(spec, "webgl")
            config = re.search(r'id="gn-config">(.*?)</script>', page, re.S)
            assert config is not None
            programs[f"webgl {dimension}{name}"] = json.loads(config.group(1))["fragment"]
    return {key: re.sub(r"//[^\n]*", "", text) for key, text in programs.items()}


def test_an_exported_shaders_only_gn_names_are_its_public_functions() -> None:
    """The public API stands out: the functions an exported file defines are the documented
    public ones (designer.export.PUBLIC_FUNCTIONS: every one of them in the glsl target) and
    the library's private _gn_* ones (and the target's entry point); no other identifier in
    the code starts with gn_. The glsl header names the public functions."""
    public = set(export.PUBLIC_FUNCTIONS)
    assert public == {"gn_noise", "gn_noise_colormap", "gn_noise_plane", "gn_colormap",
                      "gn_display_unit"}
    for key, code in _exported_programs().items():
        defined = {match["name"] for match in _DEFINITION.finditer(code)}
        assert defined, key
        gn = {name for name in defined if name.startswith("gn_")}
        assert gn == public if key.startswith("glsl") else gn <= public, (key, gn)
        others = defined - gn - {name for name in defined if name.startswith("_gn_")}
        assert others <= {"main", "mainImage"}, (key, others)
        assert set(re.findall(r"\bgn_\w+", code)) <= public, key
    header = _header_text(designer.export_shader(_spec(), "glsl"))
    for name in public:
        assert name in header, name
    assert "the library's own functions, _gn_*, are private" in header


# --------------------------------------------------------------------------------------------
# uniforms as constants, and flattening


def test_uniforms_to_constants_and_refuses_missing_values() -> None:
    text = (
        "// uniform float u_rate; is documented here\n"
        "uniform float u_rate;  // per cell\n"
        "layout(std140, binding = 3) uniform GnTable {\n    ivec4 gn_info;\n"
        "    float gn_values[GN_MAX];\n};\n"
        "uniform ivec2 u_kept;\n"
        "float f() { return u_rate * gn_values[gn_info.x - 1] + float(u_kept.x); }\n"
    )
    to_constants = export.uniforms_to_constants
    values = {"u_rate": 0.1, "gn_info": (3, 0, 0, 0), "gn_values": [1.0, 2.0, 0.5]}
    baked = to_constants(text, values, keep=frozenset({"u_kept"}))
    assert "const float GN_RATE = 0.10000000149011612;  // per cell" in baked
    assert "const ivec4 gn_info = ivec4(3, 0, 0, 0);" in baked
    assert "const float gn_values[3] = float[3](1.0, 2.0, 0.5);" in baked
    assert "uniform ivec2 u_kept;" in baked
    assert "return GN_RATE * gn_values[gn_info.x - 1] + float(u_kept.x);" in baked
    assert "// uniform float u_rate; is documented here" in baked  # comments untouched
    assert "GnTable" in baked and "{" not in baked.split("float f()")[0]
    with pytest.raises(ValueError, match="uniform float u_new: no value to bake"):
        to_constants("uniform float u_new;\n", {})
    with pytest.raises(ValueError, match="uniform block GnTable: no value for gn_values"):
        to_constants(text, {"u_rate": 1.0, "gn_info": (1, 0, 0, 0)}, frozenset({"u_kept"}))
    with pytest.raises(ValueError, match="expected 4 components for ivec4"):
        to_constants(text, {**values, "gn_info": (1, 2)}, frozenset({"u_kept"}))
    with pytest.raises(ValueError, match="constant name GN_RATE is already taken"):
        to_constants("uniform float u_rate;\nconst float GN_RATE = 1.0;\n", {"u_rate": 2.0})


def test_flatten_inlines_each_file_once_without_guards_or_markers() -> None:
    files = {
        "main.glsl": '#include "lib/a.glsl"\n#include "lib/b.glsl"\nvoid main() {}\n',
        "lib/a.glsl": '#include "lib/b.glsl"\nfloat a() { return b(); }\n',
        "lib/b.glsl": "float b() { return 1.0; }\n",
        "cycle.glsl": '#include "cycle.glsl"\n',
    }

    def read(name: str) -> str:
        if name not in files:
            raise FileNotFoundError(name)
        return files[name]

    text = flatten("main.glsl", read=read)
    assert text == "float b() { return 1.0; }\nfloat a() { return b(); }\nvoid main() {}\n"
    with pytest.raises(ShaderIncludeError, match="include cycle"):
        flatten("cycle.glsl", read=read)


def test_far_view_beyond_32_bit_cells_is_a_clear_error() -> None:
    spec = _spec(view={"window": [1e12, 0, 1e12 + 1, 1]})
    with pytest.raises(ValueError, match=r"^view\.window: coordinates: \|x\| must stay below"):
        designer.export_shader(spec, "shadertoy")


# --------------------------------------------------------------------------------------------
# periodic specs (view.periodic)


def _periodic(window: list[float] | None = None, **changes: Any) -> NoiseSpec:
    """SPEC made periodic (spec version 3) over ``window`` (default 1 x 0.75: k_x != k_y)."""
    view = {"window": window or [0, 0, 1, 0.75], "periodic": True}
    return _spec(version=3, view=view, **changes)


def _header_text(text: str) -> str:
    """The glsl export's header comment as one line of words (wrapping undone)."""
    header = text[: text.index("#ifndef GN_EXPORTED_NOISE")]
    return " ".join(" ".join(line[2:].split()) for line in header.splitlines()).strip()


@pytest.mark.parametrize("dimension", ["2d", "solid", "surface"])
def test_periodic_export_bakes_the_period(dimension: str) -> None:
    """GN_PERIODIC and the renderer's periodic numbers: k, the cell scale, the period and the
    periodic cell sides P / k (exact float32 literals); the header says what cell and frac
    mean. A non-periodic export leaves GN_PERIODIC undefined (its periodic consts inert)."""
    spec = _periodic(dimension=dimension)
    params = noise_params(spec)
    assert params.period_cells is not None
    text = designer.export_shader(spec, "glsl")
    assert "#define GN_PERIODIC" in text.split("#ifndef GN_EXPORTED_NOISE")[1]
    k_x, k_y = params.period_cells
    assert f"const ivec2 GN_PERIOD_CELLS = ivec2({k_x}, {k_y});" in text
    assert k_x != k_y  # cells of different sides along x and y
    np.testing.assert_array_equal(_floats(text, "GN_CELL_SCALE"), np.float32(params.cell_scale))
    np.testing.assert_array_equal(_floats(text, "GN_PERIOD"), np.float32([1.0, 0.75]))
    sides = np.float32([1.0 / k_x, 0.75 / k_y])
    np.testing.assert_array_equal(_floats(text, "GN_PERIODIC_CELL_SIZE"), sides)
    np.testing.assert_array_equal(
        _floats(text, "GN_INV_PERIODIC_CELL_SIZE"), np.float32([k_x / 1.0, k_y / 0.75])
    )
    header = _header_text(text)
    for needle in ("split_periodic", "GN_PERIODIC_CELL_SIZE = P / k", "modulo GN_PERIOD_CELLS",
                   "reduces p.xy modulo GN_PERIOD in float32", "periodic: period P = (1, 0.75)",
                   f"k = ({k_x}, {k_y}) cells"):
        assert needle in header, needle
    plain = designer.export_shader(_spec(dimension=dimension), "glsl")
    assert "#define GN_PERIODIC" not in plain and "Periodic." not in plain


def test_periodic_header_says_when_the_float32_reduction_is_exact() -> None:
    # P = 1 x 0.75 (1 and 2 significant bits): n P exact for |n| < 2^22, |p| < 0.75 * 2^22
    exact = designer.export_shader(_periodic())
    assert "The reduction is exact for |p| < 3.14573e+06 units" in _header_text(exact)
    inexact = designer.export_shader(_periodic(window=[0, 0, 0.3, 0.3]))
    assert "This period is not exactly a float32" in _header_text(inexact)


def test_periodic_view_uses_the_periodic_cell_sides() -> None:
    """ShaderToy: the view centre split by split_periodic (reduced to 0 .. k - 1) and the span
    in periodic cells per axis; WebGL: the period and the sides for the page's own split."""
    window = [1e5 + 0.25, -3e4, 1e5 + 1.25, -3e4 + 0.75]  # far out, many periods
    spec = _periodic(window=window)
    params = noise_params(spec)
    assert params.period_cells is not None
    k_x, k_y = params.period_cells
    sides = (1.0 / k_x, 0.75 / k_y)
    text = designer.export_shader(spec, "shadertoy")
    centre = re.search(r"const ivec2 GN_VIEW_CENTER_CELL = ivec2\((-?\d+), (-?\d+)\);", text)
    assert centre is not None
    # centre (1e5 + 0.75, -3e4 + 0.375) = (0.75, 0.375) modulo P = (1, 0.75)
    scaled = (0.75 / sides[0], 0.375 / sides[1])
    assert (int(centre.group(1)), int(centre.group(2))) == (int(scaled[0]), int(scaled[1]))
    np.testing.assert_allclose(_floats(text, "GN_VIEW_CENTER_FRAC"),
                               [scaled[0] % 1, scaled[1] % 1], atol=1e-6)
    np.testing.assert_array_equal(_floats(text, "GN_VIEW_SPAN"), np.float32([k_x, k_y]))
    assert _floats(text, "GN_VIEW_CELL_ASPECT")[0] == np.float32(sides[1] / sides[0])
    page = designer.export_shader(spec, "webgl")
    config = re.search(r'<script type="application/json" id="gn-config">(.*?)</script>', page,
                       re.S)
    assert config is not None
    settings = json.loads(config.group(1))
    assert settings["period"] == [1.0, 0.75] and settings["periodCells"] == [k_x, k_y]
    assert settings["cellSides"] == list(sides)
    plain = json.loads(re.findall(r'id="gn-config">(.*?)</script>',
                                  designer.export_shader(_spec(), "webgl"), re.S)[0])
    cell_size = noise_params(_spec()).cell_size
    assert plain["period"] is None and plain["cellSides"] == [cell_size, cell_size]


def test_periodic_presets_export_every_target() -> None:
    for path in sorted((ROOT / "presets").glob("tileable-*.json")):
        spec = load_spec(path)
        assert spec.view.periodic
        for target in export.TARGET_NAMES:
            text = designer.export_shader(spec, target)
            assert "GN_PERIODIC" in text, (path.name, target)


# --------------------------------------------------------------------------------------------
# the shadertoy and webgl targets (text)


def test_shadertoy_export_is_a_main_image_pass() -> None:
    text = designer.export_shader(_spec(), "shadertoy")
    code = re.sub(r"//[^\n]*", "", text)
    assert "void mainImage(out vec4 fragColor, in vec2 fragCoord)" in code
    assert "const float GN_PAN_SPEED = 0.0;" in code
    for forbidden in (r"#\s*version", r"\buniform\b", r"#\s*include", r"\bvoid main\("):
        assert re.search(forbidden, code) is None, forbidden
    assert "iResolution" in code and "iTime" in code


def test_webgl_page_is_standalone_and_embeds_the_spec() -> None:
    spec = _spec(name="a </script> <!-- name")
    page = designer.export_shader(spec, "webgl")
    assert page.startswith("<!DOCTYPE html>")
    assert "{{" not in page
    assert re.search(r"(?:src|href)\s*=|https?://|\bimport\s*\(|fetch\(", page) is None
    assert page.count("</script>") == 3  # the spec, the config, the code: nothing broke out
    specs = re.search(r'<script type="application/json" id="gn-spec">(.*?)</script>', page, re.S)
    assert specs is not None and parse_spec(json.loads(specs.group(1))) == spec
    config = re.search(r'<script type="application/json" id="gn-config">(.*?)</script>', page,
                       re.S)
    assert config is not None
    settings = json.loads(config.group(1))
    assert settings["window"] == list(spec.view.window)
    assert settings["cellSize"] == noise_params(spec).cell_size
    assert settings["fragment"].startswith("#version 300 es\n")
    kept = set(re.findall(r"^uniform \w+ (\w+);", settings["fragment"], re.M))
    assert kept == {"u_view_center_cell", "u_view_center_frac", "u_resolution",
                    "u_cells_per_pixel"}
    assert "WebGL2" in page and 'getContext("webgl2"' in page


# --------------------------------------------------------------------------------------------
# write_shader and the CLI


def test_write_shader_is_atomic_and_picks_the_target_by_name(tmp_path: Path) -> None:
    spec = _spec()
    target = export.write_shader(spec, tmp_path / "noise.shadertoy.glsl")
    assert target.name == "shadertoy"
    assert "mainImage" in (tmp_path / "noise.shadertoy.glsl").read_text()
    existing = tmp_path / "keep.glsl"
    existing.write_text("old")
    with pytest.raises(ValueError):
        export.write_shader(spec, existing, "nope")
    assert existing.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.glsl", "noise.shadertoy.glsl"]


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.mark.parametrize(
    ("name", "target", "needle"),
    [
        ("wood.glsl", None, "float gn_noise(vec2 p)"),
        ("wood.shadertoy.glsl", None, "void mainImage("),
        ("wood.html", None, "<!DOCTYPE html>"),
        ("wood.frag", "shadertoy", "void mainImage("),
        ("page.txt", "webgl", "<!DOCTYPE html>"),
    ],
)
def test_cli_export_writes_each_target(
    runner: CliRunner, tmp_path: Path, name: str, target: str | None, needle: str
) -> None:
    output = tmp_path / "sub" / name
    args = ["export", str(ROOT / "presets" / "wood-grain.json"), "-o", str(output)]
    if target is not None:
        args += ["--target", target]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert needle in output.read_text()
    assert "exported 'wood-grain' as" in result.stdout
    assert output.read_text() == designer.export_shader(
        load_spec(ROOT / "presets" / "wood-grain.json"), export.target_for_path(output).name
        if target is None else target
    )


def test_cli_export_bad_input_is_one_line_exit_2_nothing_written(
    runner: CliRunner, tmp_path: Path
) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**SPEC, "kernel": {"bandwidth": -1}}))
    cases = [
        (["export", str(bad), "-o", str(tmp_path / "out" / "a.glsl")], "kernel.bandwidth"),
        (["export", str(ROOT / "presets" / "default.json"), "-o", str(tmp_path / "a.txt")],
         "cannot tell the export target"),
        (["export", str(ROOT / "presets" / "default.json"), "-o", str(tmp_path / "b.glsl"),
          "--target", "metal"], "--target"),
        (["export", str(tmp_path / "missing.json"), "-o", str(tmp_path / "c.glsl")],
         "missing.json"),
        (["export", str(ROOT / "presets" / "default.json"), "-o", str(tmp_path)], "directory"),
    ]
    for args, needle in cases:
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
        assert needle in lines[0]
    assert sorted(os.listdir(tmp_path)) == ["bad.json"]
