"""Exported shaders of designs that vary across the plane (spec version 4 ``variation`` and
region masks), run for real against ``designer.evaluate``.

- ``glsl``: compiled in a fresh moderngl context at ``#version 330`` and 430 with a harness of
  this module's own; the field atlas is bound as ``u_field_atlas`` from the texture the export
  wrote beside the file (``<stem>_fields.exr``, read back with OpenImageIO as any user would:
  RG float32, rows in file order, nearest, no mipmaps). Procedural fields (vortex rotation,
  linear mask, radial frequency scale), image fields (a repeating rotation image and a
  clamped mask image), a periodic spec with a repeating image, an animated varied spec and
  the gradient (``gn_noise_gradient``).
- ``shadertoy``: the procedural design inside ShaderToy's prelude, drawn and compared with the
  CPU render, and validated as GLSL ES 3.00 by glslangValidator (as is the ``glsl`` export with
  its sampler).

Tolerance: the contract's 1e-3 (units of sigma) on every point for the cell forms (measured
~1e-5: the fields are read at the impulse's float32 position, as in the renderer); the point
forms by the rule of tests/gpu/test_gpu_export.py. Far from the origin (x ~ 1e5): the cell
forms of the procedural and the periodic designs (whose impulse positions wrap into the
period), of clamped images and of repeating images on a non-periodic spec (read at exact pixel
coordinates: lib/field_images.glsl's ``_gn_field_cell_pixel``).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import OpenImageIO as oiio
import pytest
from export_targets import split_points
from glsl_harness import (
    assert_levels_close,
    cpu_levels,
    draw_points,
    draw_shadertoy,
    shadertoy_fragment,
    validate,
)
from numpy.typing import NDArray

import designer
from designer.export import field_texture_file, write_shader
from designer.imageio import read_channels
from designer.params import noise_params
from designer.spec import NoiseSpec, load_spec

TOLERANCE = 1e-3
SIDE = 40  # points per side of each grid
FAR = (1.0e5 + 0.123, -3.0e4 + 0.456)

# point k = pixel (k % SIDE, k / SIDE); outputs (cell form, point form, extra) where extra is
# the time form or a gradient component, per case
_FRAGMENT = """
uniform isampler2D t_cell;
uniform sampler2D t_frac;
uniform sampler2D t_position;
uniform float u_t;
layout(location = 0) out vec4 o_noise;
void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    ivec2 cell = texelFetch(t_cell, texel, 0).xy;
    vec2 frac = texelFetch(t_frac, texel, 0).xy;
    vec2 p = texelFetch(t_position, texel, 0).xy;
    o_noise = OUTPUT;
}
"""
_STILL = "vec4(gn_noise(cell, frac), gn_noise(p), 0.0, 1.0)"
_TIMED = "vec4(gn_noise(cell, frac, u_t), gn_noise(p, u_t), 0.0, 1.0)"
_GRADIENT = "vec4(gn_noise_gradient(cell, frac), 1.0)"


def _code(text: str) -> str:
    return re.sub(r"//[^\n]*", "", text)


def _base(name: str, **changes: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "format": "gabor-noise-spec",
        "version": 4,
        "name": name,
        "seed": 11,
        "kernel": {"bandwidth": 9.0, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [
            {"frequency": [14, 14], "orientation": [0, 0]},
            {"frequency": [6, 9], "orientation": [0, 360], "weight": 0.7},
        ],
        "colormap": {"name": "viridis"},
        "view": {"window": [0, 0, 1, 1]},
    }
    data.update(changes)
    return data


def _procedural(name: str = "varied procedural") -> dict[str, Any]:
    data = _base(
        name,
        variation={
            "rotation": {"vortex": {"center": [0.45, 0.55]}},
            "frequency_scale": {
                "radial": {"center": [0.5, 0.5], "radius": 0.6, "values": [0.7, 1.3]}
            },
        },
    )
    data["regions"][1]["mask"] = {"linear": {"from": [0.1, 0.0], "to": [0.9, 0.0],
                                             "values": [0.0, 1.0]}}
    return data


def _write_map(path: Path, pixels: NDArray[Any], pixel_type: Any) -> None:
    array = pixels if pixels.ndim == 3 else pixels[:, :, None]
    height, width, channels = array.shape
    path.parent.mkdir(parents=True, exist_ok=True)
    out = oiio.ImageOutput.create(str(path))
    assert out is not None
    assert out.open(str(path), oiio.ImageSpec(width, height, channels, pixel_type))
    assert out.write_image(np.ascontiguousarray(array))
    out.close()


def _load(folder: Path, data: dict[str, Any]) -> NoiseSpec:
    path = folder / "spec.json"
    path.write_text(json.dumps(data))
    return load_spec(path)


def _images(folder: Path, rotation_wrap: str = "repeat") -> NoiseSpec:
    """An image rotation (float degrees, repeating, a window smaller than the view) and an
    8-bit mask (clamped) on region 0."""
    rng = np.random.default_rng(3)
    _write_map(folder / "maps" / "rotation.exr",
               rng.uniform(-90, 90, (5, 7)).astype(np.float32), oiio.FLOAT)
    _write_map(folder / "maps" / "mask.png",
               np.array([[0, 255, 40], [255, 128, 200], [10, 255, 90]], np.uint8), oiio.UINT8)
    data = _base("varied images", variation={"rotation": {
        "image": "maps/rotation.exr", "window": [0.1, 0.2, 0.6, 0.7], "wrap": rotation_wrap}})
    data["regions"][0]["mask"] = {"image": "maps/mask.png", "window": [0.2, 0.1, 0.9, 0.8]}
    return _load(folder, data)


def _periodic(folder: Path) -> NoiseSpec:
    """Periodic (P = (1, 0.75)) with a repeating rotation image whose window is the period."""
    rng = np.random.default_rng(4)
    _write_map(folder / "maps" / "flow.exr",
               rng.uniform(0, 180, (6, 8)).astype(np.float32), oiio.FLOAT)
    data = _base("varied periodic", view={"window": [0, 0, 1, 0.75], "periodic": True},
                 variation={"rotation": {"image": "maps/flow.exr", "wrap": "repeat",
                                         "window": [0, 0, 1, 0.75]}})
    return _load(folder, data)


def _grid(spec: NoiseSpec, origin: tuple[float, float] | None = None) -> NDArray[np.float64]:
    """SIDE x SIDE jittered points over the spec's window (or a window of its size at
    ``origin``), a margin beyond it on every side so that clamp and repeat are crossed."""
    x0, y0, x1, y1 = spec.view.window
    if origin is not None:
        x0, y0, x1, y1 = origin[0], origin[1], origin[0] + x1 - x0, origin[1] + y1 - y0
    margin = 0.15 * (x1 - x0)
    u = (np.arange(SIDE) + 0.5) / SIDE
    xs, ys = np.meshgrid(x0 - margin + u * (x1 - x0 + 2 * margin),
                         y0 - margin + u * (y1 - y0 + 2 * margin))
    points = np.column_stack([xs.ravel(), ys.ravel()])
    rng = np.random.default_rng(9)
    return points + rng.uniform(-0.3, 0.3, points.shape) * (x1 - x0) / SIDE


def _written(spec: NoiseSpec, folder: Path) -> tuple[str, NDArray[np.float32] | None]:
    """Export ``spec`` with ``write_shader`` into ``folder``: the GLSL text and the field
    atlas read back from the texture file written beside it (None when there is none)."""
    path = folder / "noise.glsl"
    write_shader(spec, path, "glsl")
    texture = field_texture_file(spec, "glsl")
    if texture is None:
        assert [p.name for p in folder.iterdir() if p.name.endswith("_fields.exr")] == []
        return path.read_text(), None
    channels = read_channels(folder / texture)
    atlas = np.stack([channels["R"], channels["G"]], axis=-1).astype(np.float32)
    return path.read_text(), atlas


def _run(
    ctx: moderngl.Context,
    spec: NoiseSpec,
    exported: str,
    atlas: NDArray[np.float32] | None,
    points: NDArray[np.float64],
    output: str = _STILL,
    version: str = "330",
    t: float = 0.0,
) -> NDArray[np.float32]:
    """The harness's four outputs at ``points``, shape (N, 4)."""
    cells, fracs = split_points(spec, points)
    (values,) = draw_points(
        ctx,
        version,
        exported + _FRAGMENT.replace("OUTPUT", output),
        {
            "t_cell": cells.astype(np.int32),
            "t_frac": fracs,
            "t_position": points.astype(np.float32),
        },
        SIDE,
        uniforms={"u_t": t},
        # RG32F, rows in file order (row 0 = the file's first scanline)
        images=None if atlas is None else {"u_field_atlas": atlas},
    )
    return values


