"""Rendering one preset's files (in this process or in a worker process)."""

from __future__ import annotations

import json
import math
import os
import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..atomic import output_error_line, write_text
from .plan import (
    LOOP_FPS,
    LOOP_SECONDS,
    LOOP_SIZE,
    MAPS_FOLDER,
    MIN_SIZE,
    RENDERER_ID,
    SPECTRUM_DPI,
    atomic_path,
    find_preset_files,
    gallery_maps,
    image_size,
    is_animated,
    one_line,
    read_key,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..spec import NoiseSpec
    from ..spectrum import LocalCheck, SpectrumReport


def _write_periodic_outputs(
    spec: NoiseSpec,
    noise: NDArray[np.float32],
    files: dict[str, Path],
    backend: str,
    info: dict[str, Any],
    antialias: bool = False,
) -> None:
    """The 2 x 2 tiled colormapped render, and the texture set baked at the render size."""
    from ..baking import bake
    from ..colormap import apply_colormap
    from ..imageio import write_display_image
    from ..tiling import tile_image

    rgb = apply_colormap(noise, spec.colormap.resolved_stops(), spec.output.display_span)
    write_display_image(files["tiled"], tile_image(rgb), spec, 8, render_info=info)
    height, width = noise.shape
    bake(
        spec,
        files["bake"].parent,
        (width, height),
        backend="gpu" if backend == "gpu" else "cpu",
        name=files["bake"].stem,
        antialias=antialias,
    )


def _write_loop(spec: NoiseSpec, path: Path, size: int, backend: str, antialias: bool) -> None:
    """An animated preset's short loop beside its still: an MP4 of at most LOOP_SIZE pixels
    (even sides), LOOP_FPS frames per second over the spec's loop (at most LOOP_SECONDS)."""
    from .. import api
    from ..video import write_frames

    width, height = image_size(spec, min(size, LOOP_SIZE))
    width, height = max(2, width - width % 2), max(2, height - height % 2)
    loop = spec.animation.loop
    seconds = min(loop, LOOP_SECONDS) if loop is not None else LOOP_SECONDS
    count = max(2, round(seconds * LOOP_FPS))
    chosen: api.Backend = "gpu" if backend == "gpu" else "cpu"

    def frames() -> Iterator[NDArray[np.float32]]:
        for index in range(count):
            yield api.render(
                spec, width, height, backend=chosen, antialias=antialias, time=index / LOOP_FPS
            )

    write_frames(path, frames(), spec, LOOP_FPS, count)


MATERIAL_PANEL = 192
"""Side of each of the three material-preview panels (uv | surface | solid), pixels."""

_material_renderer: Any = None


def material_preview(spec: NoiseSpec, panel: int = MATERIAL_PANEL) -> NDArray[np.uint8]:
    """The material preview of a 3D preset on a sphere: uv | surface | solid side by side.

    Needs an OpenGL 4.3 context (made once per process, headless through EGL).

    Parameters
    ----------
    spec : NoiseSpec
        A solid or surface spec (its ``material`` drives the shading).
    panel : int
        Side of each of the three square panels, pixels.

    Returns
    -------
    image : ndarray of uint8, shape (panel, 3 * panel, 3)
    """
    global _material_renderer
    from ..material.meshes import builtin_mesh
    from ..material.preview import MaterialPreviewRenderer

    if _material_renderer is None:
        from ..gpu import create_headless_context

        _material_renderer = MaterialPreviewRenderer(create_headless_context())
    image: NDArray[np.uint8] = _material_renderer.render_comparison(
        spec, builtin_mesh("sphere"), panel
    )
    return image


# --------------------------------------------------------------------------------------------
# Rendering one preset (runs in this process or in a worker)


@dataclass(frozen=True)
class Task:
    index: int
    name: str
    spec_json: str
    source: str
    directory: str
    size: int
    backend: str
    key: str
    antialias: bool = False


@dataclass(frozen=True)
class Outcome:
    index: int
    seconds: float
    fidelity: float | None = None
    width: int = 0
    height: int = 0
    error: str | None = None
    detail: str | None = None
    backend: str | None = None
    output_error: str | None = None  # the output cannot be written at all: the gallery stops
    local: LocalCheck | None = None  # a varied preset's local check (its fidelity is the worst)


def _log_spectrum(values: NDArray[np.float64], floor: float) -> NDArray[np.float64]:
    return np.log10(np.maximum(values, floor))


def spectrum_thumbnail(
    spec: NoiseSpec, report: SpectrumReport, local: LocalCheck | None = None
) -> Figure:
    """Measured beside analytic spectrum, log-scaled on one shared scale, with the score.

    Parameters
    ----------
    spec : NoiseSpec
    report : SpectrumReport
        :func:`designer.spectrum.spectrum_report` of a render of ``spec``.
    local : LocalCheck or None
        A varied preset's local check: the title gives its verdict (the analytic panel is
        then the design without variation, which a varied preset does not follow).

    Returns
    -------
    matplotlib.figure.Figure
        5 x 2.4 inches (750 x 360 pixels when saved at :data:`SPECTRUM_DPI`); not attached
        to pyplot.
    """
    from matplotlib.figure import Figure

    from ..spectrum import FIDELITY_THRESHOLD, display_extent, display_limits

    figure = Figure(figsize=(5.0, 2.4), dpi=100, layout="constrained")
    axes = figure.subplots(1, 2, sharex=True, sharey=True)
    fx, fy = report.fx, report.fy
    extent = display_extent(fx, fy)
    # Both normalised to sum 1 (the fidelity score compares shapes), on one log scale.
    spectra = []
    for values in (report.measured, report.analytic):
        total = float(np.sum(values))
        spectra.append(values / total if total > 0 else values)
    top = max(float(np.max(s)) for s in spectra)
    top = top if top > 0 else 1.0
    floor = top * 1e-4
    limit_x, limit_y = display_limits(fx, fy, report.analytic)
    image = None
    for ax, values, label in zip(axes, spectra, ("measured", "analytic"), strict=True):
        image = ax.imshow(
            _log_spectrum(values, floor),
            extent=extent,
            origin="lower",
            vmin=math.log10(floor),
            vmax=math.log10(top),
            cmap="magma",
            interpolation="nearest",
        )
        ax.set_title(label, fontsize=10)
        ax.set_xlabel("$f_x$ (cycles/unit)", fontsize=8)
        ax.set_xlim(-limit_x, limit_x)
        ax.set_ylim(-limit_y, limit_y)
        ax.tick_params(labelsize=6.5)
    axes[0].set_ylabel("$f_y$ (cycles/unit)", fontsize=8)
    assert image is not None
    bar = figure.colorbar(image, ax=list(axes), shrink=0.85)
    bar.set_label("log$_{10}$ power", fontsize=8)
    bar.ax.tick_params(labelsize=6.5)
    of = "Re Z " if spec.output.phasor else ""  # a phasor preset: the Gabor noise under it
    if local is not None:
        verdict = "matches local theory" if local.matches else "differs from local theory"
        figure.suptitle(
            f"{spec.name}: {of}local fidelity {local.fidelity:.3f} ({verdict});\n"
            f"analytic: the design without variation ({report.fidelity:.3f})",
            fontsize=9,
        )
        return figure
    verdict = "matches theory" if report.fidelity < FIDELITY_THRESHOLD else "differs from theory"
    figure.suptitle(f"{spec.name}: {of}fidelity {report.fidelity:.3f} ({verdict})", fontsize=10)
    return figure


def render_task(task: Task) -> Outcome:
    """Render one preset's files; never raises (errors come back in the outcome).

    An error that means the output cannot be written at all (a full disk, a read-only
    folder: :data:`designer.atomic.OUTPUT_ERRNOS`) comes back as ``output_error``, one line
    naming the file; the gallery stops on it rather than failing every preset alike.
    """
    start = time.perf_counter()
    try:
        return _render_files(task, start)
    except Exception as error:  # a failing preset must not stop the others
        line = output_error_line(error) if isinstance(error, OSError) else None
        if line is not None:
            return Outcome(task.index, time.perf_counter() - start, error=line, output_error=line)
        message = one_line(f"{type(error).__name__}: {error}")
        return Outcome(
            task.index,
            time.perf_counter() - start,
            error=message,
            detail=traceback.format_exc(),
        )


def _copy_maps(spec: Any, directory: Path, json_path: Path) -> str:
    """Copy the spec's image maps into ``directory/maps/`` (:func:`gallery_maps` names) and
    return the text of the gallery's copy of the spec, reading those copies (relative paths),
    so the preset's folder in the gallery is whole: it can be moved and still renders."""
    import shutil

    from ..fields import field_image_path
    from ..spec import dumps_spec, parse_spec, relocate_maps, spec_to_dict

    names = gallery_maps(spec)
    if not names:
        return dumps_spec(relocate_maps(spec, json_path))
    fields = dict(spec.fields)
    data = spec_to_dict(spec)
    for where, name in names:
        target = directory / MAPS_FOLDER / name
        target.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(target) as temp:
            shutil.copyfile(field_image_path(spec, fields[where]), temp)
        if where.startswith("variation."):
            entry = data["variation"][where.removeprefix("variation.")]
        else:
            entry = data["regions"][int(where.split("[", 1)[1].split("]", 1)[0])]["mask"]
        entry["image"] = f"{MAPS_FOLDER}/{name}"
    return dumps_spec(parse_spec(data))


def _render_files(task: Task, start: float) -> Outcome:
    from .. import api
    from ..imageio import write_images
    from ..phasor import real_part
    from ..spec import parse_spec, replace
    from ..spectrum import LOCAL_PIXELS, local_check, spectrum_report

    # located: image maps of fields (version 4) resolve beside the preset file
    spec = parse_spec(task.spec_json, source=task.source).located(os.path.abspath(task.source))
    directory = Path(task.directory)
    directory.mkdir(parents=True, exist_ok=True)
    files = find_preset_files(
        directory, task.name, spec.dims == 3, spec.view.periodic, is_animated(spec)
    )
    files["key"].unlink(missing_ok=True)  # stale until everything below is written

    width, height = image_size(spec, task.size)
    used = _process_backend() if task.backend == "auto" else task.backend
    backend: api.Backend = "gpu" if used == "gpu" else "cpu"
    x0, y0, x1, y1 = spec.view.window
    spacing = ((x1 - x0) / width, (y1 - y0) / height)
    pixel_filter = (spacing[0] / 2, spacing[1] / 2) if task.antialias else None
    if spec.output.phasor:
        # One render of (value, phase, intensity): the images show the value, the spectrum
        # check is of Re Z, the Gabor noise the phase comes from (its theory is known).
        channels = api.render(
            spec,
            width,
            height,
            backend=backend,
            antialias=task.antialias,
            channels=("value", "phase", "intensity"),
        )
        if not np.all(np.isfinite(channels)):
            raise ValueError("render produced non-finite values")
        noise = np.ascontiguousarray(channels[:, :, 0])
        gabor = replace(spec, output={"mode": "gabor"})
        real = real_part(channels[:, :, 1], channels[:, :, 2])
        report = spectrum_report(gabor, real, spacing, pixel_filter=pixel_filter)
    else:
        noise = api.render(spec, width, height, backend=backend, antialias=task.antialias)
        if not np.all(np.isfinite(noise)):
            raise ValueError("render produced non-finite values")
        report = spectrum_report(spec, noise, spacing, pixel_filter=pixel_filter)

    local = None
    if spec.has_variation:  # no stationary theory: the local check gives the verdict
        pixels = max(DEFAULT_LOCAL_MIN, min(LOCAL_PIXELS, task.size))
        local = local_check(spec, "gpu" if backend == "gpu" else "cpu", pixels)

    info: dict[str, Any] = {"backend": backend, "gallery": RENDERER_ID}
    if task.antialias:
        info["antialias"] = True
    write_images([files["exr"], files["png"]], noise, spec, 8, render_info=info)
    if local is None:
        figure = spectrum_thumbnail(spec, report)
    else:
        figure = spectrum_thumbnail(spec, report, local)
    with atomic_path(files["spectrum"]) as temp:
        figure.savefig(temp, format="png", dpi=SPECTRUM_DPI, metadata={"Software": RENDERER_ID})
    write_text(files["json"], _copy_maps(spec, directory, files["json"]))
    if spec.view.periodic:
        _write_periodic_outputs(spec, noise, files, backend, info, task.antialias)
    if "loop" in files:
        _write_loop(spec, files["loop"], task.size, backend, task.antialias)
    if "material" in files:
        from ..imageio import write_display_image

        panel = min(MATERIAL_PANEL, max(MIN_SIZE, task.size // 2))
        write_display_image(
            files["material"], material_preview(spec, panel), spec, 8, render_info=info
        )
    seconds = time.perf_counter() - start
    record = {
        "key": task.key,
        "renderer": RENDERER_ID,
        "size": task.size,
        "width": width,
        "height": height,
        "backend": backend,
        "fidelity": report.fidelity if local is None else local.fidelity,
        "render_seconds": round(seconds, 4),
    }
    if local is not None:
        record["whole_fidelity"] = report.fidelity
        record["local_windows"] = [list(window) for window in local.windows]
        record["local_scores"] = list(local.scores)
    write_text(files["key"], json.dumps(record, indent=2) + "\n")
    return Outcome(
        task.index,
        seconds,
        fidelity=report.fidelity if local is None else local.fidelity,
        width=width,
        height=height,
        backend=backend,
        local=local,
    )


DEFAULT_LOCAL_MIN = 64
"""Smallest side of a local window's render in the gallery (one Welch segment); the local
check renders at the gallery's size up to :data:`designer.spectrum.LOCAL_PIXELS`."""


def local_from_record(record: dict[str, Any]) -> LocalCheck | None:
    """The local check stored in a preset's key record, or None (a stationary preset).

    Parameters
    ----------
    record : dict
        The key record (JSON) of a preset's outputs.

    Returns
    -------
    LocalCheck or None
    """
    from ..spectrum import LocalCheck

    windows, scores = record.get("local_windows"), record.get("local_scores")
    if not isinstance(windows, list) or not isinstance(scores, list):
        return None
    return LocalCheck(
        tuple((float(a), float(b), float(c), float(d)) for a, b, c, d in windows),
        tuple(float(score) for score in scores),
    )


def cached_outcome(task: Task) -> dict[str, Any] | None:
    """The key record if the preset's outputs are complete and up to date, else None."""
    raw = json.loads(task.spec_json)
    solid = raw.get("dimension", "2d") != "2d"
    view = raw.get("view")
    periodic = isinstance(view, dict) and view.get("periodic") is True
    files = find_preset_files(Path(task.directory), task.name, solid, periodic, is_animated(raw))
    if not all(path.is_file() for path in files.values()):
        return None
    record = read_key(files["key"])
    if record is None or record.get("key") != task.key:
        return None
    fidelity = record.get("fidelity")
    if not isinstance(fidelity, int | float) or not math.isfinite(fidelity):
        return None
    varied = "variation" in raw or any(
        isinstance(region, dict) and "mask" in region for region in raw.get("regions", [])
    )
    if varied and local_from_record(record) is None:  # written before the local check
        return None
    return record


# --------------------------------------------------------------------------------------------
# Backend selection


def _process_backend() -> str:
    """Backend "auto" resolved in this process (a cluster worker): "gpu" if it can make a GL 4.3
    context, else "cpu" (no warning: the outcome records the backend)."""
    from .. import api

    try:
        api.shared_gpu_renderer()
    except api.BackendUnavailable:
        return "cpu"
    return "gpu"


def resolve_backend(backend: str) -> tuple[str, str | None]:
    """The backend actually used and a note: "auto" becomes "gpu" if a context can be made."""
    from .. import api

    if backend == "cpu":
        return "cpu", None
    if backend not in ("auto", "gpu"):
        raise ValueError(f"backend: {backend!r} is not allowed; expected 'auto', 'gpu' or 'cpu'")
    try:
        from ..spec import parse_spec

        probe = parse_spec(
            {
                "format": "gabor-noise-spec",
                "version": 1,
                "name": "probe",
                "regions": [{"frequency": [1, 1], "orientation": [0, 0], "weight": 1}],
            }
        )
        api.render(probe, 1, 1, backend="gpu")
    except api.BackendUnavailable as error:
        if backend == "gpu":
            raise
        return "cpu", f"{error}; using the CPU reference"
    return "gpu", None
