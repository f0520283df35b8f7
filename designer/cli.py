"""The ``gabor-designer`` command line (also ``python -m designer``).

Commands
--------
``render SPEC -o OUT [-o OUT2 ...]``
    Render a spec to images; the type comes from each OUT's extension (``.png`` colormapped
    8/16-bit, ``.exr`` / ``.tif`` / ``.tiff`` float32 ``n``). ``--from IMAGE`` re-renders from
    the spec embedded in an image written by this tool. ``--channels value,phase,intensity``
    writes those float channels (named so) into the EXR outputs.
``validate SPEC...``
    Check spec files (or images with an embedded spec); every problem is reported.
``spectrum SPEC -o plot.png``
    Render and plot the noise, its measured spectrum and the analytic spectrum, with the
    fidelity score.
``schema [-o FILE]``
    Print or write the JSON Schema of the spec format.
``preview SPEC -o OUT.png [--mesh sphere|torus|plane|FILE.obj] [--mapping uv|surface|solid|all]``
    Render the material preview of a spec on a mesh, offscreen.
``gui [SPEC] [--frames N] [--screenshot PATH] [--replay-drag]``
    The interactive designer (needs a display; says so in one line without one).
``bake SPEC -o DIR [--size N] [--no-tile] [--normal opengl|directx]``
    Bake a tileable texture set (height EXR, albedo, roughness, metalness, normal PNGs) and a
    glTF 2.0 plane using it (``designer.bake``).
``gallery PRESETS... -o OUT_DIR``
    Batch-render presets (EXR, PNG, spectrum thumbnail), a contact sheet and a web page;
    incremental unless ``--force``.
``export SPEC -o FILE [--target glsl|shadertoy|webgl]``
    Export the design as a self-contained shader: a GLSL library, a ShaderToy image pass or
    a standalone WebGL2 page (target from FILE's suffix when omitted).
``fit IMAGE -o SPEC.json [--regions N] [--window X0 Y0 X1 Y1] [--size N]``
    Fit a spec (regions, bandwidth, colormap) to an exemplar image (``designer.fit``) and print
    the fit quality beside the best single isotropic band's.

Exit status and errors
----------------------
0 on success; 2 on bad input (an invalid spec, a bad option value or option syntax, an
unreadable file, an unsupported extension); 1 otherwise (a GPU backend that was asked for and
cannot be used, or an unexpected error). Every error is **one line** on stderr,
``error: <message>``; an invalid spec names the file, the field and the allowed range. Nothing
is half-written: outputs go through temporary files that are renamed into place only when
complete, and are removed on failure. Set ``GABOR_DESIGNER_DEBUG=1`` to get a traceback for
unexpected errors.

The embedded spec
-----------------
An image's embedded spec is the *effective* one: ``--seed`` and ``--window`` are folded into it
(``seed``, ``view.window``), so the image's spec alone reproduces the image at its pixel size
(and ``render --from IMAGE`` does exactly that). For a periodic spec the window is the period,
so ``--window`` is not folded in: the image shows the same periodic noise over the requested
window, which is recorded in the image's render info (and ``--from`` uses it).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import sys
import time
import warnings
from collections.abc import Iterator, Sequence
from enum import StrEnum
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer
from numpy.typing import NDArray
from rich.console import Console
from rich.text import Text
from typer.core import TyperGroup

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .spec import NoiseSpec
    from .spectrum import SpectrumReport

__all__ = ["MAX_SIDE", "app", "main", "parse_size", "parse_window", "spectrum_figure"]

MAX_SIDE = 16384
"""Largest image side, pixels."""

DEFAULT_RENDER_SIZE = (512, 512)
EXIT_BAD_INPUT = 2
EXIT_FAILURE = 1
DEBUG_VARIABLE = "GABOR_DESIGNER_DEBUG"


# --------------------------------------------------------------------------------------------
# One-line errors


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _error_line(message: str) -> None:
    sys.stderr.write(f"error: {_one_line(message)}\n")
    sys.stderr.flush()


def _os_error_message(error: OSError) -> str:
    if error.filename is not None and error.strerror:
        return f"{os.fsdecode(error.filename)}: {error.strerror}"
    return str(error)


def _is_click_exception(error: BaseException) -> bool:
    """Click's ``ClickException`` (typer vendors click; found without a private import)."""
    return any(cls.__name__ == "ClickException" for cls in type(error).__mro__) and hasattr(
        error, "format_message"
    )


