"""Render an OSL shader with Blender's Cycles (the ``bpy`` wheel), for tests/test_export_targets.py.

Run in the Blender environment (``make .venv-bpy``), not the project's:

    .venv-bpy/bin/python tests/blender_osl.py JOB.json

JOB.json: ``{"renders": [RENDER, ...]}``, each RENDER ``{"osl": PATH, "output": EXR,
"size": N, "center": [x, y], "span": S, "z": Z, "tilt": DEGREES, "emission": KIND,
"params": {NAME: VALUE}}``: a plane at height ``z`` (turned ``tilt`` degrees about x) seen by an
orthographic camera from above, ``span`` noise units wide around ``center``, N x N pixels,
1 sample per pixel (so a pixel is one shading point, unfiltered), no denoising, a 32-bit float
EXR (linear, no view transform). The plane's material is an emission shader fed by the OSL
script node (OSL on the CPU: ``scene.cycles.shading_system``), with KIND:

- ``"value_position"``: colour (Value, P.x, P.y), P from a Geometry node;
- ``"position_normal"``: colour (P.z, N.x, N.y);
- ``"color"``: the script's Color output;
- ``"out"``: the script's Out output (a test harness shader);
- ``"named"``: the script's output named by the render's ``"socket"``.

Every input named in ``params`` is set on the script node. Prints one line per render.
"""

from __future__ import annotations

import json
import math
import sys
import time

import bpy


def _scene() -> bpy.types.Scene:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.shading_system = True  # OSL
    scene.cycles.samples = 1
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.use_denoising = False
    scene.cycles.max_bounces = 0
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.image_settings.exr_codec = "ZIP"
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    return scene


def _material(render: dict, text: bpy.types.Text) -> bpy.types.Material:
    material = bpy.data.materials.new("gabor")
    material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    script = tree.nodes.new("ShaderNodeScript")
    script.mode = "INTERNAL"
    script.script = text  # Cycles compiles it here and makes the sockets
    if not script.outputs:
        raise SystemExit(f"{render['osl']}: the OSL did not compile (no sockets)")
    for name, value in render.get("params", {}).items():
        script.inputs[name].default_value = value
    emission = tree.nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = 1.0
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
    kind = render["emission"]
    if kind in ("color", "out", "named"):
        socket = {"color": "Color", "out": "Out"}.get(kind) or render["socket"]
        tree.links.new(script.outputs[socket], emission.inputs["Color"])
        return material
    geometry = tree.nodes.new("ShaderNodeNewGeometry")
    position = tree.nodes.new("ShaderNodeSeparateXYZ")
    normal = tree.nodes.new("ShaderNodeSeparateXYZ")
    tree.links.new(geometry.outputs["Position"], position.inputs["Vector"])
    tree.links.new(geometry.outputs["Normal"], normal.inputs["Vector"])
    combine = tree.nodes.new("ShaderNodeCombineColor")
    combine.mode = "RGB"
    if kind == "value_position":
        sources = [script.outputs["Value"], position.outputs["X"], position.outputs["Y"]]
    elif kind == "position_normal":
        sources = [position.outputs["Z"], normal.outputs["X"], normal.outputs["Y"]]
    else:
        raise SystemExit(f"unknown emission {kind!r}")
    for source, channel in zip(sources, ("Red", "Green", "Blue"), strict=True):
        tree.links.new(source, combine.inputs[channel])
    tree.links.new(combine.outputs["Color"], emission.inputs["Color"])
    return material


def _render(render: dict) -> None:
    start = time.perf_counter()
    scene = _scene()
    size = int(render["size"])
    scene.render.resolution_x = size
    scene.render.resolution_y = size
    cx, cy = render["center"]
    span = float(render["span"])
    z = float(render["z"])
    half = span  # the plane reaches past the view on every side
    mesh = bpy.data.meshes.new("plane")
    mesh.from_pydata(
        [(-half, -half, 0.0), (half, -half, 0.0), (half, half, 0.0), (-half, half, 0.0)],
        [],
        [(0, 1, 2, 3)],
    )
    plane = bpy.data.objects.new("plane", mesh)
    plane.location = (cx, cy, z)
    plane.rotation_euler = (math.radians(float(render.get("tilt", 0.0))), 0.0, 0.0)
    scene.collection.objects.link(plane)
    with open(render["osl"], encoding="utf-8") as source:
        text = bpy.data.texts.new("gabor.osl")
        text.from_string(source.read())
    plane.data.materials.append(_material(render, text))
    camera_data = bpy.data.cameras.new("camera")
    camera_data.type = "ORTHO"
    camera_data.ortho_scale = span
    camera_data.clip_start = 0.01
    camera_data.clip_end = 100.0
    camera = bpy.data.objects.new("camera", camera_data)
    camera.location = (cx, cy, z + 10.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.filepath = render["output"]
    bpy.ops.render.render(write_still=True)
    print(
        f"rendered {render['output']} ({size} x {size}, {render['emission']}) in "
        f"{time.perf_counter() - start:.2f} s",
        flush=True,
    )


def main() -> None:
    with open(sys.argv[-1], encoding="utf-8") as job:
        renders = json.load(job)["renders"]
    for render in renders:
        _render(render)


if __name__ == "__main__":
    main()
