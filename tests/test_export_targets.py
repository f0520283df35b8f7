"""The ``wgsl``, ``osl`` and ``mtlx`` exports run by real implementations, and the text of every
target emitted from the noise's one description (``hlsl``, ``wgsl``, ``osl``, ``mtlx``).

- WGSL: validated (naga) and run as a compute shader by wgpu (wgpu-py) on Mesa's lavapipe
  (a software Vulkan: Debian ``mesa-vulkan-drivers``); the storage buffer read back.
- The HLSL run is in tests/gpu/test_gpu_export_targets.py (it needs the GL context).

Each compared with ``designer.evaluate`` near the view and, for the cell form, at x ~ 1e5
(tests/export_targets.py). A missing tool skips (a failure under CI, tests/ci_guard.py).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from export_targets import (
    SPECS,
    check_against_evaluate,
    grid_points,
    make_spec,
    random_normals,
    split_points,
)
from numpy.typing import NDArray

import designer
from designer.spec import NoiseSpec

ROOT = Path(__file__).resolve().parent.parent

# --------------------------------------------------------------------------------------------
# WGSL: wgpu on lavapipe

_WGSL_CALLS = {
    "2d": ("cell.xy, frac.xy", "p.xy"),
    "solid": ("cell.xyz, frac.xyz", "p.xyz"),
    "surface": ("cell.xyz, frac.xyz, n.xyz", "p.xyz, n.xyz"),
}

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
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")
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
) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
    """(cell form, point form, colour of the cell form) computed by the exported WGSL."""
    import wgpu

    cell_args, point_args = _WGSL_CALLS[spec.dimension]
    source = designer.export_shader(spec, "wgsl") + _WGSL_HARNESS.replace(
        "CELL_ARGS", cell_args
    ).replace("POINT_ARGS", point_args)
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
    encoder = device.create_command_encoder()
    compute = encoder.begin_compute_pass()
    compute.set_pipeline(pipeline)
    compute.set_bind_group(0, bind_group)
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
    by_cell, by_point, colour = run_wgsl(wgpu_device, spec, points, normals)
    check_against_evaluate(
        spec,
        points,
        normals,
        by_cell,
        f"wgsl {name} {'far' if far else 'near'}",
        None if far else by_point,
        colour,
    )
