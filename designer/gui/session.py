"""The running app's session: :class:`AppState` plus GL resources, workers and automation.

:class:`Session` is what every panel receives, in named parts: A (:class:`PipelineA`: what is
shown of the design being edited, a :class:`~designer.gui.view.DesignView`, and the pacing of
its renders), B (:class:`~designer.gui.compare.Compare`), the background :class:`Workers`, the
:class:`FrameMetrics`, the file browser's widget state (:class:`BrowserUi`) and what the
end-to-end tests read (:class:`Probes`). :class:`GlResources` holds what is tied to the GL
context (made in ``post_init``, freed in ``before_exit``). The status line is the
:class:`~designer.gui.state.Status` of the :class:`AppState`, written only by its ``notify``.
"""

from __future__ import annotations

__all__ = [
    "BACKEND_ENV",
    "PRESETS_ENV",
    "STATUS_KINDS",
    "Automation",
    "BrowserUi",
    "DesignView",
    "DialogState",
    "FrameMetrics",
    "GlResources",
    "Options",
    "PipelineA",
    "Probes",
    "QuitPrompt",
    "Session",
    "Spectrum",
    "SpectrumKey",
    "Status",
    "Window",
    "Workers",
]

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from designer.gui import files
from designer.gui.animation import CorrelationCheck, Playback
from designer.gui.browser import Browser
from designer.gui.compare import Compare
from designer.gui.jobs import (
    BakeJob,
    FitJob,
    HeatJob,
    MeasuredHeatJob,
    MeasureJob,
    PreviewJob,
    bake_texture_set,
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
from designer.gui.state import STATUS_KINDS, AppState, Edit, Status, apply_edit
from designer.gui.view import DesignView, Spectrum, SpectrumKey, Window
from designer.gui.worker import LatestWorker

if TYPE_CHECKING:
    from designer.fit import FitResult


BACKEND_ENV = "GABOR_DESIGNER_GUI_BACKEND"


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
class PipelineA:
    """A's pipeline: what is shown of the design being edited and how its renders are paced.

    Attributes
    ----------
    view : DesignView
        The image shown and the figures made from it (textures ``preview``, ``heat``, ...).
    scheduler : PreviewScheduler
        Which render the preview wants next (drafts while dragging, the full one when still).
    draft_sizer : DraftSizer
        The side of the drafts, fitted to the frame budget.
    pending : object or None
        A draft started on the GPU this frame (``frame.PendingPreview``), shown by
        ``frame.finish_preview`` before imgui renders; None when there is none.
    """

    view: DesignView = field(default_factory=DesignView)
    scheduler: PreviewScheduler = field(default_factory=PreviewScheduler)
    draft_sizer: DraftSizer = field(default_factory=DraftSizer)
    pending: Any = None
    last_draft_frame: int = -1_000_000
    """``metrics.frame`` of the last draft started while dragging."""
    was_dragging: bool = False
    heat_throttle: Throttle = field(default_factory=lambda: Throttle(HEAT_INTERVAL_DRAG))
    measure_throttle: Throttle = field(default_factory=lambda: Throttle(MEASURE_INTERVAL_DRAG))


@dataclass
class Workers:
    """The background workers (threads, and the worker processes they submit to).

    ``start`` makes them (post_init); until then every one is None (the unit tests run
    sessions without them).
    """

    preview: LatestWorker[PreviewJob, NDArray[np.float32]] | None = None
    heat: LatestWorker[HeatJob, bytes] | None = None
    measured_heat: LatestWorker[MeasuredHeatJob, tuple[bytes, int, int, Window]] | None = None
    measure: LatestWorker[MeasureJob, tuple[NDArray[np.float64], bytes]] | None = None
    expected: LatestWorker[SpectrumKey, NDArray[np.float64]] | None = None
    thumbs: LatestWorker[tuple[files.Preset, ...], dict[str, bytes]] | None = None
    bake: LatestWorker[BakeJob, tuple[str, ...]] | None = None
    fit: LatestWorker[FitJob, FitResult] | None = None
    compare: LatestWorker[PreviewJob, NDArray[np.float32]] | None = None
    """B's render on the CPU (no GPU renderer), asked for only while A is still
    (``frame.update_compare``); B's FFT estimate and heat map have workers of their own, as
    A's (``compare_measure``, ``compare_expected``, ``compare_heat``)."""
    compare_measure: LatestWorker[MeasureJob, tuple[NDArray[np.float64], bytes]] | None = None
    compare_expected: LatestWorker[SpectrumKey, NDArray[np.float64]] | None = None
    compare_heat: LatestWorker[HeatJob, bytes] | None = None
    pools: list[Any] = field(default_factory=list)

    def start(self) -> None:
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
        self.preview = LatestWorker(render_preview, "gui-preview", preview_pool)
        self.heat = LatestWorker(heat_map, "gui-heat", aux_pool)
        self.measure = LatestWorker(measure_coloured, "gui-measure", aux_pool)
        self.measured_heat = LatestWorker(measured_heat, "gui-measured-heat")
        self.expected = LatestWorker(expected_spectrum, "gui-expected", aux_pool)
        self.thumbs = LatestWorker(thumbnails, "gui-thumbs", aux_pool)
        self.bake = LatestWorker(bake_texture_set, "gui-bake", aux_pool)
        self.fit = LatestWorker(fit_exemplar, "gui-fit", fit_pool)
        # B of the A/B compare: asked for only while A is still (see frame.update_compare).
        self.compare = LatestWorker(render_preview, "gui-preview-b", aux_pool)
        self.compare_measure = LatestWorker(measure_coloured, "gui-measure-b", aux_pool)
        self.compare_expected = LatestWorker(expected_spectrum, "gui-expected-b", aux_pool)
        self.compare_heat = LatestWorker(heat_map, "gui-heat-b", aux_pool)

    def for_view(
        self, a: bool
    ) -> tuple[
        LatestWorker[MeasureJob, tuple[NDArray[np.float64], bytes]] | None,
        LatestWorker[SpectrumKey, NDArray[np.float64]] | None,
    ]:
        """The measured and expected spectrum workers of A's view (``a``) or B's."""
        if a:
            return self.measure, self.expected
        return self.compare_measure, self.compare_expected

    def all(self) -> tuple[LatestWorker[Any, Any] | None, ...]:
        """Every background worker (None where not started)."""
        return (
            self.preview,
            self.heat,
            self.measured_heat,
            self.measure,
            self.expected,
            self.thumbs,
            self.bake,
            self.fit,
            self.compare,
            self.compare_measure,
            self.compare_expected,
            self.compare_heat,
        )

    def heat_idle(self) -> bool:
        """Whether both heat-map workers (analytic and measured) are idle."""
        return all(worker is None or worker.idle for worker in (self.heat, self.measured_heat))

    def idle(self) -> bool:
        """Whether no background job is running or waiting."""
        return all(worker is None or worker.idle for worker in self.all())

    def stop(self) -> None:
        """Stop the background threads and worker processes."""
        for pool in self.pools:
            pool.shutdown(wait=False, cancel_futures=True)
        self.pools = []
        for worker in self.all():
            if worker is not None:
                worker.stop(timeout=2.0)


@dataclass
class FrameMetrics:
    """The frame-time figures of a run (:func:`designer.gui.metrics.report` sums them up)."""

    frame: int = 0
    """Frames started so far."""
    last_frame_at: float | None = None
    last_frame_cpu: float = 0.0
    frame_times: list[float] = field(default_factory=list)
    """Seconds between frames."""
    drag_frame_times: list[float] = field(default_factory=list)
    frame_cpu_times: list[float] = field(default_factory=list)
    """CPU seconds of this process (all its threads) per frame: a figure less sensitive than
    the frame time to other work on the machine."""
    drag_frame_cpu_times: list[float] = field(default_factory=list)
    python_seconds: float = 0.0
    """Python time spent in the GUI's callbacks this frame, so far."""
    python_times: list[float] = field(default_factory=list)
    drag_fft_updates: int = 0
    drag_preview_updates: int = 0
    figures: dict[str, float] = field(default_factory=dict)
    """Figures of the automation (``full_preview_after_drag_s``)."""


@dataclass
class BrowserUi:
    """The file browser's widget state between frames (its logic is ``dialog.browser``)."""

    rows: list[int] = field(default_factory=list)
    """Item ids of the browser's rows this frame (for scripted tests)."""
    refocus: bool = False
    """Put the keyboard focus back on the browser's name field (reloading it) next frame."""
    scroll: bool = False
    """Scroll the browser's list to its selection next frame."""
    system_dialog: Any = None
    """A running portable-file-dialogs dialog (opt-in), polled by the browser."""


@dataclass
class Probes:
    """What the panels drew in the last frame, recorded for the end-to-end tests to read."""

    widget_ids: dict[str, int] = field(default_factory=dict)
    """imgui item ids of the number fields, by their ``fields.FIELDS`` key."""
    menu_window: str = ""
    """The name of the window the menu bar is drawn in."""
    drawn_lines: dict[str, list[str]] = field(default_factory=dict)
    """The text lines the Help window and the Compare panel drew, by window."""
    preview_rect: tuple[float, float, float, float] | None = None
    """The preview image's screen rectangle (x, y, width, height)."""
    preview_tiles: list[tuple[float, float, float, float]] = field(default_factory=list)
    """Screen rectangles of the copies the Tile view drew (empty: not tiled)."""
    preview_split_x: float | None = None
    """Screen x of the A | B split line in the preview, when drawn."""
    preview_texture_drawn: str = ""
    """Texture(s) the Preview panel drew: "preview", "preview_b" or both
    ("preview|preview_b", the split)."""


@dataclass
class Session:
    """The running app: the :class:`AppState` plus what is not design state, in named parts.

    Attributes
    ----------
    state : AppState
        The design, its undo history, selection, flags and the status line.
    gl : GlResources
        What is tied to the GL context.
    options : Options
        The automation flags.
    a : PipelineA
        A: what is shown of the design being edited (its :class:`DesignView`) and the pacing
        of its renders.
    compare : Compare
        B: the design held, what is shown of it, the split.
    workers : Workers
        The background workers.
    metrics : FrameMetrics
        The frame-time figures.
    browser : BrowserUi
        The file browser's widget state.
    probes : Probes
        What the panels drew, for the end-to-end tests.
    """

    state: AppState
    gl: GlResources = field(default_factory=GlResources)
    options: Options = field(default_factory=Options)
    a: PipelineA = field(default_factory=PipelineA)
    compare: Compare = field(default_factory=Compare)
    workers: Workers = field(default_factory=Workers)
    metrics: FrameMetrics = field(default_factory=FrameMetrics)
    browser: BrowserUi = field(default_factory=BrowserUi)
    probes: Probes = field(default_factory=Probes)
    quit: QuitPrompt = field(default_factory=QuitPrompt)
    """The unsaved-changes question of File > Quit and the close button."""
    dialog: DialogState = field(default_factory=DialogState)
    autosaver: files.Autosaver = field(default_factory=files.Autosaver)
    presets_dir: Path = field(default_factory=files.default_presets_dir)
    presets: list[files.Preset] = field(default_factory=list)
    presets_requested: bool = False
    playback: Playback = field(default_factory=Playback)
    """The Animation panel's clock: the preview shows the design at its time (if it moves)."""
    animation_check: CorrelationCheck | None = None
    """The last temporal-correlation check of the Animation panel."""
    exemplar: FitResult | None = None
    """The last design imported from an image: its exemplar, spectra and fit figures."""
    exemplar_serial: int = 0
    """Counts the imports (the exemplar heat map's identity)."""
    replay: Automation | None = None
    title_shown: str = ""
    error_open_requested: bool = False
    help_open: bool = False
    """Whether the Help window (F1) is shown."""
    seed_text: str | None = None
    """The Kernel panel's seed field while it is being typed."""
    dropped: list[str] = field(default_factory=list)
    """Paths dropped on the window, waiting for the next frame (:func:`actions.drop_files`)."""
    drop_callback: Any = None
    """The drop callback given to GLFW (:func:`designer.gui.app.drop_callback`), if any."""

    def apply(self, edit: Edit | None) -> None:
        """Apply a panel's edit (None: nothing changed) through :func:`apply_edit` (undo)."""
        if edit is not None:
            apply_edit(self.state, edit.spec, edit.label, edit.coalesce)

    def notify(self, text: str, kind: str = "info") -> None:
        """Say on the status bar what just happened (:meth:`Status.notify`).

        Parameters
        ----------
        text : str
            One line, e.g. ``"saved /path/a.json"``, ``"refused: a.json: ..."``.
        kind : {"info", "done", "refused", "error"}
            Colours the line (done green, refused amber, error red).
        """
        self.state.status_bar.notify(text, kind)

    def refuse(self, reason: str) -> None:
        """An action was refused: the error popup with ``reason``, and ``refused: reason`` on
        the status bar."""
        self.show_error(reason)
        self.notify(f"refused: {reason}", "refused")

    def show_error(self, message: str) -> None:
        """Open the error popup with ``message`` (the app keeps running)."""
        self.state.error = message
        self.error_open_requested = True
