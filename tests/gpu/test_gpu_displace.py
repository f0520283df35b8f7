"""The GPU path of displacement (contract: Displacement): ``displace_mesh(..., ctx=...)`` and
``gabor-designer displace --backend gpu`` evaluate the vertices' noise with a compute pass of
the exported GLSL gradient (``designer.material.gpu_values``), against ``designer.evaluate``.

Tolerance: displaced vertices within 1e-4 object units of ``p + A (n(p) - midlevel) nu`` with
``n`` from the numpy reference (the contract's; measured 1e-7 .. 4e-6); the values within
1e-3 in units of sigma, the exported GLSL's tolerance (measured 1e-6, solid and uv, to 9e-5,
surface, whose tangent projection is float32: the same impulses, float32 arithmetic). The
gradient within 1e-3 of its rms over the points.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import pygltflib
import pytest
from typer.testing import CliRunner

import designer
from designer.cli import app
from designer.material.displace import displace_mesh, subdivided_mesh
from designer.material.gpu_values import gpu_evaluate
from designer.material.preview import mapping_setup, mapping_spec, noise_points
from designer.spec import NoiseSpec, parse_spec, replace

SPEC: dict[str, Any] = {  # tests/material/test_displace.py's
    "format": "gabor-noise-spec",
    "version": 4,
    "name": "displace test",
    "seed": 11,
    "kernel": {"bandwidth": 6, "impulses_per_kernel": 16},
    "regions": [{"frequency": [3, 5], "orientation": [0, 360]}],
    "view": {"window": [0, 0, 2, 2]},
    "material": {"mapping": "surface", "displacement": {"amplitude": 0.05, "midlevel": 0.25}},
}


def the_spec(**material: Any) -> NoiseSpec:
    spec = parse_spec(SPEC)
    return replace(spec, material={**spec.material.model_dump(mode="json"), **material})


@pytest.mark.gl
@pytest.mark.parametrize("mapping", ["surface", "solid", "uv"])
def test_gpu_displaced_vertices_match_the_reference(
    gl_context: moderngl.Context, mapping: str
) -> None:
    spec = the_spec(mapping=mapping)
    source = subdivided_mesh("sphere", 1)
    displaced = displace_mesh(spec, source, ctx=gl_context)
    setup = mapping_setup(spec, source, mapping)
    points = noise_points(setup, source.positions, source.uvs)
    normals = source.normals if mapping == "surface" else None
    n = designer.evaluate(mapping_spec(spec, mapping), points, normals).astype(np.float64)
    expected = source.positions + 0.05 * (n - 0.25)[:, None] * source.normals
    value_error = float(np.abs(displaced.values - n).max())
    position_error = float(np.abs(displaced.mesh.positions - expected).max())
    print(f"{mapping}: values {value_error:.1e}, positions {position_error:.1e}")
    assert np.std(displaced.values) > 0.5
    assert value_error < 1e-3  # the exported GLSL's tolerance (measured <= 9e-5, surface)
    assert position_error < 1e-4


@pytest.mark.gl
def test_gpu_gradient_at_points(gl_context: moderngl.Context) -> None:
    spec = the_spec()
    rng = np.random.default_rng(4)
    points = rng.uniform(-2.0, 2.0, size=(2000, 3))
    normals = rng.normal(size=(2000, 3))
    evaluated = mapping_spec(spec, "surface")
    on_gpu = gpu_evaluate(gl_context, evaluated, points, normals)
    on_cpu = designer.evaluate(evaluated, points, normals, gradient=True)
    scale = float(np.sqrt(np.mean(np.sum(on_cpu[:, 1:] ** 2, axis=1))))
    assert float(np.abs(on_gpu[:, 0] - on_cpu[:, 0]).max()) < 1e-4
    assert float(np.linalg.norm(on_gpu[:, 1:] - on_cpu[:, 1:], axis=1).max()) < 1e-3 * scale


@pytest.mark.gl
def test_displace_command_on_the_gpu(tmp_path: Path) -> None:
    spec_path = tmp_path / "spec.json"
    spec_path.write_text(json.dumps(SPEC))
    outputs = {}
    for backend in ("cpu", "gpu"):
        out = tmp_path / f"{backend}.glb"
        result = CliRunner().invoke(
            app,
            [
                "displace",
                os.fspath(spec_path),
                "--mesh",
                "torus",
                "--subdivide",
                "0",
                "--backend",
                backend,
                "-o",
                os.fspath(out),
            ],
        )
        assert result.exit_code == 0, result.output
        document = pygltflib.GLTF2.load(str(out))
        accessor = document.accessors[document.meshes[0].primitives[0].attributes.POSITION]
        outputs[backend] = np.array([*accessor.min, *accessor.max])
    assert np.abs(outputs["gpu"] - outputs["cpu"]).max() < 1e-4


@pytest.mark.gl
def test_displace_on_the_gpu_refuses_a_phasor_output(tmp_path: Path) -> None:
    spec_path = tmp_path / "spec.json"
    spec_path.write_text(json.dumps({**SPEC, "output": {"mode": "phasor", "profile": "sine"}}))
    out = tmp_path / "out.glb"
    arguments = ["displace", os.fspath(spec_path), "--mesh", "torus", "--subdivide", "0"]
    result = CliRunner().invoke(app, [*arguments, "--backend", "gpu", "-o", os.fspath(out)])
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [
        "error: output.mode: 'phasor' has no GPU gradient; allowed: 'gabor'"
    ]
    assert not out.exists()
