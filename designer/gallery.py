"""Batch-rendered galleries: every preset to images, spectra, a contact sheet and a web page.

:func:`build_gallery` renders a set of preset files (or directories of them) into an output
directory::

    <out>/index.html              static page: images, spectra, parameters, fidelity, links
    <out>/contact-sheet.png       all presets in a grid, names under the tiles
    <out>/<name>/<name>.exr       float32 noise ``n`` (unmapped)
    <out>/<name>/<name>.png       8-bit colormapped image
    <out>/<name>/<name>-spectrum.png   measured beside analytic spectrum, log-scaled, fidelity
    <out>/<name>/<name>.json      the spec as :func:`designer.spec.dumps_spec` writes it
    <out>/<name>/.key             cache key and render summary (JSON)

``<name>`` is the spec's ``name`` made safe for a file name (letters, digits, ``.``, ``_``,
``-``; anything else becomes ``-``), with ``-2``, ``-3``, ... added when two presets share it.
A preset that cannot be read gets its file's stem instead.

Render size
-----------
The longer side of each image is ``size`` pixels; the other follows the aspect of the spec's
``view.window`` (square pixels). The spectrum is the Welch estimate of
:mod:`designer.spectrum` (64-pixel segments), which is reliable from 256 x 256 pixels up; at
smaller sizes the fidelity score is shown but noisier.

Incremental builds
------------------
A preset is rendered again only when its cache key changed: the SHA-256 of the spec's
canonical JSON (sorted keys, no whitespace), :data:`RENDERER_ID` (package version and
:data:`RENDER_VERSION`) and ``size``. The key is stored in ``<out>/<name>/.key``, written last,
so an interrupted render is redone. The backend is not part of the key (CPU and GPU agree to
floating-point rounding). ``force=True`` renders everything again. The contact sheet and the
page are always rebuilt from all presets given. Outputs of presets no longer given are left
alone (and not shown).

Failures
--------
A preset that is not valid input (missing or unreadable file, invalid JSON, invalid spec) or
that fails to render (e.g. a dimension the renderer does not support) is reported, listed on
the page with its error, and skipped; the others are still rendered. :attr:`GalleryResult.
exit_status` (and :func:`gallery_command`) is then 2 when any preset is invalid input, else 1
when any failed to render, and 0 when all succeeded.

Parallel rendering
------------------
``jobs > 1`` renders presets in a pool of worker processes (started with ``spawn``: GL contexts
and forked threads do not survive ``fork``; each worker makes its own context when the GPU is
used). ``jobs = 0`` uses one worker per CPU core available to the process. Per preset, the
render, the spectrum, the plot and the writes are serial, mostly single-threaded numpy and
matplotlib, so extra jobs pay off with free cores. ``bench/bench_gallery.py`` measures it; on a
2-core machine shared with other work (18 presets, 512 px) the CPU backend took 54 s with 1 or
2 jobs (no free core), the GPU backend on Mesa llvmpipe 46 s with 1 job and 35 s with 2. The
default stays 1 job: predictable, and no process start-up cost for small galleries.

Atomic outputs
--------------
Every file goes through a temporary file in its directory (``.<stem>.*.tmp<ext>``) that is
renamed over the destination when complete and removed on failure, so a reader (or a browser
reloading the page) never sees a half-written file.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import errno
import hashlib
import html
import json
import math
import multiprocessing
import os
import re
import sys
import time
import traceback
import urllib.parse
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from . import __version__
from .atomic import write_text

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from rich.console import Console
    from rich.table import Table

    from .spec import NoiseSpec
    from .spectrum import SpectrumReport

__all__ = [
    "CONTACT_SHEET",
    "EXIT_BAD_INPUT",
    "EXIT_OK",
    "EXIT_RENDER_FAILED",
    "INDEX_HTML",
    "KEY_FILE",
    "RELIABLE_SIZE",
    "RENDERER_ID",
    "RENDER_VERSION",
    "SPECTRUM_DPI",
    "GalleryResult",
    "PresetResult",
    "SheetLayout",
    "build_gallery",
    "cache_key",
    "canonical_json",
    "contact_sheet_layout",
    "gallery_command",
    "image_size",
    "preset_files",
    "regions_summary",
    "render_index",
    "spectrum_thumbnail",
    "write_contact_sheet",
]

RENDER_VERSION = 2
"""Version of the gallery's outputs; bump it when what a preset renders to changes (the
images, the spectrum plot, the key file), so that caches are invalidated."""

RENDERER_ID = f"gabor-designer {__version__} / gallery render {RENDER_VERSION}"
"""The renderer part of every cache key."""

KEY_FILE = ".key"
"""Name of the cache key file in each preset's directory."""

CONTACT_SHEET = "contact-sheet.png"
"""File name of the contact sheet in the output directory."""

INDEX_HTML = "index.html"
"""File name of the web page in the output directory."""

EXIT_OK = 0
"""Exit status when every preset rendered (or was up to date)."""

EXIT_RENDER_FAILED = 1
"""Exit status when a preset failed to render (and none was invalid input)."""

EXIT_BAD_INPUT = 2
"""Exit status when a preset is invalid input (or no presets were given)."""

SPECTRUM_DPI = 150
"""Resolution of the spectrum plots (a 5 x 2.4 inch figure: 750 x 360 pixels)."""

RELIABLE_SIZE = 256
"""Smallest render size at which the fidelity verdict is reliable (see
:mod:`designer.spectrum`); the page says so for smaller galleries."""

MIN_SIZE = 16
"""Smallest allowed ``size``, pixels."""

MAX_SIZE = 8192
"""Largest allowed ``size``, pixels."""

Status = Literal["rendered", "cached", "failed"]
Failure = Literal["invalid", "render"]
BackendName = Literal["auto", "gpu", "cpu"]

_TILE_MIN = 96
_TILE_MAX = 192
_SHEET_PAD = 6
_SHEET_LABEL = 20
_SHEET_BACKGROUND = (0.13, 0.13, 0.14)
_SHEET_DPI = 100
_SAFE_NAME = re.compile(r"[^A-Za-z0-9._-]+")


