"""The running app's session: :class:`AppState` plus GL resources, workers and automation.

:class:`Session` is what every panel receives; :class:`GlResources` holds what is tied to the
GL context (made in ``post_init``, freed in ``before_exit``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from designer.gui import files
from designer.gui.browser import Browser
from designer.gui.compare import Compare
from designer.gui.jobs import (
    BakeJob,
    CompareJob,
    FitJob,
    HeatJob,
    MeasuredHeatJob,
    MeasureJob,
    PreviewJob,
    bake_texture_set,
    compare_b,
    expected_spectrum,
    fit_exemplar,
    heat_map,
    measure_coloured,
    measured_heat,
    render_preview,
    thumbnails,
    watch_parent,
)
from designer.gui.preview import DraftSizer, PreviewScheduler, Throttle
from designer.gui.state import AppState, Edit, apply_edit
from designer.gui.worker import LatestWorker
from designer.spec import NoiseSpec

if TYPE_CHECKING:
    from designer.fit import FitResult

Window = tuple[float, float, float, float]
SpectrumKey = tuple[NoiseSpec, tuple[float, float], tuple[float, float] | None]
"""A preview's spectrum identity: (spec, pixel spacing, pixel filter or None)."""
Spectrum = tuple[NoiseSpec, tuple[float, float], tuple[float, float] | None, NDArray[np.float64]]
"""A spectrum of the FFT panel: its :data:`SpectrumKey` and the (FFT_SEGMENT^2) values."""


BACKEND_ENV = "GABOR_DESIGNER_GUI_BACKEND"


STATUS_KINDS = ("info", "done", "refused", "error")
"""Kinds of status-bar message (:meth:`Session.notify`); the bar colours them."""


_SINGLE_THREAD_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


PRESETS_ENV = "GABOR_DESIGNER_PRESETS_DIR"


HEAT_GRID = 96


HEAT_GRID_DRAG = 48


HEAT_INTERVAL_DRAG = 1 / 15


MEASURE_INTERVAL_DRAG = 1 / 10


@dataclass
class GlResources:
    """Everything tied to the GL context (separate from :class:`AppState`).

    Attributes
    ----------
    ctx : moderngl.Context or None
        moderngl attached to imgui's context (made in post_init).
    textures : dict of str to moderngl.Texture
        RGBA8 textures by name ("preview", "heat", "fft_measured", "fft_analytic", thumbnails).
    gpu : object or None
        A ``designer.gpu.GpuRenderer`` on ``ctx``, if one could be made and is wanted.
    gpu_note : str
        Why the GPU renderer is or is not used (shown in the preview panel).
    """

    ctx: Any = None
    textures: dict[str, Any] = field(default_factory=dict)
    gpu: Any = None
    gpu_note: str = ""
    material: Any = None
    """The Material panel (``designer.gui.panels.material.MaterialPanel``), made in post_init."""

    def upload(self, name: str, width: int, height: int, data: bytes) -> None:
        """Create or update texture ``name`` with RGBA8 ``data`` (rows top to bottom)."""
        if self.ctx is None:
            return
        import moderngl

        texture = self.textures.get(name)
        if texture is None or texture.size != (width, height):
            if texture is not None:
                texture.release()
            texture = self.ctx.texture((width, height), 4, data)
            texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
            texture.repeat_x = texture.repeat_y = False
            self.textures[name] = texture
        else:
            texture.write(data)

    def ref(self, name: str) -> Any:
        """``imgui.ImTextureRef`` of texture ``name``, or None."""
        from imgui_bundle import imgui

        texture = self.textures.get(name)
        return None if texture is None else imgui.ImTextureRef(texture.glo)

    def release(self) -> None:
        """Free every texture and the GPU renderer (before_exit)."""
        if self.material is not None:
            self.material.release()
            self.material = None
        for texture in self.textures.values():
            texture.release()
        self.textures.clear()
        release = getattr(self.gpu, "release", None)
        if callable(release):
            release()
        self.gpu = None


