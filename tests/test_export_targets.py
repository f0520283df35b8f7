"""The ``wgsl``, ``osl`` and ``mtlx`` exports run by real implementations, and the text of every
target emitted from the noise's one description (``hlsl``, ``wgsl``, ``osl``, ``mtlx``).

- WGSL: validated (naga) and run as a compute shader by wgpu (wgpu-py) on Mesa's lavapipe
  (a software Vulkan: Debian ``mesa-vulkan-drivers``); the storage buffer read back.
- The HLSL run is in tests/gpu/test_gpu_export_targets.py (it needs the GL context).

Each compared with ``designer.evaluate`` near the view and, for the cell form, at x ~ 1e5
(tests/export_targets.py). A missing tool skips (a failure under CI, tests/ci_guard.py).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from export_targets import (
    ANIMATIONS,
    CELL_AND_POINT_ARGS,
    FAR_ORIGIN,
    SPECS,
    VARIED,
    check_against_evaluate,
    check_outputs,
    frames_of,
    grid_points,
    make_animated_spec,
    make_spec,
    make_varied_spec,
    mtlx_function,
    random_normals,
    read_atlas,
    require_tool,
    split_points,
    srgb_encode,
    write_into,
)
from numpy.typing import NDArray
from typer.testing import CliRunner

import designer
from designer.cli import app
from designer.export import (
    companion_files,
    default_filename,
    field_texture_file,
    target_for_path,
    write_shader,
)
from designer.export.ir import EMITTERS, PUBLIC_NAMES, emit, noise_module
from designer.export.ir.nodes import Module, literal
from designer.export.mtlx import node_name
from designer.export.osl import SHADER_MARKER
from designer.export.shading import emitted_code
from designer.export.uniforms import cell_sides
from designer.export.wgsl import FIELD_ATLAS_BINDING, FIELD_ATLAS_GROUP
from designer.params import noise_params, split_axis
from designer.spec import NoiseSpec, load_spec

ROOT = Path(__file__).resolve().parent.parent

# --------------------------------------------------------------------------------------------
# WGSL: wgpu on lavapipe

_WGSL_HARNESS = """
@group(0) @binding(0) var<storage, read> g_cells: array<vec4<i32>>;
@group(0) @binding(1) var<storage, read> g_fracs: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> g_points: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> g_normals: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> g_result: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    let cell = g_cells[i];
    let frac = g_fracs[i];
    let p = g_points[i];
    let n = g_normals[i];
    g_result[2u * i] = vec4<f32>(gn_noise_cell(CELL_ARGS), gn_noise(POINT_ARGS), 0.0, 0.0);
    g_result[2u * i + 1u] = vec4<f32>(gn_noise_colormap_cell(CELL_ARGS), 0.0);
}
"""


@pytest.fixture(scope="module")
def wgpu_device() -> object:
    """A wgpu device on a software adapter (lavapipe), or a skip (a failure under CI)."""
    wgpu = pytest.importorskip("wgpu")
    try:
        adapter = wgpu.gpu.request_adapter_sync(power_preference="low-power")
    except Exception as error:  # no Vulkan driver
        pytest.skip(f"no WebGPU adapter (Debian mesa-vulkan-drivers): {error}")
    print(f"wgpu adapter: {adapter.info['device']} ({adapter.info['backend_type']})")
    return adapter.request_device_sync()


def run_wgsl(
    device: object,
    spec: NoiseSpec,
    points: NDArray[np.float64],
    normals: NDArray[np.float64] | None,
    plane: bool = False,
    time: float | None = None,
    written: Path | None = None,
) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
    """(cell form, point form, colour of the cell form) computed by the exported WGSL; with
    ``plane``, ``gn_noise_plane(cell.xy, frac.xy)`` in place of the cell form; with ``time``
    (an animated spec), the time forms ``gn_*_t(..., t)`` at that frame. ``written``: the
    export as ``write_shader`` wrote it, its field atlas (image fields) read from the file
    beside it and bound where its header says."""
    import wgpu

    cell_args, point_args = CELL_AND_POINT_ARGS[spec.dimension]
    harness = _WGSL_HARNESS
    if plane:
        harness = harness.replace("gn_noise_cell(CELL_ARGS)", "gn_noise_plane(cell.xy, frac.xy)")
    if time is not None:
        frame = f"{float(np.float32(time))!r}"
        for name in ("gn_noise_cell", "gn_noise", "gn_noise_colormap_cell", "gn_noise_plane"):
            harness = re.sub(rf"\b{name}\(([^()]*)\)", rf"{name}_t(\1, {frame})", harness)
    exported = designer.export_shader(spec, "wgsl") if written is None else written.read_text()
    source = exported + harness.replace("CELL_ARGS", cell_args).replace("POINT_ARGS", point_args)
    count = len(points)
    padded = -(-count // 64) * 64
    cells, fracs = split_points(spec, points)

    def table(data: NDArray[np.generic], dtype: type) -> NDArray[np.generic]:
        out = np.zeros((padded, 4), dtype=dtype)
        out[:count, : data.shape[1]] = data
        return out

    normal_data = np.tile([0.0, 0.0, 1.0], (count, 1)) if normals is None else normals
    inputs = [
        table(cells.astype(np.int32), np.int32),
        table(fracs, np.float32),
        table(points.astype(np.float32), np.float32),
        table(normal_data.astype(np.float32), np.float32),
    ]
    assert isinstance(device, wgpu.GPUDevice)
    module = device.create_shader_module(code=source)
    usage = wgpu.BufferUsage.STORAGE
    buffers = [
        device.create_buffer_with_data(data=array.tobytes(), usage=usage) for array in inputs
    ]
    result = device.create_buffer(size=padded * 32, usage=usage | wgpu.BufferUsage.COPY_SRC)
    buffers.append(result)
    pipeline = device.create_compute_pipeline(
        layout="auto", compute={"module": module, "entry_point": "main"}
    )
    bind_group = device.create_bind_group(
        layout=pipeline.get_bind_group_layout(0),
        entries=[
            {"binding": i, "resource": {"buffer": b, "offset": 0, "size": b.size}}
            for i, b in enumerate(buffers)
        ],
    )
    texture_name = field_texture_file(spec, "wgsl")
    atlas_group = None
    if texture_name is not None:
        assert written is not None, "an export with image fields runs from its written files"
        atlas = read_atlas(written.parent / texture_name)
        texture = device.create_texture(
            size=(atlas.shape[1], atlas.shape[0], 1),
            format=wgpu.TextureFormat.rg32float,
            usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
        )
        device.queue.write_texture(
            {"texture": texture},
            atlas.tobytes(),
            {"bytes_per_row": atlas.shape[1] * 8, "rows_per_image": atlas.shape[0]},
            (atlas.shape[1], atlas.shape[0], 1),
        )
        assert f"@group({FIELD_ATLAS_GROUP}) @binding({FIELD_ATLAS_BINDING}) var u_field_atlas" in (
            exported
        )
        atlas_group = device.create_bind_group(
            layout=pipeline.get_bind_group_layout(FIELD_ATLAS_GROUP),
            entries=[{"binding": FIELD_ATLAS_BINDING, "resource": texture.create_view()}],
        )
    encoder = device.create_command_encoder()
    compute = encoder.begin_compute_pass()
    compute.set_pipeline(pipeline)
    compute.set_bind_group(0, bind_group)
    if atlas_group is not None:
        compute.set_bind_group(FIELD_ATLAS_GROUP, atlas_group)
    compute.dispatch_workgroups(padded // 64)
    compute.end()
    device.queue.submit([encoder.finish()])
    out = np.frombuffer(device.queue.read_buffer(result), np.float32).reshape(padded, 2, 4)
    out = out[:count]
    return out[:, 0, 0], out[:, 0, 1], out[:, 1, :3]


@pytest.mark.parametrize("far", [False, True], ids=["near", "far"])
@pytest.mark.parametrize("name", list(SPECS))
def test_exported_wgsl_runs_on_wgpu_and_matches_evaluate(
    wgpu_device: object, name: str, far: bool
) -> None:
    spec = make_spec(name)
    points = grid_points(spec, far)
    normals = random_normals(spec, len(points))
    outputs = run_wgsl(wgpu_device, spec, points, normals)
    check_outputs(spec, points, normals, f"wgsl {name}", outputs, far)


@pytest.mark.parametrize("far", [False, True], ids=["near", "far"])
@pytest.mark.parametrize("name", list(VARIED))
def test_exported_wgsl_of_a_varied_design_matches_evaluate(
    wgpu_device: object, tmp_path: Path, name: str, far: bool
) -> None:
    """Variation across the plane (procedural fields as code; image fields read from the
    field atlas written beside the file, bound as its header says)."""
    spec = make_varied_spec(name, tmp_path)
    written = write_into(spec, tmp_path, "wgsl")
    points = grid_points(spec, far)
    outputs = run_wgsl(wgpu_device, spec, points, None, written=written)
    check_outputs(spec, points, None, f"wgsl {name}", outputs, far)


@pytest.mark.parametrize("far", [False, True], ids=["near", "far"])
def test_exported_wgsl_of_a_varied_animated_design_matches_evaluate_at_time(
    wgpu_device: object, tmp_path: Path, far: bool
) -> None:
    """Image fields and a drift without a loop together: the time forms take the field atlas
    after ``t`` where a language passes it (OSL, GLSL); the impulses read their fields where
    they are, in the drifting noise's own frame."""
    make_varied_spec("varied-image", tmp_path)  # its maps and spec file
    data = json.loads((tmp_path / "varied-image.json").read_text())
    data["animation"] = {"phase_speed": 1.0, "drift": [0.05, 0.02]}
    (tmp_path / "varied-image.json").write_text(json.dumps(data))
    spec = load_spec(tmp_path / "varied-image.json")
    written = write_into(spec, tmp_path, "wgsl")
    osl = designer.export_shader(spec, "osl")
    assert "gn_noise_t(point(p[0], p[1], 0.0), Time, FieldAtlas)" in osl
    points = grid_points(spec, far)
    for time in (0.37, 1234.5):
        outputs = run_wgsl(wgpu_device, spec, points, None, time=time, written=written)
        check_outputs(spec, points, None, "wgsl varied-image drift", outputs, far, time)


