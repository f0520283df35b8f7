"""``render`` and ``validate``: spec files to images, and checking spec files."""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time
from collections.abc import Iterator, Sequence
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
    import numpy as np
    from numpy.typing import NDArray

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
            "Repeat for several outputs of one render. With --frames: a video (.mp4, .gif) or "
            "an image sequence (name_%04d.png, or name.exr for name_0000.exr ...).",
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
    at_time: Annotated[
        float | None,
        typer.Option(
            "--time",
            metavar="T",
            help="Frame time of an animated spec, seconds (with --frames: the first frame's; "
            "default 0, the still noise).",
            show_default=False,
        ),
    ] = None,
    frames: Annotated[
        int | None,
        typer.Option(
            "--frames",
            metavar="N",
            help="Render an animation of N frames, t = T + i / FPS, to each OUT.",
            show_default=False,
        ),
    ] = None,
    fps: Annotated[
        float, typer.Option("--fps", metavar="FPS", help="Frames per second of --frames.")
    ] = 24.0,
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

    With --frames N the spec's animation is rendered frame by frame (--time, --fps) into a
    video or an image sequence, written only once every frame is done.

    Example: gabor-designer render presets/default.json -o out/default.png --size 1024
    """
    from ..imageio import image_kind, read_render_info, read_spec_from_image, write_images
    from ..scaleout import scheduler_address
    from ..spec import load_spec
    from ..video import is_video

    outputs = list(output)
    times = _check_time_options(at_time, frames, fps)
    for path in outputs:
        if frames is None:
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
        recorded_time = info.get("time")
        if at_time is None and frames is None and isinstance(recorded_time, int | float):
            if not isinstance(recorded_time, bool) and math.isfinite(recorded_time):
                at_time = float(recorded_time)  # the frame the image shows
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
        if frames is not None and is_video(path):
            continue  # a video shows the value (checked with the other animation outputs)
        if requested_channels is not None and image_kind(path) == "float":
            if os.path.splitext(path)[1].lower() != ".exr":
                raise typer.BadParameter(
                    f"{path}: a TIFF holds one float channel; write the channels to an .exr",
                    param_hint="'--channels'",
                )

    filtered = default_antialias if antialias is None else antialias
    if times is not None:
        if tile is not None or scheduler is not None or jobs != 1:
            raise typer.BadParameter(
                "an animation renders whole frames; drop --tile, --jobs and --scheduler",
                param_hint="'--frames'",
            )
        _render_animation(
            spec,
            width,
            height,
            effective_window,
            outputs,
            times,
            fps,
            backend,
            filtered,
            requested_channels,
            bits,
        )
        return
    address = scheduler_address(scheduler)
    if tile is not None or address is not None or jobs != 1:
        if at_time is not None:
            raise typer.BadParameter(
                "a tiled render shows the still noise; render one frame without --tile, "
                "--jobs and --scheduler",
                param_hint="'--time'",
            )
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
        spec, width, height, effective_window, backend, filtered, rendered, at_time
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
    if at_time is not None:
        written_info["time"] = at_time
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
            f"(seed {spec.seed}, backend {backend.value}{', anti-aliased' if filtered else ''}"
            f"{f', t = {at_time:g} s' if at_time is not None else ''}) "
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


def _check_time_options(
    at_time: float | None, frames: int | None, fps: float
) -> list[float] | None:
    """The frame times of ``--frames`` (None for one still render), the options checked."""
    from ..animation import check_time
    from ..video import frame_times

    if at_time is not None:
        try:
            check_time(at_time)
        except ValueError:
            raise typer.BadParameter(
                f"{at_time} is out of range; allowed: finite seconds", param_hint="'--time'"
            ) from None
    if not (math.isfinite(fps) and fps > 0):
        raise typer.BadParameter(f"{fps:g} is out of range; allowed: > 0", param_hint="'--fps'")
    if frames is None:
        return None
    if frames < 1:
        raise typer.BadParameter(
            f"{frames} is out of range; allowed: integer >= 1", param_hint="'--frames'"
        )
    return [float(t) for t in frame_times(frames, fps, at_time or 0.0)]


def _render_animation(
    spec: NoiseSpec,
    width: int,
    height: int,
    window: Sequence[float],
    outputs: Sequence[str],
    times: Sequence[float],
    fps: float,
    backend: BackendName,
    antialias: bool,
    channels: tuple[str, ...] | None,
    bits: int,
) -> None:
    """``render --frames``: every frame rendered once and written to each output (a video or
    an image sequence); all outputs staged, then renamed together (all or nothing)."""
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeRemainingColumn

    from ..atomic import commit
    from ..progress import progress_bar
    from ..video import check_animation_output, is_video, sequence_paths, write_frames

    for path in outputs:
        try:
            check_animation_output(path, width, height)
        except ValueError as error:
            raise typer.BadParameter(str(error), param_hint="'-o'") from None
    rendered: tuple[str, ...] | None = channels  # videos and PNGs show the value
    if channels is not None and "value" not in channels:
        rendered = (*channels, "value")
    info: dict[str, object] = {"window": list(window), "backend": backend.value, "fps": fps}
    if antialias:
        info["antialias"] = True
    errors = Console(stderr=True, soft_wrap=True, highlight=False)
    started = time.perf_counter()
    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
    )
    frames_cache: list[object] = []
    with output_directories(outputs), progress_bar(*columns, console=errors) as bar:
        task = bar.add_task("frames", total=len(times) * len(outputs))

        def frames_of(store: bool, path: str) -> Iterator[NDArray[np.float32]]:
            for index, moment in enumerate(times):
                if index < len(frames_cache):
                    image = frames_cache[index]
                else:
                    image, _ = render_for_cli(
                        spec, width, height, window, backend, antialias, rendered, moment
                    )
                    if store:
                        frames_cache.append(image)
                bar.advance(task)
                yield _frame_for_output(image, channels, rendered, path)  # type: ignore[arg-type]

        with contextlib.ExitStack() as stack:
            pending: list[tuple[str, str]] = []
            for number, path in enumerate(outputs):
                # later outputs reuse the frames (kept only when there is a later output)
                pending += write_frames(
                    path,
                    frames_of(number < len(outputs) - 1, path),
                    spec,
                    fps,
                    len(times),
                    bits=bits,
                    render_info={**info, "times": list(times)},
                    channels=channels if _takes_channels(path) else None,
                    stack=stack,
                )
            for temp, target in pending:  # every output staged: all of them, or none
                commit(temp, target)
    seconds = time.perf_counter() - started
    console = make_console()
    console.print(
        Text(
            f"rendered {spec.name!r} {len(times)} frames {width}x{height} over "
            f"{format_window(window)} (t = {times[0]:g} to {times[-1]:g} s at {fps:g} fps, "
            f"seed {spec.seed}, backend {backend.value}) in {seconds:.3f} s"
        )
    )
    for path in outputs:
        if is_video(path):
            console.print(Text(f"wrote {path} ({len(times)} frames)"))
        else:
            names = sequence_paths(path, len(times))
            console.print(Text(f"wrote {names[0]} .. {names[-1]} ({len(times)} frames)"))


def _takes_channels(path: str) -> bool:
    """Whether an animation output holds the --channels (an EXR sequence) or the value alone
    (a video, or a sequence of PNGs)."""
    from ..imageio import image_kind
    from ..video import is_video

    return not is_video(path) and image_kind(path) == "float"


def _frame_for_output(
    image: NDArray[np.float32],
    channels: tuple[str, ...] | None,
    rendered: tuple[str, ...] | None,
    path: str,
) -> NDArray[np.float32]:
    """The part of a rendered frame an output takes: the channels asked for (EXR), else the
    value (videos, PNGs)."""
    if channels is None or rendered is None:
        return image
    if not _takes_channels(path):
        return image[:, :, rendered.index("value")]
    return image[:, :, : len(channels)]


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
