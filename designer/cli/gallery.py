"""``gallery``: batch-render presets (images, spectra, contact sheet, web page)."""

from __future__ import annotations

from typing import Annotated

import typer

from .base import (
    AntialiasOption,
    BackendName,
    BackendOption,
    JobsOption,
    SchedulerOption,
    app,
)

__all__ = ["gallery"]


@app.command()
def gallery(
    inputs: Annotated[
        list[str] | None,
        typer.Argument(
            metavar="[PRESETS]...",
            help="Preset files or folders of them (default: the bundled presets).",
            show_default=False,
        ),
    ] = None,
    output: Annotated[
        str, typer.Option("--output", "-o", metavar="OUT_DIR", help="Output folder.")
    ] = "out/gallery",
    size: Annotated[int, typer.Option(help="Longer side of each render, pixels.")] = 512,
    jobs: JobsOption = 1,
    force: Annotated[bool, typer.Option(help="Render again even if nothing changed.")] = False,
    backend: BackendOption = BackendName.auto,
    antialias: AntialiasOption = False,
    scheduler: SchedulerOption = None,
) -> None:
    """Batch-render presets: EXR, PNG and spectrum per preset, a contact sheet and a web page.

    With --scheduler the presets render on a Dask cluster's workers (same files, same cache).

    With no PRESETS, the presets bundled with the package (the GUI's preset library).

    Example: gabor-designer gallery presets -o out/gallery --size 512
    """
    from pathlib import Path

    from ..gallery import gallery_command
    from ..resources import presets_folder
    from ..scaleout import scheduler_address

    status = gallery_command(
        [Path(item) for item in inputs] if inputs else [presets_folder()],
        Path(output),
        size,
        jobs,
        force,
        backend.value,
        antialias,
        scheduler=scheduler_address(scheduler),
    )
    if status:
        raise typer.Exit(status)