@pytest.mark.parametrize("far", [False, True], ids=["near", "far"])
@pytest.mark.parametrize("name", list(ANIMATIONS))
def test_exported_wgsl_time_forms_match_evaluate_at_time(
    wgpu_device: object, name: str, far: bool
) -> None:
    """``gn_noise_t(p, t)`` and the other time forms of an animated spec against
    ``evaluate(..., time=t)`` at a few frames (0 is the still noise)."""
    spec = make_animated_spec(name)
    points = grid_points(spec, far)
    normals = random_normals(spec, len(points))
    for time in frames_of(spec):
        outputs = run_wgsl(wgpu_device, spec, points, normals, time=time)
        check_outputs(spec, points, normals, f"wgsl {name}", outputs, far, time)


@pytest.mark.parametrize("name", ["2d", "solid", "surface", "periodic-solid"])
def test_exported_plane_form_is_n_on_the_view_plane(wgpu_device: object, name: str) -> None:
    """``gn_noise_plane(cell, frac)``: n at (x, y, view.z) (3D: normal +z), the cell form of
    the view plane that the ShaderToy and WebGL views call."""
    spec = make_spec(name)
    points = grid_points(spec)[:, :2]
    by_plane, _, _ = run_wgsl(wgpu_device, spec, points, None, plane=True)
    seen = points
    if spec.dimension != "2d":
        seen = np.column_stack([points, np.full(len(points), spec.view.z)])
    normals = np.tile([0.0, 0.0, 1.0], (len(seen), 1)) if spec.dimension == "surface" else None
    check_against_evaluate(spec, seen, normals, f"wgsl plane {name}", by_cell=by_plane)


