"""The material panel: its pure logic, and the panel itself driven by the imgui test engine."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from designer.gui.panels.material import (
    MESH_CHOICES,
    OBJ_CHOICE,
    PREVIEW_MODES,
    RenderQueue,
    displacement_edit,
    drag_camera,
    material_edit,
    preview_views,
    resolve_mesh,
    view_caption,
    wheel_camera,
)
from designer.material.camera import OrbitCamera
from designer.material.meshes import Mesh
from designer.spec import SpecError, load_spec

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).parent


def test_drag_and_wheel_move_the_camera() -> None:
    camera = OrbitCamera(yaw=10.0, pitch=0.0, distance=4.0)
    assert drag_camera(camera, (0.0, 0.0)) is camera
    moved = drag_camera(camera, (25.0, -10.0))
    assert moved.yaw == pytest.approx(0.0)  # 0.4 degrees per pixel, right drag turns right
    assert moved.pitch == pytest.approx(-4.0)
    assert wheel_camera(camera, 0.0) is camera
    assert wheel_camera(camera, 2.0).distance == pytest.approx(4.0 * 0.81)


def test_material_edit_validates() -> None:
    spec = load_spec(ROOT / "presets" / "stripes.json")
    assert material_edit(spec) is spec
    assert material_edit(spec, height=spec.material.height) is spec
    edited = material_edit(spec, roughness=(0.2, 0.6), mapping="uv", albedo="#ff0000")
    assert edited.material.roughness == (0.2, 0.6)
    assert edited.material.mapping == "uv"
    assert edited.material.albedo_rgb == (1.0, 0.0, 0.0)
    assert edited.regions == spec.regions  # nothing else changes
    with pytest.raises(SpecError) as caught:
        material_edit(spec, roughness=(0.9, 0.1))
    assert str(caught.value) == "<spec>: material.roughness: r_min 0.9 > r_max 0.1"


def test_displacement_edit_changes_amplitude_and_midlevel() -> None:
    spec = load_spec(ROOT / "presets" / "stripes.json")
    assert displacement_edit(spec) is spec
    assert displacement_edit(spec, amplitude=spec.material.displacement.amplitude) is spec
    edited = displacement_edit(spec, amplitude=0.03)
    assert edited.material.displacement.amplitude == pytest.approx(0.03)
    assert edited.material.displacement.midlevel == spec.material.displacement.midlevel
    again = displacement_edit(edited, midlevel=-0.5)
    assert (again.material.displacement.amplitude, again.material.displacement.midlevel) == (
        pytest.approx(0.03),
        pytest.approx(-0.5),
    )
    assert again.material.roughness == spec.material.roughness  # nothing else changes
    assert again.regions == spec.regions
    with pytest.raises(SpecError) as caught:
        displacement_edit(spec, amplitude=2.0)
    assert "material.displacement.amplitude" in str(caught.value)


def test_preview_views_follow_the_mode() -> None:
    assert PREVIEW_MODES == ("bump", "tessellated", "per-pixel", "side by side")
    assert preview_views("bump", "surface", False) == [("surface", "bump")]
    assert preview_views("bump", "surface", True) == [
        ("uv", "bump"),
        ("surface", "bump"),
        ("solid", "bump"),
    ]
    assert preview_views("tessellated", "uv", False) == [("uv", "tessellated")]
    assert [m for _, m in preview_views("per-pixel", "uv", True)] == ["per-pixel"] * 3
    for compare in (False, True):  # side by side: the spec's mapping, both methods
        assert preview_views("side by side", "solid", compare) == [
            ("solid", "tessellated"),
            ("solid", "per-pixel"),
        ]
    with pytest.raises(ValueError, match="mode: 'relief'"):
        preview_views("relief", "uv", False)


def test_view_caption_says_which_image_is_which() -> None:
    captions = [view_caption(*view) for view in preview_views("side by side", "surface", True)]
    assert captions == ["tessellated, surface mapping", "per-pixel, surface mapping"]
    assert view_caption("uv", "bump") == "bump, uv mapping"


def test_resolve_mesh_caches_meshes_and_errors(tmp_path: Path) -> None:
    cache: dict[str, Mesh | str] = {}
    sphere, error = resolve_mesh("sphere", "", cache)
    assert error is None and sphere is not None and sphere.name == "sphere"
    assert resolve_mesh("sphere", "", cache)[0] is sphere
    assert resolve_mesh(OBJ_CHOICE, "  ", cache) == (
        None,
        "enter the path of an .obj file and press Enter",
    )
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nf 1 1 1\nv\n", encoding="utf-8")
    mesh, error = resolve_mesh(OBJ_CHOICE, str(bad), cache)
    assert mesh is None and error == f"{bad}:3: vertex has 0 numbers; expected 3 to 7"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", encoding="utf-8")
    assert resolve_mesh(OBJ_CHOICE, str(bad), cache)[1] == error  # cached until reloaded
    del cache[str(bad)]
    mesh, error = resolve_mesh(OBJ_CHOICE, str(bad), cache)
    assert error is None and mesh is not None and mesh.triangle_count == 1
    assert resolve_mesh("cube", "", cache)[1] == (
        f"mesh: 'cube' is not one of {', '.join(MESH_CHOICES)}"
    )


def test_render_queue_drafts_then_full_size() -> None:
    now = [0.0]
    queue = RenderQueue(draft=32, full=128, settle=0.5, clock=lambda: now[0])
    mappings = ["uv", "surface"]
    assert queue.next("a", mappings) == ("uv", 32)
    queue.done("uv", "a", 32)
    assert queue.next("a", mappings) == ("surface", 32)
    queue.done("surface", "a", 32)
    assert queue.next("a", mappings) is None  # not settled yet
    now[0] = 0.6
    assert queue.next("a", mappings, busy=True) is None  # dragging: drafts only
    assert queue.next("a", mappings) == ("uv", 128)
    queue.done("uv", "a", 128)
    queue.done("surface", "a", 128)
    assert queue.next("a", mappings) is None
    assert queue.next("b", mappings) == ("uv", 32)  # a change starts over with drafts
    queue.reset()
    now[0] = 5.0
    assert queue.next("b", ["solid"]) == ("solid", 32)


@pytest.mark.gl
@pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs a display (run under xvfb-run)")
def test_panel_under_the_test_engine(tmp_path: Path) -> None:
    result_path = tmp_path / "result.json"
    completed = subprocess.run(
        [sys.executable, str(HERE / "gui_material_app.py"), str(result_path)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert completed.returncode == 0, completed.stdout[-3000:] + completed.stderr[-3000:]
    result = json.loads(result_path.read_text(encoding="utf-8"))
    assert result["error"] is None
    assert result["textures"] == ["solid", "surface", "uv"]  # the three mappings rendered
    assert result["height"] == pytest.approx(0.02)  # the slider edited the spec
    assert result["mapping"] == "solid"  # the combo edited the spec
    assert result["yaw_change"] == pytest.approx(-20.0)  # dragging the image orbits
    assert result["pitch"] > 20.0
    assert result["meshes"] == ["sphere", "torus"]
    assert result["compare"] is False
    assert result["edits"] == 2
    assert result["failures"] == 0 and result["final_error"] is None


@pytest.mark.gl
@pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs a display (run under xvfb-run)")
def test_displacement_controls_under_the_test_engine(tmp_path: Path) -> None:
    result_path = tmp_path / "result.json"
    completed = subprocess.run(
        [sys.executable, str(HERE / "gui_material_app.py"), str(result_path), "displacement"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert completed.returncode == 0, completed.stdout[-3000:] + completed.stderr[-3000:]
    result = json.loads(result_path.read_text(encoding="utf-8"))
    assert result["amplitude"] == pytest.approx(0.03)  # the amplitude slider edited the spec
    assert result["amplitude_edits"] == 1  # one edit (one undo step in the app)
    # side by side: the spec's mapping (stripes: surface), tessellated and per pixel
    assert {"tessellated:surface", "per-pixel:surface"} <= set(result["displaced_textures"])
    assert result["displaced_failures"] == 0 and result["displaced_error"] is None
