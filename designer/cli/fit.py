"""``fit``: a spec fitted to an exemplar image (noise by example)."""

from __future__ import annotations

import os
from typing import Annotated

import typer
from rich.text import Text

from .base import (
    app,
    check_output_path,
    format_window,
    make_console,
    output_directories,
    parse_window,
)

__all__ = ["fit_command"]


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
    from ..fit import DEFAULT_SIZE, MAX_SIZE, MIN_SIDE, fit
    from ..spec import MAX_REGIONS, UINT32_MAX, save_spec

    if os.path.splitext(output)[1].lower() != ".json":
        raise typer.BadParameter(
            f"{output}: unsupported spec file type; supported: .json", param_hint="'-o'"
        )
    check_output_path(output)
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
    with output_directories([output]):
        save_spec(result.spec, output)
    exemplar = result.exemplar
    height, width = exemplar.source_shape
    analysed_h, analysed_w = exemplar.shape
    console = make_console()
    resampled = (
        ""
        if (analysed_h, analysed_w) == (height, width)
        else (f", analysed at {analysed_w}x{analysed_h}")
    )
    console.print(
        Text(
            f"fitted {result.spec.name!r} to {image_path} ({width}x{height}{resampled}, window "
            f"{format_window(exemplar.window)}, Welch {result.segment}x{result.segment} "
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