def _report(error: BaseException) -> int:
    """Print ``error`` as one line on stderr and return the exit status for it."""
    from .api import BackendUnavailable

    if _is_click_exception(error):
        click_error: Any = error
        if type(error).__name__ == "NoArgsIsHelpError":
            sys.stderr.write(click_error.format_message().rstrip("\n") + "\n")
            return int(click_error.exit_code)
        message = click_error.format_message()
        ctx = getattr(error, "ctx", None)
        if ctx is not None and hasattr(ctx, "command_path"):
            message = f"{_one_line(message)} (see '{ctx.command_path} --help')"
        _error_line(message)
        return int(click_error.exit_code)
    if isinstance(error, typer.Abort):
        _error_line("aborted")
        return EXIT_FAILURE
    if isinstance(error, BackendUnavailable | NotImplementedError):
        _error_line(str(error))
        return EXIT_FAILURE
    if isinstance(error, OSError):
        _error_line(_os_error_message(error))
        return EXIT_BAD_INPUT
    if isinstance(error, ValueError):  # SpecError, unsupported extension, missing spec, ...
        _error_line(str(error))
        return EXIT_BAD_INPUT
    _error_line(
        f"unexpected {type(error).__name__}: {error} (set {DEBUG_VARIABLE}=1 for a traceback)"
    )
    return EXIT_FAILURE


class _Group(TyperGroup):
    """Runs the commands and turns every error into one line and an exit status."""

    def main(
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        windows_expand_args: bool = True,
        **extra: Any,
    ) -> Any:
        try:
            result = super().main(
                args=args,
                prog_name=prog_name,
                complete_var=complete_var,
                standalone_mode=False,
                windows_expand_args=windows_expand_args,
                **extra,
            )
            code = result if isinstance(result, int) and not isinstance(result, bool) else 0
        except Exception as error:
            if os.environ.get(DEBUG_VARIABLE) and not _is_click_exception(error):
                raise
            code = _report(error)
        if standalone_mode:
            sys.exit(code)
        return code