# --------------------------------------------------------------------------------------------
# OSL: Blender's Cycles (the bpy wheel in .venv-bpy, `make bpy-env`)

BLENDER_SCRIPT = ROOT / "tests" / "blender_osl.py"
OSL_SIZE = 24  # pixels per side of each render

# The cell form far out: a harness shader in place of gabor_designer (same functions above
# it). The plane lies near the origin; its point P becomes the cell offset floor(P / side)
# and frac P / side - floor, added to the far cell (CellX, CellY, CellZ) as integers.
_OSL_HARNESS = """shader gn_harness(
    point Position = P,
    int Mode = 0,
    int CellX = 0,
    int CellY = 0,
    int CellZ = 0,
    float InvSideX = 1,
    float InvSideY = 1,
    float FracZ = 0,
    output color Out = 0)
{
    float sx = Position[0] * InvSideX;
    float sy = Position[1] * InvSideY;
    float bx = floor(sx);
    float by = floor(sy);
    float fx = sx - bx;
    float fy = sy - by;
    float n = CALL;
    Out = Mode == 0 ? color(n, fx, fy) : color(bx, by, 0);
}
"""

_OSL_CALLS = {
    "2d": "gn_noise_cell(CellX + (int)bx, CellY + (int)by, point(fx, fy, 0))",
    "solid": "gn_noise_cell(CellX + (int)bx, CellY + (int)by, CellZ, point(fx, fy, FracZ))",
    "surface": "gn_noise_cell(CellX + (int)bx, CellY + (int)by, CellZ, point(fx, fy, FracZ), "
    "vector(0.3, -0.5, 0.8))",
}


def bpy_python() -> Path:
    """The Blender environment's Python, or a skip (a failure under CI)."""
    python = Path(os.environ.get("GN_BPY_PYTHON", ROOT / ".venv-bpy" / "bin" / "python"))
    if not python.exists():
        pytest.skip(f"{python} missing: `make bpy-env` makes the Blender (bpy) environment")
    return python


def read_exr(path: Path) -> NDArray[np.float32]:
    """An EXR's RGB as float32, shape (H, W, 3)."""
    import OpenImageIO as oiio

    pixels = oiio.ImageBuf(str(path)).get_pixels(oiio.FLOAT)
    assert pixels is not None and pixels.ndim == 3, f"{path}: unreadable"
    return np.asarray(pixels[..., :3], dtype=np.float32)


