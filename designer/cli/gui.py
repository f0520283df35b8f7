"""``gui``: the interactive designer (needs a display)."""

from __future__ import annotations

import os
from typing import Annotated

import typer

from .base import (
    EXIT_BAD_INPUT,
    app,
    error_line,
)

__all__ = ["HEADLESS_HINT", "gui"]


HEADLESS_HINT = (
    "the GUI needs a display (DISPLAY is not set; or run it under xvfb-run); headless: "
    "gabor-designer render SPEC -o out.png | spectrum SPEC -o plot.png | "
    "gallery presets -o out/gallery | preview SPEC -o sphere.png"
)


@app.command()
def gui(
    spec_path: Annotated[
        str | None, typer.Argument(metavar="[SPEC]", help="Spec file to open.")
    ] = None,
    frames: Annotated[
        int | None,
        typer.Option(help="Exit after N frames (automation).", metavar="N", show_default=False),
    ] = None,
    screenshot: Annotated[
        str | None,
        typer.Option(help="Write the final frame as PNG.", metavar="PATH", show_default=False),
    ] = None,
    replay_drag: Annotated[
        bool, typer.Option(help="Replay a scripted region drag and report frame times.")
    ] = False,
) -> None:
    """Open the designer: paint frequency regions, see the noise and its spectrum live.

    Example: gabor-designer gui presets/wood-grain.json
    """
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        error_line(HEADLESS_HINT)
        raise typer.Exit(EXIT_BAD_INPUT)
    if frames is not None and frames < 1:
        raise typer.BadParameter(f"{frames} is out of range; allowed: >= 1", param_hint="--frames")
    from ..gui.app import run_gui

    status = run_gui(spec_path, frames=frames, screenshot=screenshot, replay_drag=replay_drag)
    if status:
        raise typer.Exit(status)
