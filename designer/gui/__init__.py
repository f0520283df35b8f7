"""The Gabor Designer GUI (imgui-bundle): ``run_gui`` and the modules behind it.

- Pure modules, no window, unit-tested: ``state`` (the design, undo, region operations),
  ``canvas`` (geometry of the spectrum plane), ``interaction`` (mouse -> edits), ``history``,
  ``files`` (recovery, presets), ``preview`` (progressive preview), ``messages`` (refusals in
  the panels' words), ``worker`` and ``jobs`` (background work).
- The app: ``session`` (what a panel receives), ``panels/`` (one module per window),
  ``widgets``, ``actions`` (files, undo, exit), ``dialogs``, ``frame`` (per-frame updates),
  ``replay`` (scripted drag), and ``app``, the hello_imgui application that ties them together.

See ``designer/gui/README.md``.
"""

from __future__ import annotations

__all__ = ["run_gui"]


def run_gui(
    spec_path: str | None,
    frames: int | None = None,
    screenshot: str | None = None,
    replay_drag: bool = False,
) -> int:
    """Run the GUI; see :func:`designer.gui.app.run_gui` (imported lazily: imgui is heavy)."""
    from designer.gui.app import run_gui as _run

    return _run(spec_path, frames, screenshot, replay_drag)