app = typer.Typer(
    cls=_Group,
    name="gabor-designer",
    help="Design, check and render procedural Gabor noise (Lagae et al. 2009).",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class BackendName(StrEnum):
    """Renderer choice (``designer.api.render``'s ``backend``)."""

    auto = "auto"
    gpu = "gpu"
    cpu = "cpu"


# Options shared by several commands.
BackendOption = Annotated[
    BackendName, typer.Option(help="Renderer: auto (GPU, else CPU), gpu or cpu.")
]
SeedOption = Annotated[
    int | None, typer.Option(help="Override the spec's seed (0 to 2^32-1).", show_default=False)
]
AntialiasOption = Annotated[
    bool,
    typer.Option(
        "--antialias/--no-antialias",
        help="Filter each kernel analytically with a Gaussian pixel filter (std half a pixel): "
        "no aliasing of content above the Nyquist frequency.",
    ),
]
WindowOption = Annotated[
    tuple[float, float, float, float] | None,
    typer.Option(
        metavar="X0 Y0 X1 Y1",
        help="Region shown, noise units (default: the spec's view.window).",
        show_default=False,
    ),
]


# --------------------------------------------------------------------------------------------
# Option parsing


_SIZE = re.compile(r"^\s*(\d+)\s*(?:[xX×]\s*(\d+))?\s*$")


def parse_size(text: str, option: str = "--size") -> tuple[int, int]:
    """Parse ``"WxH"`` or ``"N"`` (square) into ``(width, height)``.

    Parameters
    ----------
    text : str
    option : str
        Option name for the error message.

    Returns
    -------
    (int, int)

    Raises
    ------
    typer.BadParameter
        Not of that form, or a side outside 1 to :data:`MAX_SIDE`.
    """
    match = _SIZE.match(text)
    if match is None:
        raise typer.BadParameter(
            f"{text!r} is not a size; expected WxH or N (e.g. 512x256 or 512)",
            param_hint=f"'{option}'",
        )
    width = int(match.group(1))
    height = int(match.group(2)) if match.group(2) is not None else width
    for side in (width, height):
        if not 1 <= side <= MAX_SIDE:
            raise typer.BadParameter(
                f"{text!r}: side {side} is out of range; allowed: 1 to {MAX_SIDE}",
                param_hint=f"'{option}'",
            )
    return width, height


def parse_window(values: Sequence[float], option: str = "--window") -> tuple[float, ...]:
    """Check a window ``(x0, y0, x1, y1)``: finite, ``x0 < x1``, ``y0 < y1``.

    Raises
    ------
    typer.BadParameter
    """
    window = tuple(float(v) for v in values)
    hint = f"'{option}'"
    shown = " ".join(f"{v:g}" for v in window)
    if len(window) != 4:
        raise typer.BadParameter(f"expected 4 numbers x0 y0 x1 y1, got {shown}", param_hint=hint)
    if not all(math.isfinite(v) for v in window):
        raise typer.BadParameter(f"{shown}: values must be finite", param_hint=hint)
    x0, y0, x1, y1 = window
    if not (x0 < x1 and y0 < y1):
        raise typer.BadParameter(f"{shown}: need x0 < x1 and y0 < y1", param_hint=hint)
    return window


def _check_bits(bits: int) -> int:
    if bits not in (8, 16):
        raise typer.BadParameter(f"{bits} is not allowed; expected 8 or 16", param_hint="'--bits'")
    return bits


def _override(spec: NoiseSpec, option: str, **changes: Any) -> NoiseSpec:
    """``replace(spec, **changes)``, errors reported against the command-line option."""
    from .spec import SpecError, replace

    try:
        return replace(spec, **changes)
    except SpecError as error:
        message = "; ".join(problem.message for problem in error.problems) or str(error)
        raise typer.BadParameter(message, param_hint=f"'{option}'") from None


def _with_window(spec: NoiseSpec, window: Sequence[float], option: str) -> NoiseSpec:
    if tuple(float(v) for v in window) == tuple(spec.view.window):
        return spec
    if spec.view.periodic:  # the window is the period: keep it, render over --window
        return spec
    view = {"window": [float(v) for v in window], "z": spec.view.z}
    return _override(spec, option, view=view)


def _check_output_path(path: str) -> None:
    if os.path.isdir(path):
        raise typer.BadParameter(f"{path} is a directory; expected a file", param_hint="'-o'")


@contextlib.contextmanager
def _output_directories(paths: Sequence[str]) -> Iterator[None]:
    """Create the outputs' missing directories; remove those created if the block fails."""
    created: list[str] = []
    try:
        for path in paths:
            directory = os.path.dirname(os.path.abspath(path))
            missing: list[str] = []
            while directory and not os.path.exists(directory):
                missing.append(directory)
                parent = os.path.dirname(directory)
                if parent == directory:
                    break
                directory = parent
            for folder in reversed(missing):
                os.mkdir(folder)
                created.append(folder)
        yield
    except BaseException:
        for folder in reversed(created):
            with contextlib.suppress(OSError):
                os.rmdir(folder)  # only if still empty
        raise


def _console() -> Console:
    return Console(file=sys.stdout, soft_wrap=True, highlight=False)


def _render(
    spec: NoiseSpec,
    width: int,
    height: int,
    window: Sequence[float],
    backend: BackendName,
    antialias: bool = False,
    channels: Sequence[str] | None = None,
) -> tuple[NDArray[np.float32], float]:
    """Render and time it; the CPU-fallback warning of backend "auto" goes to stderr."""
    from .api import render

    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        image = render(
            spec,
            width,
            height,
            window=tuple(window),
            backend=backend.value,
            antialias=antialias,
            channels=channels,
        )
    elapsed = time.perf_counter() - start
    for warning in caught:
        sys.stderr.write(f"warning: {_one_line(str(warning.message))}\n")
    return image, elapsed


def _format_window(window: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:g}" for v in window) + "]"


def _describe_output(
    path: str, bits: int, spec: NoiseSpec, channels: Sequence[str] | None = None
) -> str:
    from .imageio import image_kind

    value = f"phasor {spec.output.profile}" if spec.output.phasor else "n"
    if image_kind(path) == "float":
        if channels is not None:
            return f"float32 channels {', '.join(channels)} (value: {value})"
        return f"float32 {value}"
    return f"{bits}-bit colormapped {value}"