def render_osl(renders: list[dict[str, Any]], folder: Path) -> list[NDArray[np.float32]]:
    """Render with Cycles (tests/blender_osl.py in the bpy environment); the EXRs' pixels."""
    for index, render in enumerate(renders):
        render.setdefault("size", OSL_SIZE)
        render["output"] = str(folder / f"render{index}.exr")
    job = folder / "job.json"
    job.write_text(json.dumps({"renders": renders}))
    run = subprocess.run(
        [str(bpy_python()), str(BLENDER_SCRIPT), str(job)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return [read_exr(Path(render["output"])) for render in renders]


def osl_view(spec: NoiseSpec, source: Path, tilted: bool = True) -> dict[str, Any]:
    """A render of the shader ``source`` over the spec's window (a square of its larger side)
    at ``view.z``; a surface spec's plane tilted by 25 degrees (so that its normal varies)
    unless not ``tilted``."""
    x0, y0, x1, y1 = spec.view.window
    return {
        "osl": str(source),
        "center": [0.5 * (x0 + x1), 0.5 * (y0 + y1)],
        "span": max(x1 - x0, y1 - y0),
        "z": spec.view.z,
        "tilt": 25.0 if tilted and spec.dimension == "surface" else 0.0,
    }


def socket_view(spec: NoiseSpec, source: Path, socket: str, **changes: Any) -> dict[str, Any]:
    """A render of the output ``socket`` of the harness shader ``source`` over the spec's
    window, the plane not tilted; ``changes`` to the render's settings."""
    return {**osl_view(spec, source, tilted=False), "emission": "named", "socket": socket,
            **changes}


def shaded_points(
    spec: NoiseSpec,
    value_position: NDArray[np.float32],
    position_normal: NDArray[np.float32] | None,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """(points, normals) that Cycles shaded, from the renders ``value_position`` (n, P.x, P.y)
    and ``position_normal`` (P.z, N.x, N.y; needed for 3D specs): read back in float32."""
    xy = value_position[..., 1:].reshape(-1, 2).astype(np.float64)
    if position_normal is None:
        assert spec.dimension == "2d"
        return xy, None
    z_nx_ny = position_normal.reshape(-1, 3).astype(np.float64)
    points = xy if spec.dims == 2 else np.column_stack([xy, z_nx_ny[:, 0]])
    normals = None
    if spec.dimension == "surface":
        nx, ny = z_nx_ny[:, 1], z_nx_ny[:, 2]
        normals = np.column_stack([nx, ny, np.sqrt(np.clip(1.0 - nx**2 - ny**2, 0.0, 1.0))])
    return points, normals


@dataclass(frozen=True)
class FarHarness:
    """The cell form far out, rendered by Cycles: a harness shader (in place of
    ``gabor_designer``, the same functions above it) on a plane near the origin whose point P
    becomes the cell offset floor(P / side) and the fraction, added to the far cell (CellX,
    CellY, CellZ) of :data:`FAR_ORIGIN` as integers."""

    view: dict[str, Any]
    params: dict[str, Any]
    far_cell: NDArray[np.int64]
    sides: tuple[float, ...]
    depth: float | None

    def renders(self, **params: Any) -> list[dict[str, Any]]:
        """The two renders: (n, frac x, frac y) and the cell offset, with ``params`` too."""
        return [
            {**self.view, "params": {**self.params, **params, "Mode": mode}} for mode in (0, 1)
        ]

    def points(
        self, spec: NoiseSpec, far_value: NDArray[np.float32], far_cell: NDArray[np.float32]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        """(points, normals) of the two renders: (far cell + offset + frac) * side."""
        fracs = far_value[..., 1:].reshape(-1, 2).astype(np.float64)
        offsets = far_cell[..., :2].reshape(-1, 2).astype(np.float64)
        assert np.all(offsets == np.round(offsets)) and np.all((fracs >= 0) & (fracs < 1))
        points = (self.far_cell + offsets + fracs) * np.array(self.sides)
        if self.depth is not None:
            points = np.column_stack([points, np.full(len(points), self.depth)])
        normals = None
        if spec.dimension == "surface":
            normals = np.tile([0.3, -0.5, 0.8], (len(points), 1))
        return points, normals


def far_harness(
    spec: NoiseSpec, exported: str, template: str, call: str, folder: Path
) -> FarHarness:
    """Write ``folder/harness.osl``: the functions of ``exported`` and the shader
    ``template`` calling ``call`` (``CALL``); the renders of it around :data:`FAR_ORIGIN`."""
    params = noise_params(spec)
    sides = cell_sides(params)
    far_cells, _ = split_points(spec, np.array([FAR_ORIGIN[: params.dims]]))
    depth_cells, depth_fracs = (
        split_axis(params, 2, np.array([FAR_ORIGIN[2]]))
        if params.dims == 3
        else (np.zeros(1, np.int64), np.zeros(1, np.float32))
    )
    harness = folder / "harness.osl"
    harness.write_text(
        exported[: exported.index(SHADER_MARKER)] + template.replace("CALL", call)
    )
    span = osl_view(spec, harness)["span"]
    depth = None
    if params.dims == 3:
        depth = (float(depth_cells[0]) + float(depth_fracs[0])) * params.axis_cell_size(2)
    return FarHarness(
        view={
            "osl": str(harness),
            "center": [1.0 + 0.5 * span, 1.0 + 0.5 * span],
            "span": span,
            "z": 0.0,
            "emission": "out",
        },
        params={
            "CellX": int(far_cells[0, 0]),
            "CellY": int(far_cells[0, 1]),
            "CellZ": int(depth_cells[0]),
            "InvSideX": 1.0 / sides[0],
            "InvSideY": 1.0 / sides[1],
            "FracZ": float(depth_fracs[0]),
        },
        far_cell=far_cells[0, :2],
        sides=tuple(sides),
        depth=depth,
    )


@pytest.mark.parametrize("name", list(SPECS))
def test_exported_osl_renders_in_cycles_and_matches_evaluate(tmp_path: Path, name: str) -> None:
    """The exported ``gabor_designer`` shader as is (Value and Color at Position = P), and the
    cell form 1e5 units out through a harness shader, rendered by Cycles."""
    spec = make_spec(name)
    exported = designer.export_shader(spec, "osl")
    assert exported.count(SHADER_MARKER) == 1
    source = tmp_path / "exported.osl"
    source.write_text(exported)
    view = osl_view(spec, source)
    far = far_harness(spec, exported, _OSL_HARNESS, _OSL_CALLS[spec.dimension], tmp_path)
    value_position, position_normal, colour, far_value, far_cell, scaled = render_osl(
        [
            {**view, "emission": "value_position"},
            {**view, "emission": "position_normal"},
            {**view, "emission": "color"},
            *far.renders(),
            {**view, "emission": "value_position", "params": {"Scale": 2.0}},
        ],
        tmp_path,
    )
    # near: the exported shader's point form at the P Cycles shaded (read back, float32)
    points, normals = shaded_points(spec, value_position, position_normal)
    check_against_evaluate(
        spec,
        points,
        normals,
        f"osl {name} near",
        by_point=value_position[..., 0].ravel(),
        colour=srgb_encode(colour.reshape(-1, 3)),
    )
    # Scale: Value = n(Position * Scale), here n(2 P) (2 P exact in float32)
    if spec.dimension != "surface":  # (the tilted plane's P.z differs per render)
        assert np.array_equal(scaled[..., 1:], value_position[..., 1:])  # the same P
        check_against_evaluate(
            spec, 2.0 * points, None, f"osl {name} Scale 2", by_point=scaled[..., 0].ravel()
        )
    # far: the cell form at (far cell + offset + frac) * side
    far_points, far_normals = far.points(spec, far_value, far_cell)
    check_against_evaluate(
        spec, far_points, far_normals, f"osl {name} far", by_cell=far_value[..., 0].ravel()
    )


_OSL_ATLAS_HARNESS = _OSL_HARNESS.replace(
    "float FracZ = 0,", 'float FracZ = 0,\n    string FieldAtlas = "",'
)


@pytest.mark.parametrize("name", list(VARIED))
def test_exported_osl_of_a_varied_design_renders_in_cycles_and_matches_evaluate(
    tmp_path: Path, name: str
) -> None:
    """Variation across the plane: the ``gabor_designer`` shader as written (near), its
    ``FieldAtlas`` parameter naming the field texture written beside it (image fields, read
    by Cycles's OpenImageIO texture system), and the cell form 1e5 units out."""
    spec = make_varied_spec(name, tmp_path)
    written = write_into(spec, tmp_path, "osl")
    exported = written.read_text()
    texture_name = field_texture_file(spec, "osl")
    atlas_params: dict[str, Any] = {}
    call = _OSL_CALLS["2d"]
    if texture_name is not None:
        assert f'string FieldAtlas = "{texture_name}"' in exported
        atlas_params = {"FieldAtlas": str(written.parent / texture_name)}
        call = call.replace("0))", "0), FieldAtlas)")
    far = far_harness(spec, exported, _OSL_ATLAS_HARNESS, call, tmp_path)
    value_position, far_value, far_cell = render_osl(
        [
            {**osl_view(spec, written), "z": 0.0, "emission": "value_position",
             "params": atlas_params},
            *far.renders(**atlas_params),
        ],
        tmp_path,
    )
    points, _ = shaded_points(spec, value_position, None)
    check_against_evaluate(
        spec, points, None, f"osl {name} near", by_point=value_position[..., 0].ravel()
    )
    far_points, _ = far.points(spec, far_value, far_cell)
    check_against_evaluate(
        spec, far_points, None, f"osl {name} far", by_cell=far_value[..., 0].ravel()
    )


_OSL_TIMED_HARNESS = _OSL_HARNESS.replace(
    "float FracZ = 0,", "float FracZ = 0,\n    float Time = 0,"
)


@pytest.mark.parametrize("name", ["2d-loop", "periodic-loop-drift", "solid-drift", "surface-loop"])
def test_exported_osl_time_input_renders_in_cycles_and_matches_evaluate(
    tmp_path: Path, name: str
) -> None:
    """The ``Time`` input of an animated spec's ``gabor_designer`` shader (Value at
    Position = P) and ``gn_noise_cell_t`` 1e5 units out, rendered by Cycles at a few frames,
    against ``evaluate(..., time=t)``."""
    spec = make_animated_spec(name)
    exported = designer.export_shader(spec, "osl")
    source = tmp_path / "exported.osl"
    source.write_text(exported)
    view = osl_view(spec, source)
    call = _OSL_CALLS[spec.dimension].replace("gn_noise_cell(", "gn_noise_cell_t(")
    far = far_harness(spec, exported, _OSL_TIMED_HARNESS, call[:-1] + ", Time)", tmp_path)
    frames = frames_of(spec)
    renders: list[dict[str, Any]] = []
    for time in frames:
        renders.append({**view, "emission": "value_position", "params": {"Time": time}})
        renders.append({**view, "emission": "position_normal", "params": {"Time": time}})
        renders.extend(far.renders(Time=time))
    images = render_osl(renders, tmp_path)
    for index, time in enumerate(frames):
        value_position, position_normal, far_value, far_cell = images[4 * index : 4 * index + 4]
        points, normals = shaded_points(spec, value_position, position_normal)
        check_against_evaluate(
            spec,
            points,
            normals,
            f"osl {name} near t={time}",
            by_point=value_position[..., 0].ravel(),
            time=time,
        )
        # far: the cell form at cell (far cell + floor(P / side)), frac read back
        far_points, far_normals = far.points(spec, far_value, far_cell)
        check_against_evaluate(
            spec,
            far_points,
            far_normals,
            f"osl {name} far t={time}",
            by_cell=far_value[..., 0].ravel(),
            time=time,
        )


# --------------------------------------------------------------------------------------------
# MaterialX: validated by the materialx package, its GLSL generated and compiled by glslang


def _materialx_generate(document_path: Path, material: str) -> dict[str, str]:
    """Validate a document against MaterialX's standard libraries and generate the example
    material's shaders: GLSL (vertex, pixel) and OSL."""
    mx = pytest.importorskip("MaterialX")
    from MaterialX import PyMaterialXGenGlsl, PyMaterialXGenOsl, PyMaterialXGenShader

    document = mx.createDocument()
    mx.readFromXmlFile(document, str(document_path))
    library = mx.createDocument()
    search = mx.getDefaultDataSearchPath()
    mx.loadLibraries(mx.getDefaultDataLibraryFolders(), search, library)
    document.setDataLibrary(library)
    valid, message = document.validate()
    assert valid, message
    element = document.getChild(material)
    assert element is not None, f"no {material} in {document_path}"
    sources: dict[str, str] = {}
    for language, generator in (
        ("glsl", PyMaterialXGenGlsl.GlslShaderGenerator.create()),
        ("essl", PyMaterialXGenGlsl.EsslShaderGenerator.create()),
        ("osl", PyMaterialXGenOsl.OslShaderGenerator.create()),
    ):
        context = PyMaterialXGenShader.GenContext(generator)
        context.registerSourceCodeSearchPath(search)
        context.registerSourceCodeSearchPath(mx.FileSearchPath(str(document_path.parent)))
        shader = generator.generate(material, element, context)
        if language == "osl":
            sources["osl"] = shader.getSourceCode(PyMaterialXGenShader.PIXEL_STAGE)
        else:  # GLSL 4.00 and ESSL 3.00 (WebGL 2), both from the genglsl implementation
            prefix = "" if language == "glsl" else "essl."
            sources[prefix + "frag"] = shader.getSourceCode(PyMaterialXGenShader.PIXEL_STAGE)
            sources[prefix + "vert"] = shader.getSourceCode(PyMaterialXGenShader.VERTEX_STAGE)
    return sources


def compile_generated(sources: dict[str, str], folder: Path) -> None:
    """Compile MaterialX's generated GLSL 4.00 and ESSL 3.00 stages with glslangValidator."""
    glslang = require_tool("glslangValidator")
    for key in ("vert", "frag", "essl.vert", "essl.frag"):
        stage = key.rsplit(".", 1)[-1]
        shader = folder / f"material.{key}"
        shader.write_text(sources[key])
        result = subprocess.run(
            [glslang, "-S", stage, str(shader)], capture_output=True, text=True, check=False
        )
        assert result.returncode == 0, result.stdout[-3000:]


@pytest.mark.parametrize(
    "name", ["2d", "solid", "surface", "periodic-2d", "periodic-loop-drift", "surface-loop"]
)
def test_mtlx_document_validates_and_its_generated_glsl_and_essl_compile(
    tmp_path: Path, name: str
) -> None:
    """(Animated specs too: their node's ``time`` input reaches ``gn_noise(p, time)``.)"""
    spec = make_animated_spec(name) if name in ANIMATIONS else make_spec(name)
    path = tmp_path / "noise.mtlx"
    write_shader(spec, path)
    node = node_name(spec)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["noise.mtlx", f"{node}.genglsl.glsl", f"{node}.genosl.osl"]
    )
    text = path.read_text()
    assert f'<nodedef name="ND_{node}"' in text and 'version="1.39"' in text
    assert 'target="genglsl"' in text and 'target="genosl"' in text
    sources = _materialx_generate(path, f"M_{node}")
    function = mtlx_function(spec)
    for stage in ("frag", "osl"):
        assert f"void {function}(" in sources[stage] and f"    {function}(" in sources[stage]
    assert sources["essl.frag"].startswith("#version 300 es")
    compile_generated(sources, tmp_path)
    print(
        f"mtlx {name}: MaterialX-generated GLSL 4.00 and ESSL 3.00 shaders "
        f"({len(sources['frag'])} chars) compile with glslang"
    )


def test_mtlx_document_of_a_varied_design_validates_and_generates(tmp_path: Path) -> None:
    """An image field's atlas is the node's ``field_atlas`` filename input: the document
    validates, MaterialX's GLSL generator passes it to the function as a sampler2D uniform
    and its OSL generator as a textureresource, and the GLSL compiles (glslang)."""
    spec = make_varied_spec("varied-image", tmp_path)
    path = tmp_path / "out" / "noise.mtlx"
    path.parent.mkdir()
    write_shader(spec, path)
    node = node_name(spec)
    texture_name = field_texture_file(spec, "mtlx")
    assert sorted(p.name for p in path.parent.iterdir()) == sorted(
        ["noise.mtlx", f"{node}.genglsl.glsl", f"{node}.genosl.osl", str(texture_name)]
    )
    sources = _materialx_generate(path, f"M_{node}")
    function = mtlx_function(spec)
    sampler = re.search(r"^uniform sampler2D (\w*field_atlas\w*);", sources["frag"], re.MULTILINE)
    assert sampler is not None, "no sampler2D for the field_atlas input"
    call = re.search(rf"^\s+{function}\((.*)\);", sources["frag"], re.MULTILINE)
    assert call is not None and sampler.group(1) in call.group(1)
    assert "textureresource" in sources["osl"] and f"    {function}(" in sources["osl"]
    compile_generated(sources, tmp_path)


_MX_OSL_HARNESS = """
shader gn_mx_harness(point Position = P, output color Value = 0, output color Color = 0)
{
    float value;
    color rgb;
    CALL;
    Value = color(value, Position[0], Position[1]);
    Color = rgb;
}
"""


def plane_points(
    spec: NoiseSpec, value: NDArray[np.float32]
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """(points, normals) of a :func:`socket_view` render (n, P.x, P.y): P on the untilted
    plane at the float32 ``view.z`` (3D), normal +z (surface)."""
    points = value[..., 1:].reshape(-1, 2).astype(np.float64)
    if spec.dimension != "2d":
        points = np.column_stack([points, np.full(len(points), np.float32(spec.view.z))])
    normals = np.tile([0.0, 0.0, 1.0], (len(points), 1)) if spec.dimension == "surface" else None
    return points, normals


@pytest.mark.parametrize("name", ["2d", "surface"])
def test_mtlx_genosl_function_renders_in_cycles_and_matches_evaluate(
    tmp_path: Path, name: str
) -> None:
    """The genosl implementation, called as MaterialX calls it, in a harness shader that
    Cycles renders (the generated material itself needs MaterialX's OSL headers)."""
    spec = make_spec(name)
    companions = companion_files(spec, "mtlx")
    node = node_name(spec)
    function = mtlx_function(spec)
    call = (
        f"{function}(Position, 1.0, 0.0, N, value, rgb)"
        if spec.dimension == "surface"
        else f"{function}(Position, 1.0, 0.0, value, rgb)"
    )
    source = tmp_path / "harness.osl"
    source.write_text(companions[f"{node}.genosl.osl"] + _MX_OSL_HARNESS.replace("CALL", call))
    value, colour = render_osl(
        [socket_view(spec, source, "Value"), socket_view(spec, source, "Color")], tmp_path
    )
    points, normals = plane_points(spec, value)
    check_against_evaluate(
        spec,
        points,
        normals,
        f"mtlx genosl {name}",
        by_point=value[..., 0].ravel(),
        colour=srgb_encode(colour.reshape(-1, 3)),
    )


def test_mtlx_genosl_of_a_varied_design_renders_in_cycles_and_matches_evaluate(
    tmp_path: Path,
) -> None:
    """The genosl implementation of a node with a ``field_atlas`` input, called as MaterialX
    calls it (a ``textureresource`` of the file's name), rendered by Cycles."""
    spec = make_varied_spec("varied-image", tmp_path)
    written = write_into(spec, tmp_path, "mtlx")
    node = node_name(spec)
    function = mtlx_function(spec)
    harness = _MX_OSL_HARNESS.replace(
        "output color Value", 'string FieldAtlas = "", output color Value'
    ).replace(
        "    CALL;",
        '    textureresource atlas = {FieldAtlas, ""};\n'
        f"    {function}(Position, 1.0, 0.0, atlas, value, rgb);",
    )
    source = tmp_path / "harness.osl"
    source.write_text(
        "struct textureresource { string filename; string colorspace; };\n"
        + (written.parent / f"{node}.genosl.osl").read_text()
        + harness
    )
    atlas_path = written.parent / str(field_texture_file(spec, "mtlx"))
    (value,) = render_osl(
        [socket_view(spec, source, "Value", z=0.0, params={"FieldAtlas": str(atlas_path)})],
        tmp_path,
    )
    check_against_evaluate(
        spec,
        value[..., 1:].reshape(-1, 2).astype(np.float64),
        None,
        "mtlx genosl varied-image",
        by_point=value[..., 0].ravel(),
    )


@pytest.mark.parametrize("name", ["2d-free", "periodic-loop-drift", "surface-loop"])
def test_mtlx_genosl_time_input_renders_in_cycles_and_matches_evaluate(
    tmp_path: Path, name: str
) -> None:
    """The genosl implementation of an animated spec's node, called with its ``time`` input
    at a few frames, against ``evaluate(..., time=t)``."""
    spec = make_animated_spec(name)
    companions = companion_files(spec, "mtlx")
    node = node_name(spec)
    function = mtlx_function(spec)
    frames = frames_of(spec)
    renders: list[dict[str, Any]] = []
    for index, time in enumerate(frames):
        normal = ", N" if spec.dimension == "surface" else ""
        call = f"{function}(Position, 1.0, {float(np.float32(time))!r}{normal}, value, rgb)"
        source = tmp_path / f"harness{index}.osl"
        source.write_text(companions[f"{node}.genosl.osl"] + _MX_OSL_HARNESS.replace("CALL", call))
        renders.append(socket_view(spec, source, "Value"))
    for time, value in zip(frames, render_osl(renders, tmp_path), strict=True):
        points, normals = plane_points(spec, value)
        check_against_evaluate(
            spec,
            points,
            normals,
            f"mtlx genosl {name} t={time}",
            by_point=value[..., 0].ravel(),
            time=time,
        )


# --------------------------------------------------------------------------------------------
# The text of each target, the one description, the CLI

_SIGNATURES = {
    "hlsl": {
        "2d": [
            "float gn_noise(float2 p)",
            "float gn_noise(int2 cell, float2 frac)",
            "float3 gn_noise_colormap(float2 p)",
        ],
        "solid": ["float gn_noise(float3 p)", "float gn_noise(int3 cell, float3 frac)"],
        "surface": [
            "float gn_noise(float3 p, float3 surface_normal)",
            "float gn_noise(int3 cell, float3 frac, float3 surface_normal)",
        ],
    },
    "wgsl": {
        "2d": [
            "fn gn_noise(p: vec2<f32>) -> f32",
            "fn gn_noise_cell(cell: vec2<i32>, frac: vec2<f32>) -> f32",
            "fn gn_noise_colormap(p: vec2<f32>) -> vec3<f32>",
        ],
        "solid": [
            "fn gn_noise(p: vec3<f32>) -> f32",
            "fn gn_noise_cell(cell: vec3<i32>, frac: vec3<f32>) -> f32",
        ],
        "surface": ["fn gn_noise(p: vec3<f32>, surface_normal: vec3<f32>) -> f32"],
    },
    "osl": {
        "2d": [
            "float gn_noise(point p)",
            "float gn_noise_cell(int cell_x, int cell_y, point frac)",
            "color gn_noise_colormap(point p)",
        ],
        "solid": ["float gn_noise_cell(int cell_x, int cell_y, int cell_z, point frac)"],
        "surface": ["float gn_noise(point p, vector surface_normal)"],
    },
}

_OSL_SHADER = (
    "shader gabor_designer(\n    point Position = P,\n    float Scale = 1,\n"
    "    float Time = 0,\n    output float Value = 0,\n    output color Color = 0)"
)


@pytest.mark.parametrize("dimension", ["2d", "solid", "surface"])
@pytest.mark.parametrize("target", ["hlsl", "wgsl", "osl"])
def test_each_target_declares_the_contracts_functions(target: str, dimension: str) -> None:
    text = designer.export_shader(_spec_of(dimension), target)
    for signature in _SIGNATURES[target][dimension]:
        assert signature + " {" in text, signature
        assert "    " + signature in text  # listed in the header, too
    assert re.search(r"^\s*#\s*include", text, re.MULTILINE) is None
    assert '"format": "gabor-noise-spec"' in text  # the spec, embedded
    if target == "osl":
        assert text.count(_OSL_SHADER) == 1
        assert (
            re.search(
                r"\b(uint|bool|vec[234]|float[234])\b",
                text.split(SHADER_MARKER)[0].split("\n#define", 1)[1],
            )
            is None
        )
    if target == "wgsl":  # WGSL has no overloads: every fn name once
        names = re.findall(r"^fn (\w+)\(", text, re.MULTILINE)
        assert len(names) == len(set(names))
    if target == "hlsl":
        assert "void gn_unity_noise_float(" in text and "void gn_unity_noise_half(" in text


def _spec_of(dimension: str) -> NoiseSpec:
    return make_spec({"2d": "2d", "solid": "solid", "surface": "surface"}[dimension])


def test_the_targets_come_from_one_description() -> None:
    """Every function of the IR module is in every language, in the same order, with the same
    tables: the four files are spellings of one description."""
    spec = make_spec("16-regions")
    params = noise_params(spec)
    module = noise_module(spec, params)
    for language in ("glsl", "hlsl", "wgsl", "osl"):
        code, signatures = emitted_code(spec, params, language)
        emitter = EMITTERS[language](module)
        positions = [code.index(emitter.signature(f)) for f in module.functions]
        assert positions == sorted(positions), language
        if language != "osl":  # OSL declares each table inside the functions that read it
            for table in module.arrays:
                assert table.name in code
        assert len(signatures) == sum(f.public for f in module.functions)
    public = {f.name for f in module.functions if f.public}
    assert public == set(PUBLIC_NAMES["2d"])


def test_ir_refuses_what_a_language_cannot_say() -> None:
    module = Module()
    with pytest.raises(TypeError, match="operand types differ"):
        literal(1, "uint") + literal(1.0, "float")
    with (
        module.function("f", "uint", [("a", "uint")]) as f,
        pytest.raises(TypeError, match="never assigned"),
    ):
        f.assign(f.params[0], 1)
    with module.function("g", "bool", [("a", "uint")]) as f:
        f.ret(f.params[0] < 3)
    with pytest.raises(TypeError, match="OSL has no uint"):
        emit(module, "osl")
    assert "(a < 3u)" in emit(module, "hlsl")


@pytest.mark.parametrize(
    ("file_name", "target"),
    [("wood.hlsl", "hlsl"), ("wood.WGSL", "wgsl"), ("a/wood.osl", "osl"), ("wood.mtlx", "mtlx")],
)
def test_new_targets_by_suffix(file_name: str, target: str) -> None:
    assert target_for_path(file_name).name == target
    assert default_filename(make_spec("2d"), target) == f"export-2d.{target}"


def test_cli_exports_the_new_targets(tmp_path: Path) -> None:
    runner = CliRunner()
    preset = str(ROOT / "presets" / "wood-grain.json")
    for suffix in ("hlsl", "wgsl", "osl", "mtlx"):
        output = tmp_path / "out" / f"wood.{suffix}"
        result = runner.invoke(app, ["export", preset, "-o", str(output)])
        assert result.exit_code == 0, result.output
        assert f"as {suffix} to" in result.stdout
        assert output.read_text() == designer.export_shader(load_spec(preset), suffix)
    beside = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert beside == [
        "gabor_designer_wood_grain.genglsl.glsl",
        "gabor_designer_wood_grain.genosl.osl",
        "wood.hlsl",
        "wood.mtlx",
        "wood.osl",
        "wood.wgsl",
    ]


def test_cli_bad_input_to_the_new_targets_is_one_line_exit_2_nothing_written(
    tmp_path: Path,
) -> None:
    runner = CliRunner()
    preset = str(ROOT / "presets" / "default.json")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    far = tmp_path / "far.json"
    data = json.loads((ROOT / "presets" / "default.json").read_text())
    data.update(version=3, view={"window": [1e12, 0, 1e12 + 1, 1]})
    far.write_text(json.dumps(data))
    cases = [
        (["export", preset, "-o", str(tmp_path / "a.osl"), "--target", "metal"], "--target"),
        (["export", preset, "-o", str(tmp_path / "a.msl")], "cannot tell the export target"),
        (["export", preset, "-o", str(blocker / "a.mtlx")], "file"),
        (["export", preset, "-o", str(tmp_path / "d.mtlx"), "--target", "mtlx"], None),
        (["export", str(far), "-o", str(tmp_path / "b.wgsl")], "view.window"),
    ]
    (tmp_path / "d.mtlx").mkdir()
    for args, needle in cases:
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
        if needle is not None:
            assert needle in lines[0]
    assert sorted(os.listdir(tmp_path)) == ["d.mtlx", "far.json", "file"]
    assert os.listdir(tmp_path / "d.mtlx") == []


def test_cli_exports_a_varied_design_with_its_field_texture(tmp_path: Path) -> None:
    """Image fields: the field atlas is written beside the file and named in the CLI's line;
    one that cannot be written is one line, exit 2, and nothing is written."""
    runner = CliRunner()
    spec = make_varied_spec("varied-image", tmp_path)
    spec_path = str(tmp_path / "varied-image.json")
    texture_name = str(field_texture_file(spec, "osl"))
    for suffix in ("hlsl", "wgsl", "osl", "mtlx"):
        output = tmp_path / "out" / f"noise.{suffix}"
        result = runner.invoke(app, ["export", spec_path, "-o", str(output)])
        assert result.exit_code == 0, result.output
        assert texture_name in result.stdout
        assert (tmp_path / "out" / texture_name).is_file()
    blocked = tmp_path / "blocked"
    (blocked / texture_name).mkdir(parents=True)  # a folder where the texture goes
    for suffix in ("hlsl", "wgsl", "osl", "mtlx"):
        result = runner.invoke(app, ["export", spec_path, "-o", str(blocked / f"a.{suffix}")])
        assert result.exit_code == 2, result.output
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
        assert texture_name in lines[0]
        assert os.listdir(blocked) == [texture_name]
        assert os.listdir(blocked / texture_name) == []


@pytest.mark.parametrize("name", list(VARIED))
def test_each_target_says_which_texture_to_bind_to_which_input(tmp_path: Path, name: str) -> None:
    """The header names the field texture and the input it goes to (image fields), and the
    fields that vary; a design with procedural fields only declares no texture."""
    spec = make_varied_spec(name, tmp_path)
    texture_name = field_texture_file(spec, "hlsl")
    inputs = {
        "hlsl": "Texture2D<float2> u_field_atlas",
        "wgsl": "var u_field_atlas: texture_2d<f32>",
        "osl": 'string FieldAtlas = "',
        "mtlx": '<input name="field_atlas" type="filename"',
    }
    for target, declaration in inputs.items():
        text = designer.export_shader(spec, target)
        assert "Variation across the plane" in text
        for path, _ in spec.fields:
            assert path in text
        if texture_name is None:
            assert declaration not in text and "field_atlas" not in text.lower()
            continue
        header = text.split("Parameters:")[0]
        assert texture_name in header and declaration in text
        assert "no flip" in header
    if texture_name is not None:
        for code in companion_files(spec, "mtlx").values():
            assert "field_atlas" in code


def test_phasor_specs_export_to_the_new_targets_only() -> None:
    spec = make_spec("phasor-2d-sine")
    for target in ("hlsl", "wgsl", "osl"):
        assert "_gn_phasor_value" in designer.export_shader(spec, target)
    assert all("_gn_phasor_value" in text for text in companion_files(spec, "mtlx").values())
    for target in ("glsl", "shadertoy", "webgl"):
        with pytest.raises(ValueError, match=r"^output\.mode: 'phasor' is not supported"):
            designer.export_shader(spec, target)


def test_mtlx_write_removes_its_companions_when_the_document_fails(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import designer.export as export_package

    real_write = export_package.write_text

    def failing(path: str | os.PathLike[str], text: str) -> None:
        if os.fspath(path).endswith(".mtlx"):
            raise OSError(28, "No space left on device")
        real_write(path, text)

    monkeypatch.setattr(export_package, "write_text", failing)
    with pytest.raises(OSError, match="No space"):
        write_shader(make_spec("2d"), tmp_path / "noise.mtlx")
    assert os.listdir(tmp_path) == []
