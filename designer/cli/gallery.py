"""``gallery``: batch-render presets (images, spectra, contact sheet, web page)."""

from __future__ import annotations

from typing import Annotated

import typer

from .base import (
    AntialiasOption,
    BackendName,
    BackendOption,
    app,
)

__all__ = ["gallery"]


@app.command()
def gallery(
    inputs: Annotated[
        list[str], typer.Argument(metavar="PRESETS...", help="Preset files or folders of them.")
    ],
    output: Annotated[
        str, typer.Option("--output", "-o", metavar="OUT_DIR", help="Output folder.")
    ] = "out/gallery",
    size: Annotated[int, typer.Option(help="Longer side of each render, pixels.")] = 512,
    jobs: Annotated[
        int, typer.Option("--jobs", "-j", help="Parallel render processes (0: one per core).")
    ] = 1,
    force: Annotated[bool, typer.Option(help="Render again even if nothing changed.")] = False,
    backend: BackendOption = BackendName.auto,
    antialias: AntialiasOption = False,
) -> None:
    """Batch-render presets: EXR, PNG and spectrum per preset, a contact sheet and a web page.

    Example: gabor-designer gallery presets -o out/gallery --size 512
    """
    from pathlib import Path

    from ..gallery import gallery_command

    status = gallery_command(
        [Path(item) for item in inputs], Path(output), size, jobs, force, backend.value, antialias
    )
    if status:
        raise typer.Exit(status)