def _parse_channels(text: str) -> tuple[str, ...]:
    from .phasor import check_channels

    try:
        return check_channels(text)
    except ValueError as error:
        message = str(error).removeprefix("channels: ")
        raise typer.BadParameter(message, param_hint="'--channels'") from None


# --------------------------------------------------------------------------------------------
# render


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

    Example: gabor-designer render presets/default.json -o out/default.png --size 1024
    """
    from .imageio import image_kind, read_render_info, read_spec_from_image, write_images
    from .spec import load_spec

    outputs = list(output)
    for path in outputs:
        image_kind(path)
        _check_output_path(path)
    _check_bits(bits)
    requested_channels = _parse_channels(channels) if channels is not None else None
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
                requested_channels = _parse_channels(",".join(info["channels"]))
        default_window: Sequence[float] = spec.view.window
        default_antialias = info.get("antialias") is True
        if isinstance(info.get("window"), list):
            with contextlib.suppress(typer.BadParameter, TypeError, ValueError):
                default_window = parse_window(info["window"])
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
        spec = _override(spec, "--seed", seed=seed)
    spec = _with_window(spec, effective_window, "--window")
    for path in outputs:
        if requested_channels is not None and image_kind(path) == "float":
            if os.path.splitext(path)[1].lower() != ".exr":
                raise typer.BadParameter(
                    f"{path}: a TIFF holds one float channel; write the channels to an .exr",
                    param_hint="'--channels'",
                )

    filtered = default_antialias if antialias is None else antialias
    rendered: tuple[str, ...] | None = requested_channels
    if requested_channels is not None and "value" not in requested_channels:
        if any(image_kind(path) == "display" for path in outputs):
            rendered = (*requested_channels, "value")  # what the PNGs show
    image, render_seconds = _render(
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
    with _output_directories(outputs):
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

    console = _console()
    console.print(
        Text(
            f"rendered {spec.name!r} {width}x{height} over {_format_window(effective_window)} "
            f"(seed {spec.seed}, backend {backend.value}{', anti-aliased' if filtered else ''}) "
            f"in {render_seconds:.3f} s"
        )
    )
    for path in outputs:
        described = _describe_output(path, bits, spec, requested_channels)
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

    Exit status 2 if any file is bad. Example: gabor-designer validate presets/*.json
    """
    from .imageio import SUPPORTED_EXTENSIONS, read_spec_from_image
    from .spec import SpecError, load_spec

    bad = 0
    for path in files:
        try:
            if os.path.splitext(path)[1].lower() in SUPPORTED_EXTENSIONS:
                read_spec_from_image(path)
            else:
                load_spec(path)
        except SpecError as error:
            bad += 1
            for line in error.lines():
                _error_line(line)
        except (OSError, ValueError) as error:
            bad += 1
            message = _os_error_message(error) if isinstance(error, OSError) else str(error)
            _error_line(message)
        else:
            sys.stdout.write(f"ok: {path}\n")
    sys.stdout.flush()
    if bad:
        raise typer.Exit(EXIT_BAD_INPUT)


# --------------------------------------------------------------------------------------------
# spectrum


