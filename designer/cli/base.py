"""The command-line app, its one-line errors and the options and helpers the commands share."""

from __future__ import annotations

import contextlib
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
from typer.core import TyperGroup

from ..spec.errors import one_line

if TYPE_CHECKING:
    from ..spec import NoiseSpec

__all__ = [
    "DEFAULT_RENDER_SIZE",
    "EXIT_BAD_INPUT",
    "EXIT_FAILURE",
    "EXIT_INTERRUPTED",
    "MAX_SIDE",
    "BackendName",
    "app",
    "main",
    "parse_size",
    "parse_window",
]

MAX_SIDE = 16384
"""Largest image side, pixels."""

DEFAULT_RENDER_SIZE = (512, 512)
EXIT_BAD_INPUT = 2
EXIT_FAILURE = 1
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report a command stopped by Ctrl-C
DEBUG_VARIABLE = "GABOR_DESIGNER_DEBUG"


# --------------------------------------------------------------------------------------------
# One-line errors


def error_line(message: str) -> None:
    sys.stderr.write(f"error: {one_line(message)}\n")
    sys.stderr.flush()


def os_error_message(error: OSError) -> str:
    if error.filename is not None and error.strerror:
        return f"{os.fsdecode(error.filename)}: {error.strerror}"
    return str(error)


def _is_click_exception(error: BaseException) -> bool:
    """Click's ``ClickException`` (typer vendors click; found without a private import)."""
    return any(cls.__name__ == "ClickException" for cls in type(error).__mro__) and hasattr(
        error, "format_message"
    )


def _interrupted() -> int:
    """Ctrl-C: one line, exit 130. The batch commands have cancelled their queued tasks on
    the way out (pool futures, cluster futures); every file written so far is whole (each is
    written to a temporary name and renamed)."""
    error_line("interrupted: queued work cancelled; the files written so far are complete")
    return EXIT_INTERRUPTED


def _report(error: BaseException) -> int:
    """Print ``error`` as one line on stderr and return the exit status for it."""
    from ..api import BackendUnavailable

    if _is_click_exception(error):
        click_error: Any = error
        if type(error).__name__ == "NoArgsIsHelpError":
            sys.stderr.write(click_error.format_message().rstrip("\n") + "\n")
            return int(click_error.exit_code)
        message = click_error.format_message()
        ctx = getattr(error, "ctx", None)
        if ctx is not None and hasattr(ctx, "command_path"):
            message = f"{one_line(message)} (see '{ctx.command_path} --help')"
        error_line(message)
        return int(click_error.exit_code)
    if isinstance(error, typer.Abort) and isinstance(error.__cause__, KeyboardInterrupt):
        return _interrupted()  # click turns Ctrl-C into Abort
    if isinstance(error, typer.Abort):
        error_line("aborted")
        return EXIT_FAILURE
    if isinstance(error, BackendUnavailable | NotImplementedError):
        error_line(str(error))
        return EXIT_FAILURE
    if isinstance(error, OSError):
        error_line(os_error_message(error))
        return EXIT_BAD_INPUT
    if isinstance(error, ValueError):  # SpecError, unsupported extension, missing spec, ...
        error_line(str(error))
        return EXIT_BAD_INPUT
    error_line(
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
            if code == EXIT_INTERRUPTED:  # typer turns Ctrl-C into Exit(130)
                _interrupted()
        except KeyboardInterrupt:
            code = _interrupted()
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
SchedulerOption = Annotated[
    str | None,
    typer.Option(
        "--scheduler",
        metavar="ADDRESS",
        envvar="DASK_SCHEDULER_ADDRESS",
        show_envvar=True,
        help="Run the tasks on the Dask distributed cluster of this scheduler (e.g. "
        "tcp://10.0.0.5:8786) instead of the local process pool; same files, bit for bit. "
        "Workers need gabor-designer[cluster] installed and the output folder at the same path.",
        show_default=False,
    ),
]
JobsOption = Annotated[
    int,
    typer.Option(
        "--jobs", "-j", help="Local parallel processes (0: one per core); ignored with --scheduler."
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


def check_bits(bits: int) -> int:
    if bits not in (8, 16):
        raise typer.BadParameter(f"{bits} is not allowed; expected 8 or 16", param_hint="'--bits'")
    return bits


def override_spec(spec: NoiseSpec, option: str, **changes: Any) -> NoiseSpec:
    """``replace(spec, **changes)``, errors reported against the command-line option."""
    from ..spec import SpecError, replace

    try:
        return replace(spec, **changes)
    except SpecError as error:
        message = "; ".join(problem.message for problem in error.problems) or str(error)
        raise typer.BadParameter(message, param_hint=f"'{option}'") from None


def with_window(spec: NoiseSpec, window: Sequence[float], option: str) -> NoiseSpec:
    if tuple(float(v) for v in window) == tuple(spec.view.window):
        return spec
    if spec.view.periodic:  # the window is the period: keep it, render over --window
        return spec
    view = {"window": [float(v) for v in window], "z": spec.view.z}
    return override_spec(spec, option, view=view)


def check_output_path(path: str) -> None:
    if os.path.isdir(path):
        raise typer.BadParameter(f"{path} is a directory; expected a file", param_hint="'-o'")


@contextlib.contextmanager
def output_directories(paths: Sequence[str]) -> Iterator[None]:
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


def connect_scheduler(scheduler: str | None) -> Any:
    """A Dask client for ``--scheduler`` (None without one); SchedulerUnreachable, exit 2."""
    from ..scaleout import connect, quiet_dask_logs, scheduler_address

    address = scheduler_address(scheduler)
    if address is None:
        return None
    quiet_dask_logs()  # a lost scheduler is one line (SchedulerLost), not Dask's tracebacks
    return connect(address)


def make_console() -> Console:
    return Console(file=sys.stdout, soft_wrap=True, highlight=False)


def render_for_cli(
    spec: NoiseSpec,
    width: int,
    height: int,
    window: Sequence[float],
    backend: BackendName,
    antialias: bool = False,
    channels: Sequence[str] | None = None,
    at_time: float | None = None,
) -> tuple[NDArray[np.float32], float]:
    """Render and time it; the CPU-fallback warning of backend "auto" goes to stderr."""
    from ..api import render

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
            time=at_time,
        )
    elapsed = time.perf_counter() - start
    for warning in caught:
        sys.stderr.write(f"warning: {one_line(str(warning.message))}\n")
    return image, elapsed


def format_window(window: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:g}" for v in window) + "]"


def describe_output(
    path: str, bits: int, spec: NoiseSpec, channels: Sequence[str] | None = None
) -> str:
    from ..imageio import image_kind

    value = f"phasor {spec.output.profile}" if spec.output.phasor else "n"
    if image_kind(path) == "float":
        if channels is not None:
            return f"float32 channels {', '.join(channels)} (value: {value})"
        return f"float32 {value}"
    return f"{bits}-bit colormapped {value}"


def parse_channels(text: str) -> tuple[str, ...]:
    from ..phasor import check_channels

    try:
        return check_channels(text)
    except ValueError as error:
        message = str(error).removeprefix("channels: ")
        raise typer.BadParameter(message, param_hint="'--channels'") from None


def main(argv: Sequence[str] | None = None) -> None:
    """Console-script entry point (``gabor-designer``); exits with the command's status.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; default ``sys.argv[1:]``.
    """
    app(args=list(argv) if argv is not None else None)