class Automation(Protocol):
    """A script that drives the app frame by frame (:class:`designer.gui.replay.ReplayDrag`)."""

    phase: str
    """What the script is doing; the canvas ignores the mouse in "drag" and "settle"."""

    def step(self, session: Session) -> None:
        """Advance the script by one frame."""


@dataclass
class Options:
    """Automation flags (``--frames``, ``--screenshot``, ``--replay-drag``)."""

    frames: int | None = None
    screenshot: str | None = None
    replay_drag: bool = False
    metrics_path: str | None = None


@dataclass
class DialogState:
    """The path prompt of File > Open / Save As / Export."""

    mode: str = ""
    text: str = ""
    open_requested: bool = False
    target: str = "glsl"
    """Export Shader: the target (``designer.export.TARGET_NAMES``)."""
    size: int = 1024
    """Export Texture Set: the texture side, pixels."""
    regions: int = 8
    """Import from image: the most regions of the fitted design."""
    browser: Browser | None = None
    """The file browser of the prompt, made when it opens (:mod:`designer.gui.browser`)."""


@dataclass
class QuitPrompt:
    """Quitting with unsaved changes: the Save / Discard / Cancel question.

    Attributes
    ----------
    asked : bool
        Open the question next frame (File > Quit, or the window's close button).
    after_save : bool
        Quit once the Save As the question started has saved the design.
    discard : bool
        The user discarded the changes: exit without keeping a recovery file.
    """

    asked: bool = False
    after_save: bool = False
    discard: bool = False