def _check(spec: NoiseSpec, values: NDArray[np.float32], points: NDArray[np.float64],
           label: str, point_form: bool = True, time: float = 0.0) -> None:
    """Cell form within 1e-3 of evaluate; point form (float32 p) by the point-form rule."""
    expected = designer.evaluate(spec, points, time=time)
    cell_error = float(np.max(np.abs(values[:, 0] - expected)))
    print(f"{label}: cell form {cell_error:.2e}")
    assert 0.4 < float(np.std(expected)) < 1.6  # a real noise
    assert cell_error <= TOLERANCE
    if not point_form:
        return
    seen = points.astype(np.float32).astype(np.float64)
    error = np.abs(values[:, 1] - designer.evaluate(spec, seen, time=time))
    edge_step = spec.kernel.truncation / noise_params(spec).sigma
    print(f"{label}: point form median {np.median(error):.2e}, max {error.max():.2e}")
    assert float(np.median(error)) < 1e-4
    assert float(np.mean(error <= TOLERANCE)) >= 0.995
    assert float(error.max()) <= 2 * edge_step + TOLERANCE


# --------------------------------------------------------------------------------------------
# glsl


@pytest.mark.gl
@pytest.mark.parametrize("version", ["330", "430"])
def test_procedural_fields_export_as_code_and_match_evaluate(
    fresh_context: moderngl.Context, tmp_path: Path, version: str
) -> None:
    """Vortex rotation, radial frequency scale, linear mask: no texture is written or declared;
    near the window and 1e5 units out (where the fields are flat: clamped ramps, the vortex's
    angle nearly constant)."""
    spec = _load(tmp_path, _procedural())
    exported, atlas = _written(spec, tmp_path)
    assert atlas is None and re.search(r"\bsampler", _code(exported)) is None
    points = _grid(spec)
    _check(spec, _run(fresh_context, spec, exported, None, points, version=version), points,
           f"procedural #version {version}")
    far = _grid(spec, FAR)
    _check(spec, _run(fresh_context, spec, exported, None, far, version=version), far,
           "procedural far", point_form=False)