def spectrum_figure(
    spec: NoiseSpec,
    image: NDArray[np.floating[Any]],
    report: SpectrumReport,
    window: Sequence[float] | None = None,
) -> Figure:
    """The spectrum plot: noise, measured spectrum, analytic spectrum, side by side.

    Parameters
    ----------
    spec : NoiseSpec
    image : ndarray of float, shape (H, W)
        The rendered noise ``n``.
    report : SpectrumReport
        ``designer.spectrum.spectrum_report(spec, image, spacing)``.
    window : (x0, y0, x1, y1), optional
        The window ``image`` covers, noise units; default ``spec.view.window``.

    Returns
    -------
    matplotlib.figure.Figure
        Three panel axes labelled ``"noise"``, ``"measured"`` and ``"analytic"`` (plus one
        colour bar shared by the two spectra, on one log scale); the title holds the fidelity
        score. Not attached to pyplot: save it with ``figure.savefig``.
    """
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    from .colormap import apply_colormap
    from .spectrum import FIDELITY_THRESHOLD, display_extent, display_limits

    x0, y0, x1, y1 = tuple(window) if window is not None else spec.view.window
    figure = Figure(figsize=(15.0, 5.2), dpi=100, layout="constrained")
    noise_axes, measured_axes, analytic_axes = figure.subplots(1, 3)

    rgb = apply_colormap(
        np.asarray(image, dtype=np.float32),
        spec.colormap.resolved_stops(),
        spec.output.display_span,
    )
    noise_axes.imshow(rgb, extent=(x0, x1, y0, y1), origin="upper", interpolation="nearest")
    noise_axes.set_label("noise")
    height, width = np.shape(image)
    noise_axes.set_title(f"{spec.name} ({width}x{height}, seed {spec.seed})")
    noise_axes.set_xlabel("x (noise units)")
    noise_axes.set_ylabel("y (noise units)")

    fx, fy = report.fx, report.fy
    extent = display_extent(fx, fy)
    top = max(float(np.max(report.measured)), float(np.max(report.analytic)))
    if not top > 0:
        top = 1.0
    floor = top * 1e-4
    norm = LogNorm(vmin=floor, vmax=top)
    limit_x, limit_y = display_limits(fx, fy, report.analytic)
    shown = None
    for axes, values, label in (
        (measured_axes, report.measured, "measured"),
        (analytic_axes, report.analytic, "analytic"),
    ):
        shown = axes.imshow(
            np.maximum(values, floor),
            extent=extent,
            origin="lower",
            norm=norm,
            cmap="magma",
            interpolation="nearest",
        )
        axes.set_label(label)
        axes.set_title(
            f"{label} spectrum (Welch, {report.segment[1]}x{report.segment[0]} segments)"
            if label == "measured"
            else "analytic spectrum (expected Welch estimate)"
        )
        axes.set_xlabel("f_x (cycles/unit)")
        axes.set_ylabel("f_y (cycles/unit)")
        axes.set_xlim(-limit_x, limit_x)
        axes.set_ylim(-limit_y, limit_y)
    assert shown is not None
    figure.colorbar(
        shown, ax=[measured_axes, analytic_axes], label="power spectral density", shrink=0.9
    )
    if not report.comparable:
        verdict = report.verdict
    elif report.fidelity < FIDELITY_THRESHOLD:
        verdict = "matches theory"
    else:
        verdict = f"does not match theory (threshold {FIDELITY_THRESHOLD:g})"
    figure.suptitle(f"fidelity (TV distance) {report.fidelity:.3f} — {verdict}")
    return figure


@app.command()
def spectrum(
    spec_path: Annotated[
        str, typer.Argument(metavar="SPEC", help="Spec file (JSON).", show_default=False)
    ],
    output: Annotated[
        str,
        typer.Option(
            "--output", "-o", metavar="PLOT.png", help="Plot file (.png).", show_default=False
        ),
    ],
    size: Annotated[
        str,
        typer.Option("--size", "-s", metavar="N", help="Render size in pixels, N or WxH."),
    ] = "512",
    window: WindowOption = None,
    backend: BackendOption = BackendName.auto,
    seed: SeedOption = None,
    segment: Annotated[
        int, typer.Option(help="Welch segment side in pixels (finer spectrum, more noise).")
    ] = 64,
    antialias: AntialiasOption = False,
) -> None:
    """Plot the noise with its measured and analytic spectra and the fidelity score.

    Example: gabor-designer spectrum presets/default.json -o out/spectrum.png --size 512
    """
    from .imageio import META_SOFTWARE, META_SPEC, atomic_output, software_name
    from .spec import dumps_spec, load_spec
    from .spectrum import FIDELITY_THRESHOLD, spectrum_report

    if os.path.splitext(output)[1].lower() != ".png":
        raise typer.BadParameter(
            f"{output}: unsupported plot type; supported: .png", param_hint="'-o'"
        )
    _check_output_path(output)
    width, height = parse_size(size)
    if not 2 <= segment <= MAX_SIDE:
        raise typer.BadParameter(
            f"{segment} is out of range; allowed: 2 to {MAX_SIDE}", param_hint="'--segment'"
        )
    requested_window = parse_window(window) if window is not None else None
    spec = load_spec(spec_path)
    if seed is not None:
        spec = _override(spec, "--seed", seed=seed)
    effective_window = requested_window or spec.view.window
    spec = _with_window(spec, effective_window, "--window")

    image, render_seconds = _render(spec, width, height, effective_window, backend, antialias)
    x0, y0, x1, y1 = effective_window
    start = time.perf_counter()
    spacing = ((x1 - x0) / width, (y1 - y0) / height)
    pixel_filter = (spacing[0] / 2, spacing[1] / 2) if antialias else None
    report = spectrum_report(spec, image, spacing, segment, pixel_filter=pixel_filter)
    figure = spectrum_figure(spec, image, report, effective_window)
    metadata = {
        META_SOFTWARE: software_name(),
        META_SPEC: dumps_spec(spec),
        "gabor:fidelity": f"{report.fidelity:.6f}",
    }
    with _output_directories([output]), atomic_output(output) as temp:
        figure.savefig(temp, format="png", metadata=metadata)
    plot_seconds = time.perf_counter() - start

    if not report.comparable:
        verdict = report.verdict
    else:
        verdict = "matches theory" if report.matches else "does NOT match theory"
    console = _console()
    console.print(
        Text(
            f"rendered {spec.name!r} {width}x{height} over {_format_window(effective_window)} "
            f"(seed {spec.seed}, backend {backend.value}) in {render_seconds:.3f} s"
        )
    )
    console.print(
        Text(
            f"fidelity (TV distance) {report.fidelity:.3f} — {verdict} "
            f"(threshold {FIDELITY_THRESHOLD:g})"
        ),
        style="green" if report.matches else ("yellow" if report.comparable else "default"),
    )
    console.print(Text(f"wrote {output} in {plot_seconds:.3f} s"))