# --------------------------------------------------------------------------------------------
# Results


@dataclass(frozen=True)
class PresetResult:
    """What happened to one preset.

    Attributes
    ----------
    name : str
        Output name (the directory and file stem under the output directory).
    source : Path
        The preset file.
    status : {"rendered", "cached", "failed"}
        Rendered now, up to date from an earlier run, or failed.
    seconds : float
        Time spent on it in this run (render, spectrum and writes; ~0 when cached).
    fidelity : float or None
        Spectral fidelity score (TV distance, :func:`designer.spectrum.fidelity`); None when
        failed.
    failure : {"invalid", "render"} or None
        Why it failed: invalid input (unreadable file, bad JSON, invalid spec) or a render
        (or write) failure.
    error : str or None
        One-line error message when failed.
    spec : NoiseSpec or None
        The spec, when it could be read.
    width, height : int
        Image size, pixels (0 when failed).
    backend : str or None
        Backend that rendered the images ("cpu" or "gpu").
    """

    name: str
    source: Path
    status: Status
    seconds: float = 0.0
    fidelity: float | None = None
    failure: Failure | None = None
    error: str | None = None
    spec: NoiseSpec | None = None
    width: int = 0
    height: int = 0
    backend: str | None = None

    @property
    def ok(self) -> bool:
        """Whether the preset's outputs are in place (rendered or cached)."""
        return self.status != "failed"

    @property
    def matches(self) -> bool:
        """Whether the fidelity score is below :data:`designer.spectrum.FIDELITY_THRESHOLD`."""
        from .spectrum import FIDELITY_THRESHOLD

        return self.fidelity is not None and self.fidelity < FIDELITY_THRESHOLD

    def files(self, out_dir: Path) -> dict[str, Path]:
        """The preset's output files.

        Parameters
        ----------
        out_dir : Path
            The gallery's output directory.

        Returns
        -------
        dict of str to Path
            Keys ``"exr"``, ``"png"``, ``"spectrum"``, ``"json"``, ``"key"``, and ``"material"``
        (the three-mapping material preview) for solid and surface presets; periodic presets
        add ``"tiled"`` (2 x 2 copies of the PNG) and ``"bake"`` (the glTF of their baked
        texture set, in ``bake/``).
        """
        solid = self.spec is not None and self.spec.dims == 3
        periodic = self.spec is not None and self.spec.view.periodic
        return _preset_files(Path(out_dir) / self.name, self.name, solid, periodic)


@dataclass(frozen=True)
class GalleryResult:
    """The outcome of :func:`build_gallery`.

    Attributes
    ----------
    out_dir : Path
    presets : tuple of PresetResult
        One per preset file, in input order.
    index_html : Path
        The web page.
    contact_sheet : Path or None
        The contact sheet; None when no preset succeeded.
    backend : str
        Backend used for renders ("cpu" or "gpu"; the requested one when nothing rendered).
    seconds : float
        Wall time of the whole build.
    jobs : int
        Worker processes used (1: rendered in this process).
    notes : tuple of str
        Things worth telling the user, e.g. that "auto" fell back to the CPU.
    """

    out_dir: Path
    presets: tuple[PresetResult, ...]
    index_html: Path
    contact_sheet: Path | None
    backend: str
    seconds: float
    jobs: int = 1
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def failed(self) -> bool:
        """Whether any preset failed (invalid input or render failure)."""
        return any(not preset.ok for preset in self.presets)

    @property
    def exit_status(self) -> int:
        """0 if all succeeded; 2 if any preset is invalid input; else 1 if any failed."""
        if any(preset.failure == "invalid" for preset in self.presets):
            return EXIT_BAD_INPUT
        if self.failed:
            return EXIT_RENDER_FAILED
        return EXIT_OK

    def by_status(self, status: Status) -> list[PresetResult]:
        """The presets with the given status, in input order."""
        return [preset for preset in self.presets if preset.status == status]

    def summary_table(self) -> Table:
        """A rich table: preset, status, time, fidelity, and a note (verdict or error)."""
        from rich.table import Table
        from rich.text import Text

        from .spectrum import FIDELITY_THRESHOLD

        table = Table(title=f"gallery: {self.out_dir}", title_justify="left")
        table.add_column("preset")
        table.add_column("status")
        table.add_column("time", justify="right")
        table.add_column("fidelity", justify="right")
        table.add_column("note", overflow="fold")
        styles = {"rendered": "green", "cached": "cyan", "failed": "bold red"}
        for preset in self.presets:
            if preset.fidelity is None:
                score = "-"
            else:
                score = f"{preset.fidelity:.3f}"
            if preset.error is not None:
                kind = "invalid input" if preset.failure == "invalid" else "render failed"
                note = Text(f"{kind}: {preset.error}", style="red")
            elif preset.matches:
                note = Text("matches theory")
            else:
                note = Text(f"above threshold {FIDELITY_THRESHOLD:g}", style="yellow")
            table.add_row(
                Text(preset.name),
                Text(preset.status, style=styles[preset.status]),
                f"{preset.seconds:.2f} s",
                score,
                note,
            )
        return table


@dataclass(frozen=True)
class SheetLayout:
    """Geometry of the contact sheet (pixels).

    Attributes
    ----------
    count : int
        Number of tiles.
    columns, rows : int
        ``columns = ceil(sqrt(count))``, ``rows = ceil(count / columns)``.
    tile : int
        Side of the square a tile's image is fitted into: ``size`` clamped to [96, 192].
    cell_width, cell_height : int
        ``tile + 2 * pad`` and ``tile + label + 2 * pad`` (6 px padding, 20 px label).
    width, height : int
        ``columns * cell_width`` and ``rows * cell_height``: the sheet's size.
    """

    count: int
    columns: int
    rows: int
    tile: int
    cell_width: int
    cell_height: int
    width: int
    height: int

    def tile_origin(self, index: int) -> tuple[int, int]:
        """Top-left pixel ``(x, y)`` of tile ``index``'s image square (row-major order)."""
        row, column = divmod(index, self.columns)
        return column * self.cell_width + _SHEET_PAD, row * self.cell_height + _SHEET_PAD


