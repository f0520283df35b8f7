"""A minimal imgui app holding only the material panel, driven by the imgui test engine.

Run by ``test_material_gui.py`` in a subprocess (it needs a display: Xvfb in CI):
``python gui_material_app.py RESULT.json [displacement [SHOT.png]]``. The test function opens
the panel, waits for the previews, edits the material (height slider, mapping combo), drags on
the image to orbit, switches the mesh and the side-by-side view, and writes what it saw to
RESULT.json.
The ``displacement`` scenario (a run of its own: the test engine stops a test after 60 s)
picks the plane, sets the displacement amplitude and shows the tessellated and per-pixel
previews side by side; with SHOT.png it then writes the window's last frame there (the
docs' ``docs/images/gui-material.png``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from imgui_bundle import hello_imgui, imgui
from imgui_bundle.immapp import testing

from designer.gui.panels.material import MaterialPanel
from designer.spec import load_spec

ROOT = Path(__file__).resolve().parents[2]


class App:
    def __init__(self, full: int = 48) -> None:
        self.spec = load_spec(ROOT / "presets" / "stripes.json")
        self.panel = MaterialPanel(draft=24, full=full)
        self.ctx: Any = None
        self.edits = 0

    def post_init(self) -> None:
        import moderngl

        self.ctx = moderngl.create_context()
        self.panel.post_init(self.ctx)

    def before_exit(self) -> None:
        self.panel.release()

    def gui(self) -> None:
        imgui.set_next_window_pos(imgui.ImVec2(0, 0), imgui.Cond_.once)  # whole, not clipped
        imgui.set_next_window_size(imgui.ImVec2(900, 600), imgui.Cond_.once)
        imgui.begin("Material")
        edited = self.panel.gui(self.spec)
        if edited is not None:
            self.spec = edited
            self.edits += 1
        imgui.end()


def main(result_path: str, scenario: str = "material", shot: str = "") -> None:
    app = App(full=160 if shot else 48)  # the screenshot's images sharp, the tests' quick
    result: dict[str, Any] = {}

    def wait_for_previews(ctx: imgui.test_engine.TestContext) -> None:
        for _ in range(300):
            if app.panel.up_to_date:
                return
            ctx.yield_()
        raise AssertionError("the previews never finished rendering")

    def test(ctx: imgui.test_engine.TestContext) -> None:
        ctx.set_ref("//Material")
        wait_for_previews(ctx)
        result["textures"] = sorted(app.panel._textures)
        result["error"] = app.panel.error
        ctx.item_input_value("Height", 0.02)
        ctx.yield_(2)
        result["height"] = app.spec.material.height
        ctx.combo_click("Mapping/solid")
        ctx.yield_(2)
        result["mapping"] = app.spec.material.mapping
        yaw = app.panel.camera.yaw
        ctx.item_drag_with_delta("##orbit", imgui.ImVec2(50, 20))
        ctx.yield_(2)
        result["yaw_change"] = app.panel.camera.yaw - yaw
        result["pitch"] = app.panel.camera.pitch
        ctx.combo_click("Mesh/torus")
        ctx.yield_(3)
        result["meshes"] = sorted(k for k in app.panel._meshes)
        ctx.item_click("All three side by side")
        ctx.yield_(3)
        result["compare"] = app.panel.compare
        wait_for_previews(ctx)
        result["final_textures"] = sorted(app.panel._textures)
        result["edits"] = app.edits
        result["failures"] = app.panel.render_failures
        result["final_error"] = app.panel.error

    def test_displacement(ctx: imgui.test_engine.TestContext) -> None:
        ctx.set_ref("//Material")
        ctx.combo_click("Mesh/plane")  # 128 triangles: quick to tessellate and to relief-map
        ctx.yield_(2)
        wait_for_previews(ctx)
        ctx.item_input_value("Amplitude", 0.03)  # one edit, then side by side
        ctx.yield_(2)
        result["amplitude"] = app.spec.material.displacement.amplitude
        result["amplitude_edits"] = app.edits
        ctx.combo_click("Displacement/side by side")
        ctx.yield_(2)
        wait_for_previews(ctx)
        result["displaced_textures"] = sorted(app.panel._textures)
        result["displaced_failures"] = app.panel.render_failures
        result["displaced_error"] = app.panel.error

    params = hello_imgui.RunnerParams()
    params.app_window_params.window_title = "material panel test"
    params.app_window_params.window_geometry.size = (960, 640)
    params.callbacks.show_gui = app.gui
    params.callbacks.post_init = app.post_init
    params.callbacks.before_exit = app.before_exit
    params.ini_disable = True
    params.fps_idling.enable_idling = False
    chosen = test_displacement if scenario == "displacement" else test
    testing.run(test_function=chosen, runner_params=params)
    if shot:
        from PIL import Image

        pixels = hello_imgui.final_app_window_screenshot()
        result["shot"] = bool(pixels is not None and pixels.size)
        if result["shot"]:
            Image.fromarray(pixels[..., :3].copy()).save(shot)
    Path(result_path).write_text(json.dumps(result), encoding="utf-8")


if __name__ == "__main__":
    main(*sys.argv[1:4])
