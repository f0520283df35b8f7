"""``bake`` (texture sets), ``preview`` (material on a mesh) and ``export`` (shaders)."""

from __future__ import annotations

import os
import sys
import time
import warnings
from collections.abc import Sequence
from enum import StrEnum
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.text import Text

from .base import (
    EXIT_FAILURE,
    AntialiasOption,
    BackendName,
    BackendOption,
    JobsOption,
    SchedulerOption,
    SeedOption,
    app,
    check_output_path,
    connect_scheduler,
    make_console,
    one_line,
    output_directories,
    override_spec,
    parse_size,
)

if TYPE_CHECKING:
    from ..spec import NoiseSpec

__all__ = ["ExportTargetName", "NormalName", "bake", "export_command", "preview"]


class NormalName(StrEnum):
    """Normal-map convention of ``bake``."""

    opengl = "opengl"
    directx = "directx"


@app.command()
def bake(
    spec_paths: Annotated[
        list[str],
        typer.Argument(
            metavar="SPEC...",
            help="The noise spec, or several (each baked into DIR under its own name).",
        ),
    ],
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
    jobs: JobsOption = 1,
    scheduler: SchedulerOption = None,
    displace: Annotated[
        int | None,
        typer.Option(
            metavar="N",
            help="Also write NAME_displaced.gltf: the plane as 8*2^N quads per side displaced "
            "by material.displacement (N 0 to 10).",
            show_default=False,
        ),
    ] = None,
    amplitude: Annotated[
        float | None,
        typer.Option(
            metavar="A",
            help="With --displace: material.displacement.amplitude (object units per sigma, "
            "-1 to 1).",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Bake a texture set: NAME_height.exr, _albedo/_roughness/_metalness/_orm/_normal.png,
    NAME.gltf (a plane with the PBR material) and NAME.json (the effective spec); with
    --displace also NAME_displaced.gltf (the plane displaced by the noise).

    Several specs are baked as a batch (a progress bar; a failed bake is reported, the others
    go on, exit 1): on --jobs local processes, or on a Dask cluster with --scheduler.

    Example: gabor-designer bake presets/stone-floor.json -o out/stone --size 2048
    """
    from ..baking import bake as bake_texture_set
    from ..scaleout import scheduler_address

    width, height = parse_size(size)
    if min(width, height) < 2:
        raise typer.BadParameter(f"{size!r}: each side must be >= 2", param_hint="'--size'")
    if os.path.exists(output) and not os.path.isdir(output):
        raise typer.BadParameter(f"{output} is a file; expected a folder", param_hint="'-o'")
    if amplitude is not None and displace is None:
        raise typer.BadParameter("needs --displace", param_hint="'--amplitude'")
    specs = [_bake_spec(path, seed, tile, amplitude, displace) for path in spec_paths]
    if len(specs) > 1 or scheduler_address(scheduler) is not None or jobs != 1:
        status = _bake_batch(
            spec_paths,
            specs,
            output,
            (width, height),
            tile,
            normal,
            backend,
            antialias,
            jobs,
            scheduler,
            displace,
        )
        if status:
            raise typer.Exit(status)
        return
    spec = specs[0]
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with output_directories([os.path.join(output, "x")]):
            result = bake_texture_set(
                spec,
                output,
                (width, height),
                tile=tile,
                normal=normal.value,
                backend=backend.value,
                antialias=antialias,
                displace=displace,
            )
    for warning in caught:
        sys.stderr.write(f"warning: {one_line(str(warning.message))}\n")
    elapsed = time.perf_counter() - start
    console = make_console()
    console.print(
        Text(
            f"baked {spec.name!r} {width}x{height} ({'tileable' if tile else 'not tileable'}, "
            f"{normal.value} normals, backend {backend.value}) in {elapsed:.3f} s"
        )
    )
    for role, path in result.files.items():
        console.print(Text(f"wrote {path} ({role})"))


def _bake_spec(
    spec_path: str,
    seed: int | None,
    tile: bool,
    amplitude: float | None = None,
    displace: int | None = None,
) -> NoiseSpec:
    """The spec of one SPEC argument, ``--seed`` and ``--amplitude`` folded in, its period
    checked for ``--tile`` and its displacement for ``--displace``."""
    from ..baking import check_displace
    from ..spec import SpecError, load_spec, replace

    spec = load_spec(spec_path)
    if seed is not None:
        spec = override_spec(spec, "--seed", seed=seed)
    if amplitude is not None:
        material = spec.material.model_dump(mode="json")
        material["displacement"]["amplitude"] = amplitude
        spec = override_spec(spec, "--amplitude", material=material)
    if displace is not None:
        try:
            check_displace(spec, displace)
        except ValueError as error:
            message = str(error).removeprefix("displace: ")
            if "amplitude is 0" in message:
                raise ValueError(f"{spec_path}: {message}") from None
            raise typer.BadParameter(message, param_hint="'--displace'") from None
    if tile:
        try:  # a period too small for the kernel: the file's view.window is at fault
            replace(spec, view={**spec.view.model_dump(mode="json"), "periodic": True})
        except SpecError as error:
            problem = error.problems[0]
            raise ValueError(
                f"{spec_path}: {problem.field}: {problem.message} (or bake with --no-tile)"
            ) from None
    return spec


def _bake_batch(
    spec_paths: Sequence[str],
    specs: Sequence[NoiseSpec],
    output: str,
    size: tuple[int, int],
    tile: bool,
    normal: NormalName,
    backend: BackendName,
    antialias: bool,
    jobs: int,
    scheduler: str | None,
    displace: int | None = None,
) -> int:
    """Bake several specs (or one on a pool or cluster); returns the exit status (0 or 1)."""
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn

    from ..baking import file_stem
    from ..progress import progress_bar
    from ..scaleout import BakeRequest, bake_one, run_tasks, worker_count
    from ..spec import dumps_spec

    if jobs < 0:
        raise typer.BadParameter(f"{jobs} is out of range; allowed: >= 0", param_hint="'--jobs'")
    stems: dict[str, str] = {}
    for path, spec in zip(spec_paths, specs, strict=True):
        stem = file_stem(spec.name)
        if stem in stems:
            raise ValueError(
                f"{path}: name {spec.name!r} gives the same files ({stem}_*) as {stems[stem]}; "
                "rename one or bake them into different folders"
            )
        stems[stem] = path
    client = connect_scheduler(scheduler)  # before anything is written
    try:
        workers = worker_count(client, jobs)
        directory = os.path.abspath(output)
        requests = [
            (
                BakeRequest(
                    dumps_spec(spec),
                    path,
                    directory,
                    size[0],
                    size[1],
                    tile,
                    normal.value,
                    backend.value,
                    antialias,
                    displace,
                ),
            )
            for path, spec in zip(spec_paths, specs, strict=True)
        ]
        where = f"cluster, {workers} worker threads" if client is not None else f"{workers} jobs"
        start = time.perf_counter()
        failed = 0
        console = make_console()
        errors = Console(stderr=True, soft_wrap=True, highlight=False)
        with output_directories([os.path.join(output, "x")]):
            columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn())
            with progress_bar(*columns, console=errors) as bar:
                task = bar.add_task(f"bake ({where})", total=len(requests))
                for index, outcome, error in run_tasks(
                    bake_one,
                    requests,
                    jobs=jobs,
                    client=client,
                    names=[f"bake-{stem}" for stem in stems],
                ):
                    path, spec = spec_paths[index], specs[index]
                    message = (
                        outcome.error
                        if error is None
                        else (one_line(f"worker failed: {type(error).__name__}: {error}"))
                    )
                    if message is not None:
                        failed += 1
                        errors.print(Text(f"bake failed: {spec.name} ({path}): {message}"))
                    else:
                        console.print(
                            Text(
                                f"baked {spec.name!r} {size[0]}x{size[1]} (backend "
                                f"{outcome.backend}) in {outcome.seconds:.3f} s: "
                                f"{len(outcome.files)} files"
                            )
                        )
                    bar.advance(task)
    finally:
        if client is not None:
            client.close()
    elapsed = time.perf_counter() - start
    console.print(
        Text(
            f"baked {len(specs) - failed} of {len(specs)} texture sets into {output} "
            f"({where}) in {elapsed:.3f} s"
        )
    )
    return EXIT_FAILURE if failed else 0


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
    hlsl = "hlsl"
    wgsl = "wgsl"
    osl = "osl"
    mtlx = "mtlx"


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
            help="Output file: .glsl (glsl), .shadertoy.glsl (shadertoy), .html (webgl), "
            ".hlsl, .wgsl, .osl or .mtlx (the target of that name; mtlx also writes its two "
            "function files beside it, and a design with image fields its field texture "
            "<name>_fields.exr where the target takes textures).",
            show_default=False,
        ),
    ],
    target: Annotated[
        ExportTargetName | None,
        typer.Option(
            help="glsl: a GLSL 3.30+ library defining gn_noise (no uniforms; image fields: "
            "one texture input, written beside); shadertoy: a GLSL ES 3.00 mainImage "
            "(procedural fields only); webgl: a standalone WebGL2 page with pan and zoom "
            "(field maps embedded); "
            "hlsl: HLSL (Unity, Unreal); wgsl: WGSL (WebGPU, three.js); osl: an OSL shader "
            "(Cycles, RenderMan, Arnold); mtlx: a MaterialX 1.39 node with GLSL and OSL "
            "implementations. Default: from FILE's suffix.",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Export a design as a self-contained shader: GLSL, ShaderToy, WebGL, HLSL, WGSL, OSL or
    MaterialX.

    Example: gabor-designer export presets/wood-grain.json -o out/wood.glsl
    """
    from ..export import companion_files, field_texture_file, target_for_path, write_shader
    from ..spec import load_spec

    check_output_path(output)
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
        with output_directories([output]):
            write_shader(spec, output, chosen)
    except ValueError as error:  # e.g. a view beyond 32-bit cells
        raise ValueError(f"{spec_path}: {error}") from None
    elapsed = time.perf_counter() - start
    size = os.path.getsize(output)
    texture = field_texture_file(spec, chosen)
    beside = ", ".join(
        [*companion_files(spec, chosen)]
        + ([f"the field texture {texture}, to bind as u_field_atlas"] if texture else [])
    )
    make_console().print(
        Text(
            f"exported {spec.name!r} as {chosen} to {output} ({size} bytes"
            + (f"; beside it {beside}" if beside else "")
            + f") in {elapsed:.3f} s"
        )
    )
