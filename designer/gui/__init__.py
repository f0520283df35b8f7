"""The Gabor Designer GUI (imgui-bundle): ``run_gui`` and the pure modules behind it.

The pure modules (``canvas``, ``history``, ``files``, ``state``, ``interaction``, ``preview``,
``worker``) need no window and are unit-tested; ``app`` is the hello_imgui application.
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