def contact_sheet_layout(count: int, size: int) -> SheetLayout:
    """The contact sheet's grid for ``count`` presets rendered at ``size``.

    Parameters
    ----------
    count : int
        Number of presets shown (>= 1).
    size : int
        Render size of the gallery, pixels.

    Returns
    -------
    SheetLayout
    """
    if count < 1:
        raise ValueError(f"count: {count} is out of range; allowed: >= 1")
    columns = math.ceil(math.sqrt(count))
    rows = math.ceil(count / columns)
    tile = min(max(int(size), _TILE_MIN), _TILE_MAX)
    cell_width = tile + 2 * _SHEET_PAD
    cell_height = tile + _SHEET_LABEL + 2 * _SHEET_PAD
    return SheetLayout(
        count=count,
        columns=columns,
        rows=rows,
        tile=tile,
        cell_width=cell_width,
        cell_height=cell_height,
        width=columns * cell_width,
        height=rows * cell_height,
    )


# --------------------------------------------------------------------------------------------
# Inputs and keys


def preset_files(inputs: Sequence[str | os.PathLike[str]]) -> list[Path]:
    """The preset files named by ``inputs``, in order, without duplicates.

    Parameters
    ----------
    inputs : sequence of path-like
        Files, or directories whose ``*.json`` files (not recursive) are taken in sorted
        order. A path that does not exist is kept (it is reported as invalid input later).

    Returns
    -------
    list of Path
    """
    files: list[Path] = []
    seen: set[str] = set()
    for item in inputs:
        path = Path(item)
        found = sorted(path.glob("*.json")) if path.is_dir() else [path]
        for candidate in found:
            key = os.path.normcase(os.path.abspath(candidate))
            if key not in seen:
                seen.add(key)
                files.append(candidate)
    return files


def _safe_name(text: str) -> str:
    name = _SAFE_NAME.sub("-", text.strip()).strip("-.")
    return name or "preset"


def canonical_json(spec: NoiseSpec) -> str:
    """The spec as canonical JSON: sorted keys, no whitespace (the cache key's spec part)."""
    from .spec import spec_to_dict

    return json.dumps(
        spec_to_dict(spec),
        sort_keys=True,
        separators=(",", ":"),
        ensure_ascii=False,
        allow_nan=False,
    )