# --------------------------------------------------------------------------------------------
# schema


@app.command()
def schema(
    output: Annotated[
        str | None,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="Write to FILE instead of printing.",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Print the JSON Schema of the spec format (or write it to FILE).

    Example: gabor-designer schema -o noise-spec.schema.json
    """
    from .spec import json_schema, write_schema

    if output is None:
        sys.stdout.write(json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n")
        sys.stdout.flush()
        return
    _check_output_path(output)
    with _output_directories([output]):
        write_schema(output)
    _console().print(Text(f"wrote {output}"))


# --------------------------------------------------------------------------------------------
# gallery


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

    from .gallery import gallery_command

    status = gallery_command(
        [Path(item) for item in inputs], Path(output), size, jobs, force, backend.value, antialias
    )
    if status:
        raise typer.Exit(status)


# --------------------------------------------------------------------------------------------
# bake (texture set + glTF)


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
    from .baking import bake as bake_texture_set
    from .spec import load_spec

    width, height = parse_size(size)
    if min(width, height) < 2:
        raise typer.BadParameter(f"{size!r}: each side must be >= 2", param_hint="'--size'")
    if os.path.exists(output) and not os.path.isdir(output):
        raise typer.BadParameter(f"{output} is a file; expected a folder", param_hint="'-o'")
    spec = load_spec(spec_path)
    if seed is not None:
        spec = _override(spec, "--seed", seed=seed)
    if tile:
        from .spec import SpecError, replace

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
    from .material.command import preview_command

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
    from .export import target_for_path, write_shader
    from .spec import load_spec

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


# --------------------------------------------------------------------------------------------
# fit (noise by example)


@app.command("fit")
def fit_command(
    image_path: Annotated[
        str,
        typer.Argument(
            metavar="IMAGE",
            help="Exemplar image (PNG, JPEG, TIFF, EXR, ...; 8/16-bit or float, grey or colour).",
            show_default=False,
        ),
    ],
    output: Annotated[
        str,
        typer.Option(
            "--output", "-o", metavar="SPEC.json", help="Fitted spec (JSON).", show_default=False
        ),
    ],
    regions: Annotated[
        int, typer.Option(metavar="N", help="Most regions of the fitted spec, 1 to 16.")
    ] = 8,
    window: Annotated[
        tuple[float, float, float, float] | None,
        typer.Option(
            metavar="X0 Y0 X1 Y1",
            help="Noise-unit window the exemplar covers (the spec's view.window); default "
            "[0, 0, W/L, H/L] with L the longer side: the longer side is one unit.",
            show_default=False,
        ),
    ] = None,
    size: Annotated[
        int,
        typer.Option(
            metavar="N",
            help="Analysis size: the exemplar's longer side is resampled to at most N pixels "
            "(64 to 4096).",
        ),
    ] = 512,
    seed: Annotated[int, typer.Option(help="Seed of the fitted spec (0 to 2^32-1).")] = 0,
) -> None:
    """Fit a spec (regions, bandwidth and colormap) to an exemplar image (noise by example).

    Prints the fit quality: the total-variation distance between the exemplar's spectrum and
    the fitted spec's analytic spectrum, beside the best single isotropic band's.

    Example: gabor-designer fit photo.png -o photo.json --regions 8
    """
    from .fit import DEFAULT_SIZE, MAX_SIZE, MIN_SIDE, fit
    from .spec import MAX_REGIONS, UINT32_MAX, save_spec

    if os.path.splitext(output)[1].lower() != ".json":
        raise typer.BadParameter(
            f"{output}: unsupported spec file type; supported: .json", param_hint="'-o'"
        )
    _check_output_path(output)
    if not 1 <= regions <= MAX_REGIONS:
        raise typer.BadParameter(
            f"{regions} is out of range; allowed: 1 to {MAX_REGIONS}", param_hint="'--regions'"
        )
    if not MIN_SIDE <= size <= MAX_SIZE:
        raise typer.BadParameter(
            f"{size} is out of range; allowed: {MIN_SIDE} to {MAX_SIZE} (default {DEFAULT_SIZE})",
            param_hint="'--size'",
        )
    if not 0 <= seed <= UINT32_MAX:
        raise typer.BadParameter(
            f"{seed} is out of range; allowed: 0 to {UINT32_MAX}", param_hint="'--seed'"
        )
    bounds = parse_window(window) if window is not None else None
    result = fit(image_path, regions=regions, window=bounds, size=size, seed=seed)
    with _output_directories([output]):
        save_spec(result.spec, output)
    exemplar = result.exemplar
    height, width = exemplar.source_shape
    analysed_h, analysed_w = exemplar.shape
    console = _console()
    resampled = (
        ""
        if (analysed_h, analysed_w) == (height, width)
        else (f", analysed at {analysed_w}x{analysed_h}")
    )
    console.print(
        Text(
            f"fitted {result.spec.name!r} to {image_path} ({width}x{height}{resampled}, window "
            f"{_format_window(exemplar.window)}, Welch {result.segment}x{result.segment} "
            f"segments) in {result.seconds:.2f} s"
        )
    )
    spec = result.spec
    console.print(
        Text(f"  {len(spec.regions)} regions, bandwidth a = {spec.kernel.bandwidth:g} per unit")
    )
    for index, region in enumerate(spec.regions):
        f_lo, f_hi = region.frequency
        t_lo, t_hi = region.orientation
        console.print(
            Text(
                f"    {index + 1}: F [{f_lo:g}, {f_hi:g}] cycles/unit, theta [{t_lo:g}, {t_hi:g}] "
                f"deg, weight {region.weight:g}"
            )
        )
    band = result.baseline.regions[0].frequency
    console.print(
        Text(
            f"fit quality (TV distance of the spectra, 0 = identical): {result.fidelity:.3f}; "
            f"best single isotropic band (F [{band[0]:g}, {band[1]:g}], a = "
            f"{result.baseline.kernel.bandwidth:g}): {result.baseline_fidelity:.3f}"
        )
    )
    console.print(Text(f"wrote {output}"))


# --------------------------------------------------------------------------------------------
# gui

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
        _error_line(HEADLESS_HINT)
        raise typer.Exit(EXIT_BAD_INPUT)
    if frames is not None and frames < 1:
        raise typer.BadParameter(f"{frames} is out of range; allowed: >= 1", param_hint="--frames")
    from .gui.app import run_gui

    status = run_gui(spec_path, frames=frames, screenshot=screenshot, replay_drag=replay_drag)
    if status:
        raise typer.Exit(status)


def main(argv: Sequence[str] | None = None) -> None:
    """Console-script entry point (``gabor-designer``); exits with the command's status.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; default ``sys.argv[1:]``.
    """
    app(args=list(argv) if argv is not None else None)