@pytest.mark.gl
@pytest.mark.parametrize("version", ["330", "430"])
def test_image_fields_read_from_the_written_texture_match_evaluate(
    fresh_context: moderngl.Context, tmp_path: Path, version: str
) -> None:
    spec = _images(tmp_path)
    exported, atlas = _written(spec, tmp_path)
    assert atlas is not None
    assert re.findall(r"\buniform\b.*", _code(exported)) == ["uniform sampler2D u_field_atlas;"]
    assert "varied-images_fields.exr" in exported.split("#ifndef GN_EXPORTED_NOISE")[0]
    points = _grid(spec)
    values = _run(fresh_context, spec, exported, atlas, points, version=version)
    _check(spec, values, points, f"images #version {version}")
    # the texture matters: without it bound (all texels 0) the noise is another one
    blank = _run(fresh_context, spec, exported, np.zeros_like(atlas), points, version=version)
    assert float(np.max(np.abs(blank[:, 0] - values[:, 0]))) > 0.5


@pytest.mark.gl
def test_clamped_image_fields_are_exact_far_from_the_origin(
    fresh_context: moderngl.Context, tmp_path: Path
) -> None:
    """1e5 units out a clamped image holds its edge texels, read exactly."""
    spec = _images(tmp_path, rotation_wrap="clamp")
    exported, atlas = _written(spec, tmp_path)
    far = _grid(spec, FAR)
    _check(spec, _run(fresh_context, spec, exported, atlas, far), far, "clamped images far",
           point_form=False)


@pytest.mark.gl
def test_repeating_image_fields_are_exact_far_from_the_origin(
    fresh_context: moderngl.Context, tmp_path: Path
) -> None:
    """1e5 units out on a non-periodic spec a repeating rotation image still varies; it is read
    at exact pixel coordinates (cell k mod N in int32 pieces), not at the float32 impulse
    position (which was off by ~1e-2 units there)."""
    spec = _images(tmp_path)
    exported, atlas = _written(spec, tmp_path)
    far = _grid(spec, FAR)
    _check(spec, _run(fresh_context, spec, exported, atlas, far), far, "repeating images far",
           point_form=False)