def cache_key(spec: NoiseSpec, size: int) -> str:
    """The cache key of a preset's outputs.

    Parameters
    ----------
    spec : NoiseSpec
    size : int
        Render size (longer side), pixels.

    Returns
    -------
    str
        Hex SHA-256 of the canonical spec JSON, :data:`RENDERER_ID` and ``size``.
    """
    payload = json.dumps(
        {"spec": canonical_json(spec), "renderer": RENDERER_ID, "size": int(size)},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()


def image_size(spec: NoiseSpec, size: int) -> tuple[int, int]:
    """Pixel size ``(width, height)`` of a preset's render: longer side ``size``.

    Parameters
    ----------
    spec : NoiseSpec
    size : int

    Returns
    -------
    (int, int)
        The shorter side follows the aspect of ``spec.view.window`` (square pixels), >= 1.
    """
    x0, y0, x1, y1 = spec.view.window
    aspect = (x1 - x0) / (y1 - y0)
    if aspect >= 1.0:
        return size, max(1, round(size / aspect))
    return max(1, round(size * aspect)), size


def _preset_files(
    directory: Path, name: str, material: bool = False, periodic: bool = False
) -> dict[str, Path]:
    files = {
        "exr": directory / f"{name}.exr",
        "png": directory / f"{name}.png",
        "spectrum": directory / f"{name}-spectrum.png",
        "json": directory / f"{name}.json",
        "key": directory / KEY_FILE,
    }
    if material:
        files["material"] = directory / f"{name}-material.png"
    if periodic:
        files.update(_periodic_files(directory, name))
    return files


# --------------------------------------------------------------------------------------------
# Periodic presets: a 2 x 2 tiled thumbnail and the baked texture set


def _periodic_files(directory: Path, name: str) -> dict[str, Path]:
    """Extra outputs of a periodic preset: the tiled PNG and the bake's glTF (in bake/)."""
    from .baking import _file_stem

    return {
        "tiled": directory / f"{name}-tiled.png",
        "bake": directory / "bake" / f"{_file_stem(name)}.gltf",
    }


def _write_periodic_outputs(
    spec: NoiseSpec,
    noise: NDArray[np.float32],
    files: dict[str, Path],
    backend: str,
    info: dict[str, Any],
) -> None:
    """The 2 x 2 tiled colormapped render, and the texture set baked at the render size."""
    from .baking import bake
    from .colormap import apply_colormap
    from .imageio import write_display_image
    from .tiling import tile_image

    rgb = apply_colormap(noise, spec.colormap.resolved_stops())
    write_display_image(files["tiled"], tile_image(rgb), spec, 8, render_info=info)
    height, width = noise.shape
    bake(
        spec,
        files["bake"].parent,
        (width, height),
        backend="gpu" if backend == "gpu" else "cpu",
        name=files["bake"].stem,
    )


def _periodic_links(name: str, spec: NoiseSpec) -> str:
    """Links of a periodic preset's card to its baked maps."""
    from .baking import _file_stem

    stem = _file_stem(name)
    maps = ["height.exr", "albedo.png", "normal.png", "roughness.png", "metalness.png"]
    links = " · ".join(
        f'<a href="{_href(name, "bake", f"{stem}_{item}")}">{html.escape(item)}</a>'
        for item in maps
    )
    return (
        f'<p class="meta">tileable (period {_number(spec.view.period[0])} × '
        f"{_number(spec.view.period[1])}; shown 2 × 2) · baked: "
        f'<a href="{_href(name, "bake", stem + ".gltf")}">glTF</a> · {links}</p>'
    )


MATERIAL_PANEL = 192
"""Side of each of the three material-preview panels (uv | surface | solid), pixels."""

_material_renderer: Any = None


def material_preview(spec: NoiseSpec, panel: int = MATERIAL_PANEL) -> NDArray[np.uint8]:
    """The material preview of a 3D preset on a sphere: uv | surface | solid side by side.

    Needs an OpenGL 4.3 context (made once per process, headless through EGL).

    Returns
    -------
    image : ndarray of uint8, shape (panel, 3 * panel, 3)
    """
    global _material_renderer
    from .material.meshes import builtin_mesh
    from .material.preview import MaterialPreviewRenderer

    if _material_renderer is None:
        from .gpu import create_headless_context

        _material_renderer = MaterialPreviewRenderer(create_headless_context())
    image: NDArray[np.uint8] = _material_renderer.render_comparison(
        spec, builtin_mesh("sphere"), panel
    )
    return image


@contextlib.contextmanager
def _atomic(path: Path) -> Iterator[str]:
    """A temporary path beside ``path`` renamed over it on success, removed on failure."""
    from .imageio import atomic_output

    with atomic_output(path) as temp:
        yield temp


def _read_key(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


# --------------------------------------------------------------------------------------------
# Rendering one preset (runs in this process or in a worker)


@dataclass(frozen=True)
class _Task:
    index: int
    name: str
    spec_json: str
    source: str
    directory: str
    size: int
    backend: str
    key: str


@dataclass(frozen=True)
class _Outcome:
    index: int
    seconds: float
    fidelity: float | None = None
    width: int = 0
    height: int = 0
    error: str | None = None
    detail: str | None = None


def _log_spectrum(values: NDArray[np.float64], floor: float) -> NDArray[np.float64]:
    return np.log10(np.maximum(values, floor))


def spectrum_thumbnail(spec: NoiseSpec, report: SpectrumReport) -> Figure:
    """Measured beside analytic spectrum, log-scaled on one shared scale, with the score.

    Parameters
    ----------
    spec : NoiseSpec
    report : SpectrumReport
        :func:`designer.spectrum.spectrum_report` of a render of ``spec``.

    Returns
    -------
    matplotlib.figure.Figure
        5 x 2.4 inches (750 x 360 pixels when saved at :data:`SPECTRUM_DPI`); not attached
        to pyplot.
    """
    from matplotlib.figure import Figure

    from .spectrum import FIDELITY_THRESHOLD, display_extent, display_limits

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
    verdict = "matches theory" if report.fidelity < FIDELITY_THRESHOLD else "differs from theory"
    figure.suptitle(f"{spec.name}: fidelity {report.fidelity:.3f} ({verdict})", fontsize=10)
    return figure


def _render_task(task: _Task) -> _Outcome:
    """Render one preset's files; never raises (errors come back in the outcome)."""
    start = time.perf_counter()
    try:
        return _render_files(task, start)
    except Exception as error:  # a failing preset must not stop the others
        message = _one_line(f"{type(error).__name__}: {error}")
        return _Outcome(
            task.index,
            time.perf_counter() - start,
            error=message,
            detail=traceback.format_exc(),
        )


def _render_files(task: _Task, start: float) -> _Outcome:
    from . import api
    from .imageio import write_images
    from .spec import dumps_spec, parse_spec
    from .spectrum import spectrum_report

    spec = parse_spec(task.spec_json, source=task.source)
    directory = Path(task.directory)
    directory.mkdir(parents=True, exist_ok=True)
    files = _preset_files(directory, task.name, spec.dims == 3, spec.view.periodic)
    files["key"].unlink(missing_ok=True)  # stale until everything below is written

    width, height = image_size(spec, task.size)
    backend: api.Backend = "gpu" if task.backend == "gpu" else "cpu"
    noise = api.render(spec, width, height, backend=backend)
    if not np.all(np.isfinite(noise)):
        raise ValueError("render produced non-finite values")
    x0, y0, x1, y1 = spec.view.window
    report = spectrum_report(spec, noise, ((x1 - x0) / width, (y1 - y0) / height))

    info = {"backend": task.backend, "gallery": RENDERER_ID}
    write_images([files["exr"], files["png"]], noise, spec, 8, render_info=info)
    figure = spectrum_thumbnail(spec, report)
    with _atomic(files["spectrum"]) as temp:
        figure.savefig(temp, format="png", dpi=SPECTRUM_DPI, metadata={"Software": RENDERER_ID})
    write_text(files["json"], dumps_spec(spec))
    if spec.view.periodic:
        _write_periodic_outputs(spec, noise, files, task.backend, info)
    if "material" in files:
        from .imageio import write_display_image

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
        "backend": task.backend,
        "fidelity": report.fidelity,
        "render_seconds": round(seconds, 4),
    }
    write_text(files["key"], json.dumps(record, indent=2) + "\n")
    return _Outcome(task.index, seconds, fidelity=report.fidelity, width=width, height=height)


def _cached(task: _Task) -> dict[str, Any] | None:
    """The key record if the preset's outputs are complete and up to date, else None."""
    raw = json.loads(task.spec_json)
    solid = raw.get("dimension", "2d") != "2d"
    view = raw.get("view")
    periodic = isinstance(view, dict) and view.get("periodic") is True
    files = _preset_files(Path(task.directory), task.name, solid, periodic)
    if not all(path.is_file() for path in files.values()):
        return None
    record = _read_key(files["key"])
    if record is None or record.get("key") != task.key:
        return None
    fidelity = record.get("fidelity")
    if not isinstance(fidelity, int | float) or not math.isfinite(fidelity):
        return None
    return record


# --------------------------------------------------------------------------------------------
# Backend selection


def _resolve_backend(backend: str) -> tuple[str, str | None]:
    """The backend actually used and a note: "auto" becomes "gpu" if a context can be made."""
    from . import api

    if backend == "cpu":
        return "cpu", None
    if backend not in ("auto", "gpu"):
        raise ValueError(f"backend: {backend!r} is not allowed; expected 'auto', 'gpu' or 'cpu'")
    try:
        from .spec import parse_spec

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


# --------------------------------------------------------------------------------------------
# Contact sheet and page


def _fit_tile(rgb: NDArray[np.float32], tile: int) -> NDArray[np.float32]:
    """Resize an RGB image to fit a ``tile`` x ``tile`` square (area-averaged when shrinking)."""
    from skimage.transform import resize

    height, width = rgb.shape[:2]
    scale = tile / max(height, width)
    shape = (max(1, round(height * scale)), max(1, round(width * scale)))
    if shape == (height, width):
        return rgb
    resized = resize(rgb, (*shape, 3), order=1, anti_aliasing=scale < 1.0, preserve_range=True)
    return np.clip(resized, 0.0, 1.0).astype(np.float32)


def _read_rgb(path: Path) -> NDArray[np.float32]:
    from .imageio import read_image

    pixels, _ = read_image(path)
    if pixels.shape[2] == 1:
        pixels = np.repeat(pixels, 3, axis=2)
    return np.ascontiguousarray(pixels[:, :, :3], dtype=np.float32)


def write_contact_sheet(
    path: Path, tiles: Sequence[tuple[str, NDArray[np.float32]]], size: int
) -> SheetLayout:
    """Write the contact sheet: tiles in a grid, each name centred under its tile.

    Parameters
    ----------
    path : Path
        Destination ``.png`` (written atomically).
    tiles : sequence of (str, ndarray of float32, shape (H, W, 3))
        Name and colour image (sRGB in [0, 1]) of each preset, in order.
    size : int
        The gallery's render size (sets the tile size, :func:`contact_sheet_layout`).

    Returns
    -------
    SheetLayout
        The grid drawn; the PNG is ``layout.width`` x ``layout.height`` pixels.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    layout = contact_sheet_layout(len(tiles), size)
    sheet = np.empty((layout.height, layout.width, 3), dtype=np.float32)
    sheet[:] = _SHEET_BACKGROUND
    for index, (_, rgb) in enumerate(tiles):
        fitted = _fit_tile(rgb, layout.tile)
        x, y = layout.tile_origin(index)
        x += (layout.tile - fitted.shape[1]) // 2
        y += (layout.tile - fitted.shape[0]) // 2
        sheet[y : y + fitted.shape[0], x : x + fitted.shape[1]] = fitted

    dpi = _SHEET_DPI
    figure = Figure(figsize=(layout.width / dpi, layout.height / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(figure)
    figure.figimage(sheet, xo=0, yo=0, origin="upper")
    renderer = canvas.get_renderer()
    limit = layout.cell_width - 4
    for index, (name, _) in enumerate(tiles):
        x, y = layout.tile_origin(index)
        centre_x = x + layout.tile / 2
        baseline = y + layout.tile + (_SHEET_LABEL + _SHEET_PAD) / 2  # mid-gap below the tile
        text = figure.text(
            centre_x / layout.width,
            1.0 - baseline / layout.height,
            name,
            color="#f0f0f0",
            fontsize=9,
            ha="center",
            va="center",
        )
        # Shrink, then shorten with an ellipsis, until the name fits under its tile.
        label = name
        while text.get_window_extent(renderer).width > limit:
            fontsize = float(text.get_fontsize())
            if fontsize > 6.5:
                text.set_fontsize(fontsize - 0.5)
            elif len(label) > 2:
                label = label[:-1]
                text.set_text(label.rstrip() + "…")
            else:
                break
    with _atomic(path) as temp:
        figure.savefig(temp, format="png", dpi=dpi, metadata={"Software": RENDERER_ID})
    return layout


_CSS = """
:root { color-scheme: light dark; --fg: #1d1d1f; --bg: #f5f5f7; --card: #ffffff;
  --muted: #6e6e73; --ok: #1a7f37; --bad: #b42318; --line: #d2d2d7; }
@media (prefers-color-scheme: dark) { :root { --fg: #f5f5f7; --bg: #161617; --card: #232325;
  --muted: #a1a1a6; --ok: #4ac26b; --bad: #ff6b5e; --line: #3a3a3c; } }
* { box-sizing: border-box; }
body { margin: 0; padding: 1.5rem; font: 15px/1.45 system-ui, -apple-system, "Segoe UI",
  sans-serif; color: var(--fg); background: var(--bg); }
header, main, footer { max-width: 1200px; margin: 0 auto; }
h1 { font-size: 1.6rem; margin: 0 0 .3rem; }
h2 { font-size: 1.15rem; margin: 0 0 .2rem; }
a { color: inherit; }
.meta, .muted { color: var(--muted); }
.sheet { display: block; max-width: 100%; height: auto; margin: 1rem 0; border-radius: 6px; }
.presets { display: grid; gap: 1rem; grid-template-columns: repeat(auto-fill, minmax(520px, 1fr)); }
.card { background: var(--card); border: 1px solid var(--line); border-radius: 10px;
  padding: 1rem; }
.images { display: flex; gap: .75rem; align-items: flex-start; flex-wrap: wrap;
  margin: .6rem 0; }
.images img { height: auto; border-radius: 4px; }
.noise { width: 192px; }
.spectrum { width: 340px; }
table.params { border-collapse: collapse; width: 100%; font-size: .88rem; }
table.params th { text-align: left; font-weight: 600; padding: .15rem .6rem .15rem 0;
  vertical-align: top; white-space: nowrap; }
table.params td { padding: .15rem 0; }
.badge { display: inline-block; padding: 0 .45rem; border-radius: 999px; font-size: .8rem;
  font-weight: 600; border: 1px solid currentColor; }
.ok { color: var(--ok); } .bad { color: var(--bad); }
.failures { margin-top: 1.5rem; }
.failures li { margin: .3rem 0; }
code { font-size: .85em; }
"""


def _href(*parts: str) -> str:
    return "/".join(urllib.parse.quote(part) for part in parts)


def _number(value: float) -> str:
    return f"{value:g}"


def _range(values: Sequence[float], unit: str = "") -> str:
    lo, hi = values
    text = _number(lo) if lo == hi else f"{_number(lo)}–{_number(hi)}"
    return f"{text}{unit}"


def regions_summary(spec: NoiseSpec) -> list[str]:
    """One line per region: frequency band, orientations (and elevations), share of impulses.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    list of str
        e.g. ``"F 24–32 cycles/unit, θ 0–360°, 100 %"``.
    """
    lines = []
    for region, probability in zip(spec.regions, spec.region_probabilities, strict=True):
        parts = [
            f"F {_range(region.frequency)} cycles/unit",
            f"θ {_range(region.orientation, '°')}",
        ]
        if spec.dims == 3:
            parts.append(f"φ {_range(region.elevation, '°')}")
        parts.append(f"{100.0 * probability:.3g} %")
        lines.append(", ".join(parts))
    return lines


def _card(preset: PresetResult, size: int) -> str:
    from .spectrum import FIDELITY_THRESHOLD

    spec = preset.spec
    assert spec is not None and preset.fidelity is not None
    esc = html.escape
    name = preset.name
    kernel = spec.kernel
    x0, y0, x1, y1 = spec.view.window
    rows = [
        ("dimension", esc(spec.dimension)),
        ("bandwidth", f"a = {esc(_number(kernel.bandwidth))} per unit"),
        ("impulses per kernel", esc(_number(kernel.impulses_per_kernel))),
        ("truncation", esc(_number(kernel.truncation))),
        ("seed", esc(str(spec.seed))),
        ("window", esc(f"[{_number(x0)}, {_number(y0)}, {_number(x1)}, {_number(y1)}]")),
        (
            f"regions ({len(spec.regions)})",
            "<br>".join(esc(line) for line in regions_summary(spec)),
        ),
    ]
    if spec.dims == 3:
        rows.insert(5, ("slice", esc(f"z = {_number(spec.view.z)}")))
    if preset.matches:
        verdict = '<span class="badge ok">matches theory</span>'
    else:
        verdict = (
            f'<span class="badge bad">differs from theory (threshold {FIDELITY_THRESHOLD:g})</span>'
        )
    rows.append(("fidelity", f"{preset.fidelity:.3f} {verdict}"))
    table = "\n".join(f"<tr><th>{label}</th><td>{value}</td></tr>" for label, value in rows)
    description = esc(spec.description) if spec.description else '<span class="muted">—</span>'
    display_w = 192 if preset.width >= preset.height else round(192 * preset.width / preset.height)
    display_h = round(display_w * preset.height / max(preset.width, 1))
    shown = name + ("-tiled.png" if spec.view.periodic else ".png")
    return f"""<article class="card" id="{esc(name)}">
<h2>{esc(spec.name)}</h2>
<p class="muted">{description}</p>
<div class="images">
<a href="{_href(name, shown)}"><img class="noise" src="{_href(name, shown)}"
 width="{display_w}" height="{display_h}" alt="{esc(spec.name)} noise"></a>
<a href="{_href(name, name + "-spectrum.png")}"><img class="spectrum"
 src="{_href(name, name + "-spectrum.png")}" width="340" height="163"
 alt="{esc(spec.name)}: measured and analytic spectra"></a>
</div>{_material_figure(name, spec) if spec.dims == 3 else ""}
<table class="params">
{table}
</table>
<p class="meta">{preset.width}×{preset.height} px ·
<a href="{_href(name, name + ".json")}">spec (JSON)</a> ·
<a href="{_href(name, name + ".exr")}">float EXR</a></p>
{_periodic_links(name, spec) if spec.view.periodic else ""}
</article>"""


def _material_figure(name: str, spec: NoiseSpec) -> str:
    """The card's material preview: the three mappings of a 3D preset on a sphere."""
    esc = html.escape
    source = _href(name, name + "-material.png")
    return f"""
<figure class="material"><a href="{source}"><img src="{source}" width="432" height="144"
 alt="{esc(spec.name)} as a material: uv, surface and solid mappings"></a>
<figcaption class="muted">on a sphere: 2D noise through UVs · surface noise · solid noise
(material: {esc(spec.material.mapping)} mapping)</figcaption></figure>"""


def render_index(presets: Sequence[PresetResult], size: int, has_sheet: bool, backend: str) -> str:
    """The gallery's web page: static HTML with inline CSS and relative links only.

    Parameters
    ----------
    presets : sequence of PresetResult
        All presets in order; failed ones are listed with their errors.
    size : int
        Render size, pixels.
    has_sheet : bool
        Whether to show ``contact-sheet.png``.
    backend : str
        Backend named on the page.

    Returns
    -------
    str
        The HTML document.
    """
    from .spectrum import FIDELITY_THRESHOLD

    esc = html.escape
    good = [preset for preset in presets if preset.ok]
    bad = [preset for preset in presets if not preset.ok]
    matching = sum(1 for preset in good if preset.matches)
    cards = "\n".join(_card(preset, size) for preset in good)
    sheet = (
        f'<img class="sheet" src="{_href(CONTACT_SHEET)}" alt="contact sheet of all presets">'
        if has_sheet
        else '<p class="muted">No preset rendered.</p>'
    )
    caveat = ""
    if size < RELIABLE_SIZE:
        caveat = (
            f'<p class="meta bad">At {size} px the spectrum estimate is noisy: the fidelity '
            f"verdict is reliable from {RELIABLE_SIZE} px up, so even correct noise may score "
            "above the threshold here.</p>"
        )
    failures = ""
    if bad:
        items = "\n".join(
            f"<li><strong>{esc(preset.name)}</strong> (<code>{esc(str(preset.source))}</code>): "
            f"{'invalid input' if preset.failure == 'invalid' else 'render failed'} — "
            f"{esc(preset.error or '')}</li>"
            for preset in bad
        )
        failures = (
            f'<section class="failures"><h2 class="bad">Failed ({len(bad)})</h2>'
            f"<ul>\n{items}\n</ul></section>"
        )
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="{esc(RENDERER_ID)}">
<title>Gabor noise gallery</title>
<style>{_CSS}</style>
</head>
<body>
<header>
<h1>Gabor noise gallery</h1>
<p class="meta">{len(good)} presets rendered at {size} px ({esc(backend)} backend);
{matching} of {len(good)} match theory (spectral fidelity below {FIDELITY_THRESHOLD:g}:
total-variation distance between the measured Welch spectrum and its analytic expectation).
{len(bad)} failed.</p>
{caveat}
{sheet}
</header>
<main>
<section class="presets">
{cards}
</section>
{failures}
</main>
<footer><p class="meta">Generated by {esc(RENDERER_ID)}. Images: colormapped 8-bit PNG of
the unit-variance noise (±3σ spans the colormap); EXR: the float noise itself.</p></footer>
</body>
</html>
"""


# --------------------------------------------------------------------------------------------
# The build


@dataclass
class _Entry:
    """A preset file on its way through the build."""

    index: int
    source: Path
    name: str
    spec: NoiseSpec | None = None
    error: str | None = None


def _load_entries(files: Sequence[Path]) -> list[_Entry]:
    from .spec import SpecError, load_spec

    entries: list[_Entry] = []
    used: set[str] = set()
    for index, path in enumerate(files):
        spec: NoiseSpec | None = None
        error: str | None = None
        try:
            if not path.is_file():
                raise FileNotFoundError(errno.ENOENT, "no such file", str(path))
            spec = load_spec(path)
        except SpecError as problem:
            error = _one_line(str(problem))
        except OSError as problem:
            error = _one_line(f"{path}: {problem.strerror or problem}")
        base = _safe_name(spec.name if spec is not None else path.stem)
        name, counter = base, 2
        while name.lower() in used:
            name, counter = f"{base}-{counter}", counter + 1
        used.add(name.lower())
        entries.append(_Entry(index, path, name, spec, error))
    return entries


def _pool(jobs: int) -> concurrent.futures.ProcessPoolExecutor:
    context = multiprocessing.get_context("spawn")
    return concurrent.futures.ProcessPoolExecutor(max_workers=jobs, mp_context=context)


def _job_count(jobs: int, pending: int) -> int:
    if jobs < 0:
        raise ValueError(f"jobs: {jobs} is out of range; allowed: >= 0 (0: one per CPU core)")
    wanted = _cpu_count() if jobs == 0 else jobs
    return max(1, min(wanted, pending))


def _cpu_count() -> int:
    """CPU cores this process may run on (its affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


def build_gallery(
    inputs: Sequence[Path],
    out_dir: Path,
    size: int = 512,
    jobs: int = 1,
    force: bool = False,
    backend: str = "auto",
    progress: bool = True,
    *,
    console: Console | None = None,
) -> GalleryResult:
    """Render presets into a gallery: images, spectra, specs, a contact sheet and a web page.

    See the module docstring for the layout of ``out_dir``, the cache and the exit statuses.

    Parameters
    ----------
    inputs : sequence of Path
        Preset files, or directories whose ``*.json`` files are taken (sorted, not recursive).
    out_dir : Path
        Output directory (created if needed).
    size : int
        Longer side of each render, pixels (16 to 8192).
    jobs : int
        Worker processes for the renders; 1 renders in this process, 0 uses one per CPU core.
    force : bool
        Render every preset again even when its outputs are up to date.
    backend : {"auto", "gpu", "cpu"}
        As in :func:`designer.render`; "auto" falls back to the CPU with one RuntimeWarning.
    progress : bool
        Show a progress bar over the presets, report failures as they happen and print a
        summary table at the end (on ``console``).
    console : rich.console.Console, optional
        Where progress and the summary go; default a console on stderr for the bar and
        failures and stdout for the table.

    Returns
    -------
    GalleryResult
        Per-preset statuses; ``exit_status`` is 0, 1 (a render failed) or 2 (invalid input).

    Raises
    ------
    ValueError
        If ``size``, ``jobs`` or ``backend`` is out of range, or ``inputs`` names no preset.
    designer.BackendUnavailable
        If ``backend="gpu"`` and no GPU context can be made.
    """
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )

    started = time.perf_counter()
    if isinstance(size, bool) or not isinstance(size, int) or not MIN_SIZE <= size <= MAX_SIZE:
        raise ValueError(f"size: {size!r} is out of range; allowed: {MIN_SIZE} to {MAX_SIZE}")
    if backend not in ("auto", "gpu", "cpu"):
        raise ValueError(f"backend: {backend!r} is not allowed; expected 'auto', 'gpu' or 'cpu'")
    if jobs < 0:
        raise ValueError(f"jobs: {jobs} is out of range; allowed: >= 0 (0: one per CPU core)")
    files = preset_files(inputs)
    if not files:
        shown = ", ".join(str(item) for item in inputs) or "(nothing)"
        raise ValueError(f"no presets found in {shown}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    err_console = console or Console(stderr=True)
    out_console = console or Console()

    entries = _load_entries(files)
    results: dict[int, PresetResult] = {}
    tasks: list[_Task] = []
    for entry in entries:
        if entry.spec is None:
            results[entry.index] = PresetResult(
                entry.name, entry.source, "failed", failure="invalid", error=entry.error
            )
            continue
        task = _Task(
            index=entry.index,
            name=entry.name,
            spec_json=canonical_json(entry.spec),
            source=str(entry.source),
            directory=str(out / entry.name),
            size=size,
            backend=backend,
            key=cache_key(entry.spec, size),
        )
        record = None if force else _cached(task)
        if record is not None:
            results[entry.index] = PresetResult(
                entry.name,
                entry.source,
                "cached",
                fidelity=float(record["fidelity"]),
                spec=entry.spec,
                width=int(record.get("width", 0)),
                height=int(record.get("height", 0)),
                backend=str(record.get("backend")),
            )
        else:
            tasks.append(task)

    notes: list[str] = []
    used_backend = backend
    cached_backends = {result.backend for result in results.values() if result.status == "cached"}
    if backend == "auto" and len(cached_backends) == 1:
        used_backend = str(cached_backends.pop())
    if tasks:
        used_backend, note = _resolve_backend(backend)
        if note is not None:
            notes.append(note)
            warnings.warn(note, RuntimeWarning, stacklevel=2)
        tasks = [dataclasses.replace(task, backend=used_backend) for task in tasks]
    workers = _job_count(jobs, len(tasks)) if tasks else 1

    for entry in entries:
        if entry.error is not None and progress:
            err_console.print(
                f"invalid preset: {entry.error}", markup=False, highlight=False, soft_wrap=True
            )

    def finish(task: _Task, outcome: _Outcome) -> None:
        spec = entries[task.index].spec
        if outcome.error is None:
            results[task.index] = PresetResult(
                task.name,
                Path(task.source),
                "rendered",
                seconds=outcome.seconds,
                fidelity=outcome.fidelity,
                spec=spec,
                width=outcome.width,
                height=outcome.height,
                backend=task.backend,
            )
        else:
            results[task.index] = PresetResult(
                task.name,
                Path(task.source),
                "failed",
                seconds=outcome.seconds,
                failure="render",
                error=outcome.error,
                spec=spec,
                backend=task.backend,
            )
            if progress:
                err_console.print(
                    f"render failed: {task.name} ({task.source}): {outcome.error}",
                    markup=False,
                    highlight=False,
                    soft_wrap=True,
                )

    columns = (
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=err_console, disable=not progress, transient=False) as bar:
        bar_task = bar.add_task(
            f"gallery ({used_backend}, {workers} job{'s' * (workers > 1)})", total=len(entries)
        )
        bar.advance(bar_task, len(entries) - len(tasks))
        if workers == 1:
            for task in tasks:
                bar.update(bar_task, description=f"rendering {task.name}")
                finish(task, _render_task(task))
                bar.advance(bar_task)
        else:
            with _pool(workers) as pool:
                try:
                    futures = {pool.submit(_render_task, task): task for task in tasks}
                    for future in concurrent.futures.as_completed(futures):
                        task = futures[future]
                        try:
                            outcome = future.result()
                        except Exception as error:  # the worker died
                            outcome = _Outcome(
                                task.index,
                                0.0,
                                error=_one_line(f"worker failed: {type(error).__name__}: {error}"),
                            )
                        finish(task, outcome)
                        bar.update(bar_task, description=f"rendered {task.name}")
                        bar.advance(bar_task)
                except BaseException:
                    pool.shutdown(wait=True, cancel_futures=True)
                    raise
        bar.update(bar_task, description="writing contact sheet and page")
        ordered, sheet = _write_sheet(out, [results[i] for i in range(len(entries))], size)
        index_path = out / INDEX_HTML
        write_text(index_path, render_index(ordered, size, sheet is not None, used_backend))
        bar.update(bar_task, description="gallery done")

    result = GalleryResult(
        out_dir=out,
        presets=ordered,
        index_html=index_path,
        contact_sheet=sheet,
        backend=used_backend,
        seconds=time.perf_counter() - started,
        jobs=workers,
        notes=tuple(notes),
    )
    if progress:
        out_console.print(result.summary_table())
    return result


def _write_sheet(
    out: Path, presets: Sequence[PresetResult], size: int
) -> tuple[tuple[PresetResult, ...], Path | None]:
    """Write the contact sheet of the successful presets.

    A preset whose PNG cannot be read back (damaged since it was cached) becomes a render
    failure, and its key is removed so that the next build renders it. Returns the (possibly
    updated) presets and the sheet's path (None, and any old sheet removed, when no preset
    succeeded).
    """
    from .imageio import ImageIOError

    path = out / CONTACT_SHEET
    updated: list[PresetResult] = []
    tiles: list[tuple[str, NDArray[np.float32]]] = []
    for preset in presets:
        if preset.ok:
            try:
                files = preset.files(out)
                tiles.append((preset.name, _read_rgb(files.get("tiled", files["png"]))))
            except (ImageIOError, OSError, ValueError) as error:
                preset.files(out)["key"].unlink(missing_ok=True)  # render it next time
                preset = dataclasses.replace(
                    preset, status="failed", failure="render", error=_one_line(str(error))
                )
        updated.append(preset)
    if not tiles:
        path.unlink(missing_ok=True)
        return tuple(updated), None
    write_contact_sheet(path, tiles, size)
    return tuple(updated), path


def gallery_command(
    inputs: Sequence[Path],
    out_dir: Path,
    size: int,
    jobs: int,
    force: bool,
    backend: str,
) -> int:
    """``gabor-designer gallery``: build a gallery and return the exit status.

    Parameters
    ----------
    inputs, out_dir, size, jobs, force, backend
        As in :func:`build_gallery` (progress bar and summary table shown).

    Returns
    -------
    int
        0 when every preset rendered or was up to date; 1 when a preset failed to render (or
        the GPU was asked for and is unavailable); 2 when a preset is invalid input (missing
        file, bad JSON, invalid spec), no presets were found, or an option is out of range.
        Errors are one line on stderr.
    """
    from rich.console import Console

    from .api import BackendUnavailable

    stderr = Console(stderr=True)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # the fallback note is printed
            result = build_gallery(
                inputs, out_dir, size=size, jobs=jobs, force=force, backend=backend
            )
    except ValueError as error:
        stderr.print(
            f"error: {_one_line(str(error))}", markup=False, highlight=False, soft_wrap=True
        )
        return EXIT_BAD_INPUT
    except BackendUnavailable as error:
        stderr.print(
            f"error: {_one_line(str(error))}", markup=False, highlight=False, soft_wrap=True
        )
        return EXIT_RENDER_FAILED
    except OSError as error:
        stderr.print(
            f"error: {_one_line(str(error))}", markup=False, highlight=False, soft_wrap=True
        )
        return EXIT_RENDER_FAILED
    for note in result.notes:
        stderr.print(f"note: {note}", markup=False, highlight=False, soft_wrap=True)
    counts = {status: len(result.by_status(status)) for status in ("rendered", "cached", "failed")}
    print(
        f"wrote {result.index_html} ({counts['rendered']} rendered, {counts['cached']} cached, "
        f"{counts['failed']} failed) in {result.seconds:.1f} s",
        file=sys.stdout,
    )
    return result.exit_status
