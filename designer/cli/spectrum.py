"""``spectrum`` (the noise beside its measured and analytic spectra) and ``schema``."""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer
from numpy.typing import NDArray
from rich.text import Text

from .base import (
    MAX_SIDE,
    AntialiasOption,
    BackendName,
    BackendOption,
    SeedOption,
    WindowOption,
    app,
    check_output_path,
    format_window,
    make_console,
    output_directories,
    override_spec,
    parse_size,
    parse_window,
    render_for_cli,
    with_window,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..spec import NoiseSpec
    from ..spectrum import SpectrumReport

__all__ = ["schema", "spectrum", "spectrum_figure"]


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

    from ..colormap import apply_colormap
    from ..spectrum import FIDELITY_THRESHOLD, display_extent, display_limits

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
    from ..imageio import META_SOFTWARE, META_SPEC, atomic_output, software_name
    from ..spec import dumps_spec, load_spec
    from ..spectrum import FIDELITY_THRESHOLD, spectrum_report

    if os.path.splitext(output)[1].lower() != ".png":
        raise typer.BadParameter(
            f"{output}: unsupported plot type; supported: .png", param_hint="'-o'"
        )
    check_output_path(output)
    width, height = parse_size(size)
    if not 2 <= segment <= MAX_SIDE:
        raise typer.BadParameter(
            f"{segment} is out of range; allowed: 2 to {MAX_SIDE}", param_hint="'--segment'"
        )
    requested_window = parse_window(window) if window is not None else None
    spec = load_spec(spec_path)
    if seed is not None:
        spec = override_spec(spec, "--seed", seed=seed)
    effective_window = requested_window or spec.view.window
    spec = with_window(spec, effective_window, "--window")

    image, render_seconds = render_for_cli(
        spec, width, height, effective_window, backend, antialias
    )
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
    with output_directories([output]), atomic_output(output) as temp:
        figure.savefig(temp, format="png", metadata=metadata)
    plot_seconds = time.perf_counter() - start

    if not report.comparable:
        verdict = report.verdict
    else:
        verdict = "matches theory" if report.matches else "does NOT match theory"
    console = make_console()
    console.print(
        Text(
            f"rendered {spec.name!r} {width}x{height} over {format_window(effective_window)} "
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
    from ..spec import json_schema, write_schema

    if output is None:
        sys.stdout.write(json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n")
        sys.stdout.flush()
        return
    check_output_path(output)
    with output_directories([output]):
        write_schema(output)
    make_console().print(Text(f"wrote {output}"))