@pytest.mark.gl
def test_periodic_spec_with_a_repeating_image_matches_evaluate_and_far_out(
    fresh_context: moderngl.Context, tmp_path: Path
) -> None:
    spec = _periodic(tmp_path)
    exported, atlas = _written(spec, tmp_path)
    assert atlas is not None
    points = _grid(spec)
    _check(spec, _run(fresh_context, spec, exported, atlas, points), points, "periodic")
    far = _grid(spec, (1.0e5, -1.0e5 * 0.75))  # 1e5 periods out
    _check(spec, _run(fresh_context, spec, exported, atlas, far), far, "periodic far",
           point_form=False)


@pytest.mark.gl
def test_animated_varied_spec_matches_evaluate_at_a_time(
    fresh_context: moderngl.Context, tmp_path: Path
) -> None:
    data = _procedural("varied animated")
    data["animation"] = {"phase_speed": 1.5, "drift": [0.2, -0.1]}
    spec = _load(tmp_path, data)
    exported, atlas = _written(spec, tmp_path)
    points = _grid(spec)
    values = _run(fresh_context, spec, exported, atlas, points, output=_TIMED, t=0.8)
    _check(spec, values, points, "animated t = 0.8", time=0.8)


@pytest.mark.gl
def test_gradient_export_with_image_fields_matches_evaluate(
    fresh_context: moderngl.Context, tmp_path: Path
) -> None:
    """``gn_noise_gradient`` of a varied design: the fields are read at the impulses, so each
    kernel's derivative is the plain one (value 1e-3; gradient 1e-3 per unit of its scale)."""
    spec = _images(tmp_path)
    _, atlas = _written(spec, tmp_path)
    exported = designer.export_shader(spec, "glsl", gradient=True)
    points = _grid(spec)[::4]
    values = _run(fresh_context, spec, exported, atlas, points, output=_GRADIENT)
    expected = designer.evaluate(spec, points, gradient=True)
    scale = float(np.max(np.abs(expected[:, 1:])))
    error = np.abs(values[:, :3] - expected)
    print(f"gradient: value {error[:, 0].max():.2e}, slope {error[:, 1:].max() / scale:.2e}")
    assert float(error[:, 0].max()) <= TOLERANCE
    assert float(error[:, 1:].max()) <= TOLERANCE * scale


@pytest.mark.gl
def test_gpu_evaluate_reads_the_fields_as_the_export(
    fresh_context: moderngl.Context, tmp_path: Path
) -> None:
    """``designer.material.gpu_values.gpu_evaluate`` (displacement's GPU path) runs the
    gradient export with its field atlas bound: the same values as evaluate."""
    from designer.material.gpu_values import gpu_evaluate

    spec = _images(tmp_path)
    points = _grid(spec)[::4]
    values = gpu_evaluate(fresh_context, spec, points)
    expected = designer.evaluate(spec, points, gradient=True)
    error = np.abs(values - expected)
    print(f"gpu_evaluate: value {error[:, 0].max():.2e}, slope {error[:, 1:].max():.2e}")
    assert float(error[:, 0].max()) <= TOLERANCE
    assert float(error[:, 1:].max()) <= TOLERANCE * float(np.max(np.abs(expected[:, 1:])))


# --------------------------------------------------------------------------------------------
# shadertoy and glslangValidator


@pytest.mark.gl
def test_shadertoy_draws_procedural_fields_as_the_render(
    fresh_context: moderngl.Context, tmp_path: Path
) -> None:
    spec = _load(tmp_path, _procedural())
    fragment = shadertoy_fragment(spec)
    assert re.search(r"\bsampler2D\b(?! iChannel)|u_field_atlas", _code(fragment)) is None
    size = (96, 96)
    shown = draw_shadertoy(fresh_context, fragment, size, time=0.0)
    assert_levels_close(shown, cpu_levels(spec, size))


def test_varied_exports_validate_as_glsl_330_es_300_and_shadertoy(tmp_path: Path) -> None:
    procedural = _load(tmp_path, _procedural())
    images = _images(tmp_path)
    main = ("out vec4 o_colour;\nvoid main() { o_colour = vec4(gn_noise(gl_FragCoord.xy) + "
            "gn_noise(ivec2(3, -4), vec2(0.25)), gn_noise_colormap(gl_FragCoord.xy)); }\n")
    for spec in (procedural, images):
        exported = designer.export_shader(spec, "glsl")
        for header in ("#version 330\n", "#version 300 es\nprecision highp float;\n"):
            validate(tmp_path, header + exported + main,
                      f"{spec.name.replace(' ', '-')}-{header.split()[1]}")
    validate(tmp_path, shadertoy_fragment(procedural), "shadertoy-procedural")
