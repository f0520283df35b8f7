"""``bake`` (texture sets), ``preview`` (material on a mesh) and ``export`` (shaders)."""

from __future__ import annotations

import os
import sys
import time
import warnings
from enum import StrEnum
from typing import Annotated

import typer
from rich.text import Text

from .base import (
    AntialiasOption,
    BackendName,
    BackendOption,
    SeedOption,
    _check_output_path,
    _console,
    _one_line,
    _output_directories,
    _override,
    app,
    parse_size,
)

__all__ = ["ExportTargetName", "NormalName", "bake", "export_command", "preview"]


class NormalName(StrEnum):
    """Normal-map convention of ``bake``."""

    opengl = "opengl"
    directx = "directx"


@app.command()
def bake(
    spec_path: Annotated[str, typer.Argument(metavar="SPEC", help="The noise spec.")],
    output: Annotated[
        str, typer.Option("--output", "-o", metavar="DIR", help="Output folder (created).")
    ],
    size: Annotated[
        str,
        typer.Option("--size", "-s", metavar="N", help="Texture size in pixels, N or WxH."),
    ] = "1024",
    tile: Annotated[
        bool,
        typer.Option(
            "--tile/--no-tile",
            help="Periodic over view.window so every map tiles (default), or the spec as is.",
        ),
    ] = True,
    normal: Annotated[
        NormalName,
        typer.Option(help="Normal map convention: opengl (+Y up, glTF's) or directx (G down)."),
    ] = NormalName.opengl,
    backend: BackendOption = BackendName.auto,
    seed: SeedOption = None,
    antialias: AntialiasOption = False,
) -> None:
    """Bake a texture set: NAME_height.exr, _albedo/_roughness/_metalness/_orm/_normal.png,
    NAME.gltf (a plane with the PBR material) and NAME.json (the effective spec).

    Example: gabor-designer bake presets/stone-floor.json -o out/stone --size 2048
    """
    from ..baking import bake as bake_texture_set
    from ..spec import load_spec

    width, height = parse_size(size)
    if min(width, height) < 2:
        raise typer.BadParameter(f"{size!r}: each side must be >= 2", param_hint="'--size'")
    if os.path.exists(output) and not os.path.isdir(output):
        raise typer.BadParameter(f"{output} is a file; expected a folder", param_hint="'-o'")
    spec = load_spec(spec_path)
    if seed is not None:
        spec = _override(spec, "--seed", seed=seed)
    if tile:
        from ..spec import SpecError, replace

        try:  # a period too small for the kernel: the file's view.window is at fault
            replace(spec, view={**spec.view.model_dump(mode="json"), "periodic": True})
        except SpecError as error:
            problem = error.problems[0]
            raise ValueError(
                f"{spec_path}: {problem.field}: {problem.message} (or bake with --no-tile)"
            ) from None
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with _output_directories([os.path.join(output, "x")]):
            result = bake_texture_set(
                spec,
                output,
                (width, height),
                tile=tile,
                normal=normal.value,
                backend=backend.value,
                antialias=antialias,
            )
    for warning in caught:
        sys.stderr.write(f"warning: {_one_line(str(warning.message))}\n")
    elapsed = time.perf_counter() - start
    console = _console()
    console.print(
        Text(
            f"baked {spec.name!r} {width}x{height} ({'tileable' if tile else 'not tileable'}, "
            f"{normal.value} normals, backend {backend.value}) in {elapsed:.3f} s"
        )
    )
    for role, path in result.files.items():
        console.print(Text(f"wrote {path} ({role})"))


# --------------------------------------------------------------------------------------------
# preview (material on a mesh)


@app.command()
def preview(
    spec_path: Annotated[str, typer.Argument(metavar="SPEC", help="The noise spec.")],
    output: Annotated[str, typer.Option("--output", "-o", metavar="OUT.png", help="Output PNG.")],
    mesh: Annotated[
        str, typer.Option(help="sphere, torus, plane or an OBJ file.", metavar="MESH")
    ] = "sphere",
    mapping: Annotated[
        str | None,
        typer.Option(
            help="uv, surface, solid or all (side by side); default: the spec's material.",
            show_default=False,
        ),
    ] = None,
    size: Annotated[int, typer.Option(help="Side of each square image, pixels.")] = 512,
) -> None:
    """Render the material preview (noise driving albedo, roughness, metalness, bump) offscreen.

    Example: gabor-designer preview presets/wood-grain.json -o out/wood.png --mapping all
    """
    from ..material.command import preview_command

    status = preview_command(spec_path, output, mesh=mesh, mapping=mapping, size=size)
    if status:
        raise typer.Exit(status)


# --------------------------------------------------------------------------------------------
# export (shaders)


class ExportTargetName(StrEnum):
    """Exported shader kind (``designer.export.TARGETS``)."""

    glsl = "glsl"
    shadertoy = "shadertoy"
    webgl = "webgl"


@app.command("export")
def export_command(
    spec_path: Annotated[
        str, typer.Argument(metavar="SPEC", help="Spec file (JSON).", show_default=False)
    ],
    output: Annotated[
        str,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="Output file: .glsl (glsl), .shadertoy.glsl (shadertoy) or .html (webgl).",
            show_default=False,
        ),
    ],
    target: Annotated[
        ExportTargetName | None,
        typer.Option(
            help="glsl: a GLSL 3.30+ library defining gn_noise (no uniforms); shadertoy: a "
            "GLSL ES 3.00 mainImage; webgl: a standalone WebGL2 page with pan and zoom. "
            "Default: from FILE's suffix.",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Export a design as a self-contained shader: GLSL library, ShaderToy pass or WebGL page.

    Example: gabor-designer export presets/wood-grain.json -o out/wood.glsl
    """
    from ..export import target_for_path, write_shader
    from ..spec import load_spec

    _check_output_path(output)
    if target is None:
        try:
            chosen = target_for_path(output).name
        except ValueError as error:
            raise typer.BadParameter(str(error), param_hint="'--target'") from None
    else:
        chosen = target.value
    spec = load_spec(spec_path)
    start = time.perf_counter()
    try:
        with _output_directories([output]):
            write_shader(spec, output, chosen)
    except ValueError as error:  # e.g. a view beyond 32-bit cells
        raise ValueError(f"{spec_path}: {error}") from None
    elapsed = time.perf_counter() - start
    size = os.path.getsize(output)
    _console().print(
        Text(f"exported {spec.name!r} as {chosen} to {output} ({size} bytes) in {elapsed:.3f} s")
    )
