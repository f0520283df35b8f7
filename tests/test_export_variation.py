"""Exported shaders of designs that vary across the plane, as files (no GL): what the ``glsl``,
``shadertoy`` and ``webgl`` targets write, the CLI's and the GUI's messages, bad input.

The exported code is run against ``designer.evaluate`` in
``tests/gpu/test_gpu_export_variation.py`` (moderngl, glslangValidator) and
``tests/test_export_browser.py`` (the WebGL page in Chromium).
"""

from __future__ import annotations

import base64
import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio
import pytest
from test_variation import make, write_map
from typer.testing import CliRunner

import designer
from designer.cli import app
from designer.export import field_texture_file, write_shader
from designer.export.maps import field_texture
from designer.imageio import read_channels
from designer.params import noise_params
from designer.spec import NoiseSpec, load_spec


def _code(text: str) -> str:
    return re.sub(r"//[^\n]*", "", text)


def _write(folder: Path, data: dict[str, Any]) -> Path:
    path = folder / "varied.json"
    path.write_text(json.dumps(data))
    return path


def _image_spec(folder: Path) -> Path:
    """A rotation image (repeat) and a mask image (clamp) on region 1, a linear scale."""
    rng = np.random.default_rng(2)
    write_map(folder / "maps" / "rot.exr", rng.uniform(0, 90, (3, 4)).astype(np.float32),
              oiio.FLOAT)
    write_map(folder / "maps" / "mask.png", np.array([[0, 255], [128, 64]], np.uint8),
              oiio.UINT8)
    data = make(name="varied", variation={
        "rotation": {"image": "maps/rot.exr", "wrap": "repeat"},
        "frequency_scale": {"linear": {"from": [0, 0], "to": [3, 0], "values": [0.8, 1.2]}}})
    data["regions"][1]["mask"] = {"image": "maps/mask.png"}
    return _write(folder, data)


def _procedural_spec(folder: Path) -> Path:
    data = make(name="varied", variation={"rotation": {"vortex": {"center": [1, 1]}}})
    data["regions"][1]["mask"] = {"radial": {"center": [1.5, 1], "radius": 1, "values": [1, 0]}}
    return _write(folder, data)


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def test_glsl_with_image_fields_declares_one_texture_and_writes_it_beside(
    tmp_path: Path,
) -> None:
    spec = load_spec(_image_spec(tmp_path))
    out = tmp_path / "out"
    out.mkdir()
    write_shader(spec, out / "noise.glsl")
    assert sorted(p.name for p in out.iterdir()) == ["noise.glsl", "varied_fields.exr"]
    text = (out / "noise.glsl").read_text()
    code = _code(text)
    assert re.findall(r"\buniform\b.*", code) == ["uniform sampler2D u_field_atlas;"]
    atlas = field_texture(noise_params(spec))
    assert atlas is not None
    assert f"#define GN_FIELD_ATLAS_WIDTH {atlas.shape[1]}" in code
    assert "#define GN_PROCEDURAL_FIELDS" not in code
    assert "texelFetch(u_field_atlas" in code  # host filtering does not matter
    # the GnFields block is constants, sized to the spec (2 + regions fields)
    assert re.search(r"const ivec4 _gn_field_info\[4\] = ", code)
    assert re.search(r"\blayout\b", code) is None
    # the header says which file to bind, and how
    header = text.split("#ifndef GN_EXPORTED_NOISE")[0]
    flat = " ".join(line.removeprefix("//").strip() for line in header.splitlines())
    for needle in ("varied_fields.exr", "RG32F", "nearest filtering, no mipmaps",
                   "do not flip it", "uniform sampler2D u_field_atlas;",
                   "variation.rotation: image maps/rot.exr (repeat)",
                   "regions[1].mask: image maps/mask.png (clamp)",
                   "variation.frequency_scale: linear"):
        assert needle in flat, needle
    channels = read_channels(out / "varied_fields.exr")
    np.testing.assert_array_equal(np.stack([channels["R"], channels["G"]], -1), atlas)


def test_procedural_fields_are_code_with_no_texture_in_any_glsl_target(tmp_path: Path) -> None:
    spec = load_spec(_procedural_spec(tmp_path))
    assert field_texture_file(spec, "glsl") is None
    for target, suffix in (("glsl", ".glsl"), ("shadertoy", ".shadertoy.glsl"),
                           ("webgl", ".html")):
        path = tmp_path / "out" / f"noise{suffix}"
        path.parent.mkdir(exist_ok=True)
        write_shader(spec, path, target)
        text = path.read_text()
        if target == "webgl":
            config = json.loads(re.search(  # type: ignore[union-attr]
                r'id="gn-config">(.*?)</script>', text, re.S).group(1))
            assert config["fieldAtlas"] is None and 'id="gn-fields"' not in text
            text = config["fragment"]
        code = _code(text)
        assert "#define GN_PROCEDURAL_FIELDS" in code, target
        assert re.search(r"\bsampler\w*|u_field_atlas|texelFetch", code) is None, target
        assert "#define GN_VARY_ROTATION" in code and "#define GN_VARY_MASKS" in code
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "noise.glsl", "noise.html", "noise.shadertoy.glsl"]


