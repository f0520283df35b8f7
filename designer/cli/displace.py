"""``gabor-designer displace``: a mesh subdivided and displaced by the noise, with its material."""

from __future__ import annotations

import math
import os
import time
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.text import Text

from .base import (
    BackendName,
    BackendOption,
    app,
    check_output_path,
    make_console,
    output_directories,
)

if TYPE_CHECKING:
    import moderngl

__all__ = ["displace"]


@app.command()
def displace(
    spec_path: Annotated[str, typer.Argument(metavar="SPEC", help="The noise spec.")],
    output: Annotated[
        str,
        typer.Option(
            "--output",
            "-o",
            metavar="OUT",
            help="Output mesh: OUT.glb (binary glTF, textures inside), OUT.gltf (one JSON "
            "file) or OUT.obj (with OUT.mtl, and the maps for the uv mapping).",
            show_default=False,
        ),
    ],
    mesh: Annotated[
        str, typer.Option(help="sphere, torus, plane or an OBJ file.", metavar="MESH")
    ] = "sphere",
    subdivide: Annotated[
        int,
        typer.Option(
            metavar="N",
            help="Subdivision levels, 0 to 12: built-in meshes get 2^N times their segments "
            "and rings, OBJ triangles are split into 4^N.",
        ),
    ] = 2,
    amplitude: Annotated[
        float | None,
        typer.Option(
            metavar="A",
            help="Object units per sigma, -1 to 1; default the spec's "
            "material.displacement.amplitude.",
            show_default=False,
        ),
    ] = None,
    texture_size: Annotated[
        int, typer.Option(metavar="PX", help="Width of the baked maps (uv mapping), 2 to 16384.")
    ] = 1024,
    backend: BackendOption = BackendName.auto,
) -> None:
    """Write a subdivided mesh displaced by the noise: p + A (n(p) - midlevel) along the normal.

    The noise is evaluated in the spec's material mapping (uv, surface or solid), exactly as the
    material preview does; normals are recomputed from the displaced faces. The material comes
    along: baked maps for the uv mapping, vertex colours for the 3D mappings.

    Example: gabor-designer displace presets/wood-grain.json --mesh sphere --subdivide 3
    --amplitude 0.05 -o out/wood.glb
    """
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn

    from ..material.displace import displace_mesh, subdivided_mesh
    from ..material.mesh_files import MESH_SUFFIXES, write_mesh
    from ..progress import progress_bar
    from ..spec import MAX_DISPLACEMENT, load_spec

    check_output_path(output)
    suffix = os.path.splitext(output)[1].lower()
    if suffix not in MESH_SUFFIXES:
        raise typer.BadParameter(
            f"{output}: expected a mesh file ending in {', '.join(MESH_SUFFIXES)}",
            param_hint="'-o'",
        )
    if amplitude is not None and not (
        math.isfinite(amplitude) and abs(amplitude) <= MAX_DISPLACEMENT
    ):
        raise typer.BadParameter(
            f"{amplitude} is out of range; allowed: -{MAX_DISPLACEMENT:g} to {MAX_DISPLACEMENT:g}",
            param_hint="'--amplitude'",
        )
    if not 2 <= texture_size <= 16384:
        raise typer.BadParameter(
            f"{texture_size} is out of range; allowed: 2 to 16384", param_hint="'--texture-size'"
        )
    spec = load_spec(spec_path)
    start = time.perf_counter()
    try:
        source = subdivided_mesh(mesh, subdivide)
    except ValueError as error:
        if str(error).startswith("subdivide:"):
            raise typer.BadParameter(
                str(error).removeprefix("subdivide: "), param_hint="'--subdivide'"
            ) from None
        raise
    errors = Console(stderr=True, soft_wrap=True, highlight=False)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn())
    with progress_bar(*columns, console=errors, transient=True) as bar:
        task = bar.add_task("displace (vertices)", total=source.vertex_count)
        displaced = displace_mesh(
            spec,
            source,
            amplitude,
            on_progress=lambda done: bar.update(task, completed=done),
            ctx=_vertex_context(backend),
        )
    with output_directories([output]):
        files = write_mesh(
            output, spec, displaced.mesh, displaced.values, texture_size, backend.value
        )
    elapsed = time.perf_counter() - start
    make_console().print(
        Text(
            f"displaced {spec.name!r} on {source.name} ({source.vertex_count:,} vertices, "
            f"{source.triangle_count:,} triangles, {spec.material.mapping} mapping) by "
            f"A = {displaced.amplitude:g} around midlevel {displaced.midlevel:g} in "
            f"{elapsed:.3f} s: {', '.join(str(path) for path in files)}"
        )
    )


def _vertex_context(backend: BackendName) -> moderngl.Context | None:
    """The GL context the vertices are displaced in: ``--backend gpu`` only (the shared
    headless renderer's, made current); ``auto`` and ``cpu`` keep the numpy reference."""
    if backend != BackendName.gpu:
        return None
    from ..api import BackendUnavailable, shared_gpu_renderer

    try:
        ctx = shared_gpu_renderer().ctx
    except BackendUnavailable as error:
        raise typer.BadParameter(str(error), param_hint="'--backend'") from None
    ctx.__enter__()  # make it current, as designer.gpu.context.in_own_context does
    return ctx
