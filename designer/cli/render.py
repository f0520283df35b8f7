"""``render`` and ``validate``: spec files to images, and checking spec files."""

from __future__ import annotations

import contextlib
import os
import sys
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.text import Text

from .base import (
    DEFAULT_RENDER_SIZE,
    EXIT_BAD_INPUT,
    BackendName,
    BackendOption,
    JobsOption,
    SchedulerOption,
    SeedOption,
    WindowOption,
    app,
    check_bits,
    check_output_path,
    describe_output,
    error_line,
    format_window,
    make_console,
    os_error_message,
    output_directories,
    override_spec,
    parse_channels,
    parse_size,
    parse_window,
    render_for_cli,
    with_window,
)

if TYPE_CHECKING:
    from ..spec import NoiseSpec

__all__ = ["render", "validate"]


@app.command()
def render(
    output: Annotated[
        list[str],
        typer.Option(
            "--output",
            "-o",
            metavar="OUT",
            help="Output image: .png (colormapped 8/16-bit) or .exr/.tif/.tiff (float32 n). "
            "Repeat for several outputs of one render.",
            show_default=False,
        ),
    ],
    spec_path: Annotated[
        str | None,
        typer.Argument(
            metavar="SPEC",
            help="Spec file (JSON). Omit it with --from.",
            show_default=False,
        ),
    ] = None,
    size: Annotated[
        str | None,
        typer.Option(
            "--size",
            "-s",
            metavar="WxH",
            help="Image size in pixels, WxH or N (default 512x512, or the --from image's size).",
            show_default=False,
        ),
    ] = None,
    window: WindowOption = None,
    backend: BackendOption = BackendName.auto,
    seed: SeedOption = None,
    bits: Annotated[int, typer.Option(help="Bits per channel of PNG outputs: 8 or 16.")] = 8,
    antialias: Annotated[
        bool | None,
        typer.Option(
            "--antialias/--no-antialias",
            help="Filter each kernel analytically with a Gaussian pixel filter (std half a "
            "pixel): no aliasing above the Nyquist frequency (default off, or as the --from "
            "image was rendered).",
            show_default=False,
        ),
    ] = None,
    channels: Annotated[
        str | None,
        typer.Option(
            "--channels",
            metavar="LIST",
            help="Float channels of the EXR outputs, comma-separated from value, phase, "
            "intensity (e.g. value,phase,intensity): the value, arg Z / 2 pi + 0.5 and "
            "|Z| / sigma, as EXR channels of those names (default: one channel Y, the value). "
            "PNGs show the value.",
            show_default=False,
        ),
    ] = None,
    tile: Annotated[
        int | None,
        typer.Option(
            "--tile",
            metavar="N",
            help="Render in N x N pixel tiles (64 to 8192, a multiple of 64) into tiled, "
            "zip-compressed EXRs, never holding the whole image (EXR outputs only; default "
            "1024 with --scheduler or --jobs).",
            show_default=False,
        ),
    ] = None,
    jobs: JobsOption = 1,
    scheduler: SchedulerOption = None,
    from_image: Annotated[
        str | None,
        typer.Option(
            "--from",
            metavar="IMAGE",
            help="Re-render from the spec embedded in an image written by this tool "
            "(its size and window are the defaults).",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Render a spec to image files (type from each OUT's extension).

    With --tile, --jobs or --scheduler the image is rendered in tiles (locally, or on a Dask
    cluster's workers) and assembled into tiled EXRs: same pixels wherever it runs.

    Example: gabor-designer render presets/default.json -o out/default.png --size 1024
    """
    from ..imageio import image_kind, read_render_info, read_spec_from_image, write_images
    from ..scaleout import scheduler_address
    from ..spec import load_spec

    outputs = list(output)
    for path in outputs:
        image_kind(path)
        check_output_path(path)
    check_bits(bits)
    requested_channels = parse_channels(channels) if channels is not None else None
    requested_size = parse_size(size) if size is not None else None
    requested_window = parse_window(window) if window is not None else None

    if from_image is not None:
        if spec_path is not None:
            raise typer.BadParameter(
                f"give a SPEC or --from IMAGE, not both (got {spec_path} and {from_image})",
                param_hint="'--from'",
            )
        spec = read_spec_from_image(from_image)
        info = read_render_info(from_image)
        default_size = (int(info["width"]), int(info["height"]))
        if requested_channels is None and isinstance(info.get("channels"), list):
            with contextlib.suppress(typer.BadParameter, TypeError):
                requested_channels = parse_channels(",".join(info["channels"]))
        default_window: Sequence[float] = spec.view.window
        default_antialias = info.get("antialias") is True
        if isinstance(info.get("window"), list):
            with contextlib.suppress(typer.BadParameter, TypeError, ValueError, OverflowError):
                default_window = parse_window(info["window"])  # a bad one is not used
    elif spec_path is None:
        raise typer.BadParameter("missing SPEC (or --from IMAGE)", param_hint="'SPEC'")
    else:
        spec = load_spec(spec_path)
        default_size = DEFAULT_RENDER_SIZE
        default_window = spec.view.window
        default_antialias = False

    width, height = requested_size or default_size
    effective_window = requested_window or tuple(default_window)
    if seed is not None:
        spec = override_spec(spec, "--seed", seed=seed)
    spec = with_window(spec, effective_window, "--window")
    for path in outputs:
        if requested_channels is not None and image_kind(path) == "float":
            if os.path.splitext(path)[1].lower() != ".exr":
                raise typer.BadParameter(
                    f"{path}: a TIFF holds one float channel; write the channels to an .exr",
                    param_hint="'--channels'",
                )

    filtered = default_antialias if antialias is None else antialias
    address = scheduler_address(scheduler)
    if tile is not None or address is not None or jobs != 1:
        _render_in_tiles(
            spec,
            width,
            height,
            effective_window,
            outputs,
            tile,
            jobs,
            address,
            backend,
            filtered,
            requested_channels,
        )
        return
    rendered: tuple[str, ...] | None = requested_channels
    if requested_channels is not None and "value" not in requested_channels:
        if any(image_kind(path) == "display" for path in outputs):
            rendered = (*requested_channels, "value")  # what the PNGs show
    image, render_seconds = render_for_cli(
        spec, width, height, effective_window, backend, filtered, rendered
    )
    start = time.perf_counter()
    value = None
    if requested_channels is not None and rendered != requested_channels:
        image, value = image[:, :, : len(requested_channels)], image[:, :, -1]
    written_info: dict[str, object] = {
        "window": list(effective_window),
        "backend": backend.value,
    }
    if filtered:
        written_info["antialias"] = True
    with output_directories(outputs):
        write_images(
            outputs,
            image,
            spec,
            bits,
            render_info=written_info,
            channels=requested_channels,
            value=value,
        )
    write_seconds = time.perf_counter() - start

    console = make_console()
    console.print(
        Text(
            f"rendered {spec.name!r} {width}x{height} over {format_window(effective_window)} "
            f"(seed {spec.seed}, backend {backend.value}{', anti-aliased' if filtered else ''}) "
            f"in {render_seconds:.3f} s"
        )
    )
    for path in outputs:
        described = describe_output(path, bits, spec, requested_channels)
        console.print(Text(f"wrote {path} ({described})"))
    console.print(Text(f"written in {write_seconds:.3f} s"), style="dim")


# --------------------------------------------------------------------------------------------
# validate


@app.command()
def validate(
    files: Annotated[
        list[str],
        typer.Argument(
            metavar="SPEC...",
            help="Spec files (JSON), or images with an embedded spec (.png/.exr/.tif/.tiff).",
            show_default=False,
        ),
    ],
) -> None:
    """Check spec files; print every problem, one line each, and "ok: FILE" for good ones.

    Image maps of fields (version 4) are read and checked too. Exit status 2 if any file is
    bad. Example: gabor-designer validate presets/*.json
    """
    from ..fields import check_maps
    from ..imageio import SUPPORTED_EXTENSIONS, read_spec_from_image
    from ..spec import SpecError, load_spec

    bad = 0
    for path in files:
        try:
            if os.path.splitext(path)[1].lower() in SUPPORTED_EXTENSIONS:
                read_spec_from_image(path)
            else:
                check_maps(load_spec(path))  # version 4: the fields' image maps too
        except SpecError as error:
            bad += 1
            for line in error.lines():
                error_line(line)
        except (OSError, ValueError) as error:
            bad += 1
            message = os_error_message(error) if isinstance(error, OSError) else str(error)
            error_line(message)
        else:
            sys.stdout.write(f"ok: {path}\n")
    sys.stdout.flush()
    if bad:
        raise typer.Exit(EXIT_BAD_INPUT)


def _render_in_tiles(
    spec: NoiseSpec,
    width: int,
    height: int,
    window: Sequence[float],
    outputs: Sequence[str],
    tile: int | None,
    jobs: int,
    address: str | None,
    backend: BackendName,
    antialias: bool,
    channels: tuple[str, ...] | None,
) -> None:
    """``render`` in tiles (``--tile``/``--jobs``/``--scheduler``), into tiled EXRs."""
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn

    from ..progress import progress_bar
    from ..scaleout import DEFAULT_TILE, check_tile, connect, render_tiled

    for path in outputs:
        if os.path.splitext(path)[1].lower() != ".exr":
            raise typer.BadParameter(
                f"{path}: a tiled render writes EXR only (.exr); render PNGs without --tile, "
                "--jobs and --scheduler",
                param_hint="'-o'",
            )
    side = DEFAULT_TILE if tile is None else tile
    try:
        check_tile(side)
    except ValueError as error:
        raise typer.BadParameter(str(error).removeprefix("tile: "), param_hint="'--tile'") from None
    if jobs < 0:
        raise typer.BadParameter(f"{jobs} is out of range; allowed: >= 0", param_hint="'--jobs'")
    client = connect(address) if address is not None else None  # before anything is written
    info: dict[str, object] = {"window": list(window)}
    if antialias:
        info["antialias"] = True
    errors = Console(stderr=True, soft_wrap=True, highlight=False)
    try:
        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn())
        with output_directories(outputs), progress_bar(*columns, console=errors) as bar:
            where = "cluster" if client is not None else f"{jobs} job{'s' * (jobs != 1)}"
            task = bar.add_task(f"tiles ({where})", total=None)

            def advance(done: int, total: int) -> None:
                bar.update(task, completed=done, total=total)

            result = render_tiled(
                spec,
                width,
                height,
                window,
                outputs,
                tile=side,
                backend=backend.value,
                antialias=antialias,
                channels=channels,
                render_info=info,
                jobs=jobs,
                client=client,
                progress=advance,
            )
    finally:
        if client is not None:
            client.close()
    console = make_console()
    used = "+".join(result.backends)
    console.print(
        Text(
            f"rendered {spec.name!r} {width}x{height} over {format_window(window)} "
            f"(seed {spec.seed}, backend {used}{', anti-aliased' if antialias else ''}) in "
            f"{result.tiles} tiles of {side}x{side} ({where}) in {result.seconds:.3f} s"
        )
    )
    if len(result.backends) > 1:
        sys.stderr.write(
            "warning: the workers rendered tiles on both backends (they agree to rounding, "
            "not bit for bit); the EXR's render info names the first tile's backend\n"
        )
    for path in outputs:
        described = describe_output(path, 8, spec, channels)
        console.print(Text(f"wrote {path} ({described}, tiled)"))