@dataclass
class Session:
    """The running app: the :class:`AppState` plus what is not design state.

    Attributes
    ----------
    state : AppState
    gl : GlResources
    options : Options
    """

    state: AppState
    gl: GlResources = field(default_factory=GlResources)
    options: Options = field(default_factory=Options)
    scheduler: PreviewScheduler = field(default_factory=PreviewScheduler)
    preview_worker: LatestWorker[PreviewJob, NDArray[np.float32]] | None = None
    heat_worker: LatestWorker[HeatJob, bytes] | None = None
    measured_heat_worker: LatestWorker[MeasuredHeatJob, tuple[bytes, int, int, Window]] | None = (
        None
    )
    measure_worker: LatestWorker[MeasureJob, tuple[NDArray[np.float64], bytes]] | None = None
    expected_worker: LatestWorker[SpectrumKey, NDArray[np.float64]] | None = None
    thumb_worker: LatestWorker[tuple[files.Preset, ...], dict[str, bytes]] | None = None
    bake_worker: LatestWorker[BakeJob, tuple[str, ...]] | None = None
    fit_worker: LatestWorker[FitJob, FitResult] | None = None
    exemplar: FitResult | None = None
    """The last design imported from an image: its exemplar, spectra and fit figures."""
    exemplar_serial: int = 0
    """Counts the imports (the exemplar heat map's identity)."""
    preview_image: NDArray[np.float32] | None = None
    preview_serial: int = 0
    """Counts the images shown in the preview (what the measured heat map was made from)."""
    preview_spec: NoiseSpec | None = None
    preview_window: Window | None = None
    preview_error: str | None = None
    preview_seconds: float = 0.0
    pending_preview: Any = None
    """A draft started on the GPU this frame (``frame.PendingPreview``), shown by
    ``frame.finish_preview`` before imgui renders; None when there is none."""
    preview_filter: tuple[float, float] | None = None
    """The pixel filter (sigma_x, sigma_y, noise units) of the image shown; None: unfiltered."""
    heat_bounds: Window | None = None
    heat_key: tuple[Any, ...] | None = None
    measured: Spectrum | None = None
    expected: Spectrum | None = None
    expected_requested: SpectrumKey | None = None
    fidelity: float | None = None
    fft_stamps: list[float] = field(default_factory=list)
    autosaver: files.Autosaver = field(default_factory=files.Autosaver)
    dialog: DialogState = field(default_factory=DialogState)
    presets_dir: Path = field(default_factory=files.default_presets_dir)
    presets: list[files.Preset] = field(default_factory=list)
    presets_requested: bool = False
    frame: int = 0
    last_frame_at: float | None = None
    last_frame_cpu: float = 0.0
    frame_times: list[float] = field(default_factory=list)
    drag_frame_times: list[float] = field(default_factory=list)
    frame_cpu_times: list[float] = field(default_factory=list)
    """CPU seconds of this process (all its threads) per frame: a figure less sensitive than
    the frame time to other work on the machine."""
    drag_frame_cpu_times: list[float] = field(default_factory=list)
    replay: Automation | None = None
    metrics: dict[str, float] = field(default_factory=dict)
    title_shown: str = ""
    error_open_requested: bool = False
    pools: list[Any] = field(default_factory=list)
    preview_rect: tuple[float, float, float, float] | None = None
    preview_tiles: list[tuple[float, float, float, float]] = field(default_factory=list)
    """Screen rectangles of the copies the Tile view drew this frame (empty: not tiled)."""
    widget_ids: dict[str, int] = field(default_factory=dict)
    python_seconds: float = 0.0
    menu_window: str = ""
    seed_text: str | None = None
    draft_sizer: DraftSizer = field(default_factory=DraftSizer)
    measured_pending_expected: SpectrumKey | None = None
    drag_fft_updates: int = 0
    drag_preview_updates: int = 0
    last_draft_frame: int = -1_000_000  # session.frame of the last draft started while dragging
    python_times: list[float] = field(default_factory=list)
    heat_throttle: Throttle = field(default_factory=lambda: Throttle(HEAT_INTERVAL_DRAG))
    measure_throttle: Throttle = field(default_factory=lambda: Throttle(MEASURE_INTERVAL_DRAG))
    measure_pending: bool = False
    was_dragging: bool = False
    compare: Compare = field(default_factory=Compare)
    """A/B compare: the design held as B, what is shown, B's images and figures."""
    compare_worker: (
        LatestWorker[CompareJob, tuple[NDArray[np.float32], NDArray[Any], NDArray[Any]]] | None
    ) = None
    compare_heat_worker: LatestWorker[HeatJob, bytes] | None = None
    quit: QuitPrompt = field(default_factory=QuitPrompt)
    """The unsaved-changes question of File > Quit and the close button."""
    help_open: bool = False
    """Whether the Help window (F1) is shown."""
    drawn_lines: dict[str, list[str]] = field(default_factory=dict)
    """The text lines the Help window and the Compare panel drew in the last frame, by window
    (what the end-to-end tests read)."""
    preview_split_x: float | None = None
    """Screen x of the A | B split line in the preview, when drawn."""
    preview_texture_drawn: str = ""
    """Texture(s) the Preview panel drew this frame: "preview", "preview_b" or both
    ("preview|preview_b", the split)."""
    status_kind: str = "info"
    """Kind of the status-bar message (:data:`STATUS_KINDS`), set by :meth:`notify`."""
    browser_rows: list[int] = field(default_factory=list)
    """Item ids of the file browser's rows this frame (for scripted tests)."""
    browser_refocus: bool = False
    """Put the keyboard focus back on the browser's name field (reloading it) next frame."""
    browser_scroll: bool = False
    """Scroll the browser's list to its selection next frame."""
    system_dialog: Any = None
    """A running portable-file-dialogs dialog (opt-in), polled by the browser."""
    dropped: list[str] = field(default_factory=list)
    """Paths dropped on the window, waiting for the next frame (:func:`actions.drop_files`)."""
    drop_callback: Any = None
    """The drop callback given to GLFW (:func:`designer.gui.app.drop_callback`), if any."""

    def start_workers(self) -> None:
        """Start the background threads and their worker processes.

        The preview (when rendered on the CPU) has a process of its own so that a slow heat
        map never delays it; the heat map, the expected spectrum and the thumbnails share the
        second, with the FFT panel's measured spectrum (its image coloured there too, so the
        frame only uploads it); fits to an exemplar have a third, started at the first import.
        The measured heat map (*Measured*) runs on its thread.
        """
        from concurrent.futures import ProcessPoolExecutor
        from multiprocessing import get_context

        # The jobs are small numpy computations. OpenBLAS's threads spin for a while after each
        # call (numpy's leggauss calls LAPACK), and with a job every frame two idle-spinning
        # workers took a whole core from llvmpipe while dragging (frame 38 -> 21 ms when
        # fixed). Spawned workers inherit the environment: one BLAS thread each.
        for variable in _SINGLE_THREAD_ENV:
            os.environ.setdefault(variable, "1")
        context = get_context("spawn")  # never fork a process holding a GL context
        parent = (os.getpid(),)
        preview_pool = ProcessPoolExecutor(
            1, mp_context=context, initializer=watch_parent, initargs=parent
        )
        aux_pool = ProcessPoolExecutor(
            1, mp_context=context, initializer=watch_parent, initargs=parent
        )
        # Fits (File > Import from image, seconds each) get their own process, so that the heat
        # map and the FFT expectation go on meanwhile; it is spawned on the first import only.
        fit_pool = ProcessPoolExecutor(
            1, mp_context=context, initializer=watch_parent, initargs=parent
        )
        self.pools = [preview_pool, aux_pool, fit_pool]
        self.preview_worker = LatestWorker(render_preview, "gui-preview", preview_pool)
        self.heat_worker = LatestWorker(heat_map, "gui-heat", aux_pool)
        self.measure_worker = LatestWorker(measure_coloured, "gui-measure", aux_pool)
        self.measured_heat_worker = LatestWorker(measured_heat, "gui-measured-heat")
        self.expected_worker = LatestWorker(expected_spectrum, "gui-expected", aux_pool)
        self.thumb_worker = LatestWorker(thumbnails, "gui-thumbs", aux_pool)
        self.bake_worker = LatestWorker(bake_texture_set, "gui-bake", aux_pool)
        self.fit_worker = LatestWorker(fit_exemplar, "gui-fit", fit_pool)
        # B of the A/B compare: asked for only while A is still (see frame.update_compare).
        self.compare_worker = LatestWorker(compare_b, "gui-compare", aux_pool)
        self.compare_heat_worker = LatestWorker(heat_map, "gui-heat-b", aux_pool)

    def heat_worker_idle(self) -> bool:
        """Whether both heat-map workers (analytic and measured) are idle."""
        workers = (self.heat_worker, self.measured_heat_worker)
        return all(worker is None or worker.idle for worker in workers)

    def workers(self) -> tuple[LatestWorker[Any, Any] | None, ...]:
        """Every background worker (None where not started)."""
        return (
            self.preview_worker,
            self.heat_worker,
            self.measured_heat_worker,
            self.measure_worker,
            self.expected_worker,
            self.thumb_worker,
            self.bake_worker,
            self.fit_worker,
            self.compare_worker,
            self.compare_heat_worker,
        )

    def workers_idle(self) -> bool:
        """Whether no background job is running or waiting."""
        return all(worker is None or worker.idle for worker in self.workers())

    def stop_workers(self) -> None:
        """Stop the background threads and worker processes."""
        for pool in self.pools:
            pool.shutdown(wait=False, cancel_futures=True)
        self.pools = []
        for worker in self.workers():
            if worker is not None:
                worker.stop(timeout=2.0)

    def apply(self, edit: Edit | None) -> None:
        """Apply a panel's edit (None: nothing changed) through :func:`apply_edit` (undo)."""
        if edit is not None:
            apply_edit(self.state, edit.spec, edit.label, edit.coalesce)

    def notify(self, text: str, kind: str = "info") -> None:
        """Say on the status bar what just happened.

        Parameters
        ----------
        text : str
            One line, e.g. ``"saved /path/a.json"``, ``"refused: a.json: ..."``.
        kind : {"info", "done", "refused", "error"}
            Colours the line (done green, refused amber, error red).
        """
        if kind not in STATUS_KINDS:
            raise ValueError(f"status kind {kind!r}; allowed: {', '.join(STATUS_KINDS)}")
        self.state.status = text
        self.status_kind = kind

    def refuse(self, reason: str) -> None:
        """An action was refused: the error popup with ``reason``, and ``refused: reason`` on
        the status bar."""
        self.show_error(reason)
        self.notify(f"refused: {reason}", "refused")

    def show_error(self, message: str) -> None:
        """Open the error popup with ``message`` (the app keeps running)."""
        self.state.error = message
        self.error_open_requested = True