def test_webgl_page_embeds_the_atlas_and_writes_nothing_beside(tmp_path: Path) -> None:
    spec = load_spec(_image_spec(tmp_path))
    out = tmp_path / "out"
    out.mkdir()
    write_shader(spec, out / "page.html")
    assert [p.name for p in out.iterdir()] == ["page.html"]
    page = (out / "page.html").read_text()
    assert re.search(r"(?:src|href)\s*=|https?://|fetch\(", page) is None
    assert page.count("</script>") == 4  # the spec, the config, the atlas, the code
    embedded = re.search(r'<script type="application/octet-stream" id="gn-fields">(.*?)</script>',
                         page, re.S)
    assert embedded is not None
    texels = np.frombuffer(base64.b64decode(embedded.group(1)), dtype="<f4")
    atlas = field_texture(noise_params(spec))
    assert atlas is not None
    np.testing.assert_array_equal(texels, atlas.ravel())
    config = json.loads(re.search(  # type: ignore[union-attr]
        r'id="gn-config">(.*?)</script>', page, re.S).group(1))
    assert config["fieldAtlas"] == {"width": atlas.shape[1], "height": atlas.shape[0],
                                    "uniform": "u_field_atlas"}
    kept = set(re.findall(r"^uniform \w+ (\w+);", config["fragment"], re.M))
    assert kept == {"u_view_center_cell", "u_view_center_frac", "u_resolution",
                    "u_cells_per_pixel", "u_field_atlas"}
    assert "gl.RG32F" in page and "texelFetch(u_field_atlas" in config["fragment"]


def test_gradient_export_of_a_varied_design(tmp_path: Path) -> None:
    spec = load_spec(_image_spec(tmp_path))
    text = designer.export_shader(spec, "glsl", gradient=True)
    assert "gn_noise_gradient(ivec2 cell, vec2 frac)" in _code(text)
    assert "uniform sampler2D u_field_atlas;" in _code(text)


def test_cli_writes_the_texture_beside_and_says_so(runner: CliRunner, tmp_path: Path) -> None:
    spec_path = _image_spec(tmp_path)
    output = tmp_path / "out" / "noise.glsl"
    result = runner.invoke(app, ["export", str(spec_path), "-o", str(output)])
    assert result.exit_code == 0, result.output
    assert sorted(os.listdir(output.parent)) == ["noise.glsl", "varied_fields.exr"]
    line = " ".join(result.stdout.split())
    assert f"exported 'varied' as glsl to {output}" in line
    assert "the field texture varied_fields.exr, to bind as u_field_atlas" in line


def test_cli_bad_varied_input_is_one_line_exit_2_nothing_written(
    runner: CliRunner, tmp_path: Path
) -> None:
    spec_path = _image_spec(tmp_path)
    blocked = tmp_path / "blocked"
    (blocked / "varied_fields.exr").mkdir(parents=True)  # the texture cannot be written
    cases = [
        ([str(spec_path), "-o", str(tmp_path / "st" / "noise.shadertoy.glsl")],
         "variation.rotation: an image field cannot be loaded by the 'shadertoy' target"),
        ([str(spec_path), "-o", str(blocked / "noise.glsl")], "varied_fields.exr"),
    ]
    for args, needle in cases:
        result = runner.invoke(app, ["export", *args])
        assert result.exit_code == 2, (args, result.output)
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
        assert needle in lines[0]
    assert sorted(os.listdir(tmp_path)) == ["blocked", "maps", "varied.json"]
    assert os.listdir(blocked) == ["varied_fields.exr"]
    assert os.listdir(blocked / "varied_fields.exr") == []


def test_gui_export_shader_names_the_texture_and_the_file_that_failed(tmp_path: Path) -> None:
    from designer.gui.actions import export_shader
    from designer.gui.session import Session
    from designer.gui.state import AppState

    spec: NoiseSpec = load_spec(_image_spec(tmp_path))
    session = Session(state=AppState.new(spec, path=None))
    assert export_shader(session, str(tmp_path / "noise.glsl"), "glsl")
    assert session.state.status == (
        f"exported glsl shader to {tmp_path / 'noise.glsl'} and its field texture "
        "varied_fields.exr beside it")
    blocked = tmp_path / "blocked"
    (blocked / "varied_fields.exr").mkdir(parents=True)
    assert not export_shader(session, str(blocked / "noise.glsl"), "glsl")
    assert session.state.status.startswith(f"refused: {blocked / 'varied_fields.exr'}: ")
    assert os.listdir(blocked) == ["varied_fields.exr"]
    assert not export_shader(session, str(tmp_path / "a.shadertoy.glsl"), "shadertoy")
    assert "an image field cannot be loaded by the 'shadertoy' target" in session.state.status
