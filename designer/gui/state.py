"""The GUI's state and every edit of it, without a window.

:class:`AppState` is the one object the panels read. Panels never change the spec in place:
they return a new spec (or None) and the app applies it with :func:`apply_edit`, which pushes
the undo history. The region operations below (:func:`add_region`, :func:`remove_region`, ...)
are pure functions ``spec -> spec`` that raise :class:`~designer.spec.SpecError` when the
result would not be a valid spec, so the caller can show why an edit was refused.

Disabled regions
----------------
A region is disabled by setting its weight to 0 (the spec allows weight-0 regions as long as
one region has a positive weight): it stays in the spec, is saved with weight 0, and no impulse
draws from it. Its previous weight is remembered in ``AppState.disabled_weights`` (keyed by
region index, kept in step by the region operations here) so enabling restores it; a region
with weight 0 and nothing remembered is enabled with weight 1. The last enabled region cannot
be disabled.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from designer.gui.canvas import CanvasView, Drag, Sector, normalise_orientation
from designer.gui.history import History
from designer.spec import MAX_REGIONS, NoiseSpec, SpecError, SpecProblem, replace, spec_to_dict

__all__ = [
    "AppState",
    "Edit",
    "Gesture",
    "UiFlags",
    "add_region",
    "apply_edit",
    "duplicate_region",
    "move_region",
    "redo",
    "region_sector",
    "remove_region",
    "set_region_enabled",
    "set_region_field",
    "set_region_geometry",
    "undo",
]


@dataclass(frozen=True)
class Edit:
    """What a panel returns when the user changed the design.

    Attributes
    ----------
    spec : NoiseSpec
        The new design.
    label : str
        What changed, for Edit > Undo.
    coalesce : str or None
        Gesture key for continuous edits (drags, sliders); see :func:`apply_edit`.
    """

    spec: NoiseSpec
    label: str
    coalesce: str | None = None


@dataclass
class Gesture:
    """A mouse gesture on the canvas, from press to release.

    Attributes
    ----------
    drag : Drag
        What the drag does to the geometry.
    press_pos : (float, float)
        Screen position of the press.
    key : str
        Coalesce key of the gesture's undo entry.
    started : bool
        Whether the mouse has moved far enough to count as a drag (not a click).
    """

    drag: Drag
    press_pos: tuple[float, float]
    key: str
    started: bool = False


@dataclass
class UiFlags:
    """View options of the GUI (not part of the design).

    Attributes
    ----------
    snap : bool
        Snap canvas drags to round values.
    show_twins : bool
        Draw the point-mirrored twins of the regions.
    show_heatmap : bool
        Draw the power spectrum under the regions.
    heatmap_measured : bool
        That spectrum is the measured (Welch) one of the preview, not the analytic one.
    heatmap_exemplar : bool
        That spectrum is the measured one of the last imported exemplar (File > Import from
        image), under the regions fitted to it; excludes ``heatmap_measured``.
    log_floor_decades : float
        Decades shown below the maximum on log-scaled spectra.
    tile_preview : bool
        Show the preview as 2 x 2 copies of its window, so that a seam would show (a periodic
        design tiles without one).
    antialias : bool
        Render the preview with the analytic pixel filter whenever its full-size render would
        alias (:func:`designer.gui.preview.aliases`: zoomed out; drafts follow that choice),
        and compare its FFT estimate with the filtered theory.
    """

    snap: bool = False
    show_twins: bool = True
    show_heatmap: bool = True
    heatmap_measured: bool = False
    heatmap_exemplar: bool = False
    log_floor_decades: float = 4.0
    tile_preview: bool = False
    antialias: bool = True


STATUS_KINDS = ("info", "done", "refused", "error")
"""Kinds of status-bar message (:meth:`Status.notify`); the bar colours them."""


class Status:
    """The status bar's line: what just happened, and its kind.

    Its one writer is :meth:`notify` (``Session.notify`` calls it); :attr:`text` and
    :attr:`kind` are read-only.
    """

    __slots__ = ("_kind", "_text")

    def __init__(self) -> None:
        self._text = ""
        self._kind = "info"

    @property
    def text(self) -> str:
        """The line shown."""
        return self._text

    @property
    def kind(self) -> str:
        """Its kind, one of :data:`STATUS_KINDS` (done green, refused amber, error red)."""
        return self._kind

    def notify(self, text: str, kind: str = "info") -> None:
        """Say on the status bar what just happened.

        Parameters
        ----------
        text : str
            One line, e.g. ``"saved /path/a.json"``, ``"refused: a.json: ..."``.
        kind : {"info", "done", "refused", "error"}

        Raises
        ------
        ValueError
            For another kind.
        """
        if kind not in STATUS_KINDS:
            raise ValueError(f"status kind {kind!r}; allowed: {', '.join(STATUS_KINDS)}")
        self._text = text
        self._kind = kind

    def __repr__(self) -> str:
        return f"Status({self._text!r}, {self._kind!r})"


@dataclass
class AppState:
    """Everything the GUI shows except GL resources (those live in ``GlResources``).

    Attributes
    ----------
    history : History[NoiseSpec]
        Undo/redo stack; its ``current`` is the design (:attr:`spec`).
    path : str or None
        File the design was opened from or last saved to.
    selection : int or None
        Selected region index.
    disabled_weights : dict of int to float
        Weights of disabled regions, to restore when enabled (see module docstring).
    flags : UiFlags
    canvas : CanvasView
        Where the spectrum canvas is and what it shows (updated every frame).
    drag : Gesture or None
        The canvas gesture in progress.
    gesture_serial : int
        Counter making each gesture's coalesce key unique.
    error : str or None
        Message of the error popup to show (None: none).
    status_bar : Status
        The status bar's line (:attr:`status` is its text), written by ``Status.notify``.
    field_errors : dict of str to str
        Why the last edit of a widget (keyed by widget label) was refused.
    recovery_offer : object or None
        A :class:`~designer.gui.files.Recovery` to offer at start-up.
    fit_canvas : bool
        Fit the canvas zoom to the design on the next frame.
    preview_window : (x0, y0, x1, y1) or None
        The noise-space window the preview shows (pan/zoom there is a view setting, not a
        design change); None follows ``spec.view.window``.
    """

    history: History[NoiseSpec]
    path: str | None = None
    selection: int | None = None
    disabled_weights: dict[int, float] = field(default_factory=dict)
    flags: UiFlags = field(default_factory=UiFlags)
    canvas: CanvasView = field(default_factory=CanvasView)
    drag: Gesture | None = None
    gesture_serial: int = 0
    error: str | None = None
    status_bar: Status = field(default_factory=Status)
    field_errors: dict[str, str] = field(default_factory=dict)
    recovery_offer: Any = None
    fit_canvas: bool = True
    preview_window: tuple[float, float, float, float] | None = None

    @property
    def spec(self) -> NoiseSpec:
        """The current design (always valid): the history's current entry."""
        return self.history.current

    @property
    def status(self) -> str:
        """The status bar's text (:attr:`status_bar`; read-only: ``Status.notify`` writes)."""
        return self.status_bar.text

    @property
    def shown_window(self) -> tuple[float, float, float, float]:
        """The window the preview renders."""
        if self.preview_window is not None:
            return self.preview_window
        return self.spec.view.window

    @classmethod
    def new(cls, spec: NoiseSpec, path: str | None = None, saved: bool = True) -> AppState:
        """A fresh state showing ``spec``.

        Parameters
        ----------
        spec : NoiseSpec
        path : str, optional
            Its file.
        saved : bool
            Whether ``spec`` is what is on disk.
        """
        history: History[NoiseSpec] = History(spec)
        history.reset(spec, saved=saved)
        return cls(history=history, path=path, selection=0)

    @property
    def dirty(self) -> bool:
        """Whether there are unsaved changes."""
        return self.history.dirty

    @property
    def title(self) -> str:
        """Window title: file name (or the spec's name), ``*`` when unsaved."""
        from pathlib import Path

        name = Path(self.path).name if self.path else f"{self.spec.name} (no file)"
        return f"{'*' if self.dirty else ''}{name} - Gabor Designer"

    def region_enabled(self, index: int) -> bool:
        """Whether region ``index`` takes part in the noise (weight > 0)."""
        return self.spec.regions[index].weight > 0.0


def _fix_selection(state: AppState) -> None:
    count = len(state.spec.regions)
    if state.selection is not None and not 0 <= state.selection < count:
        state.selection = count - 1 if count else None
    state.disabled_weights = {i: w for i, w in state.disabled_weights.items() if 0 <= i < count}


def apply_edit(
    state: AppState, new_spec: NoiseSpec | None, label: str, coalesce: str | None = None
) -> bool:
    """Make ``new_spec`` the current design and record it for undo.

    Parameters
    ----------
    state : AppState
    new_spec : NoiseSpec or None
        None (a panel's "nothing changed") does nothing.
    label : str
        What the edit did, shown in Edit > Undo.
    coalesce : str, optional
        Gesture key: consecutive edits with the same key are one undo step (see
        :meth:`History.push`).

    Returns
    -------
    bool
        Whether the design changed.
    """
    if new_spec is None or new_spec == state.spec:
        return False
    state.history.push(new_spec, label, coalesce)
    _fix_selection(state)
    return True


def undo(state: AppState) -> bool:
    """Undo the last edit; returns whether anything happened."""
    if state.history.undo() is None:
        return False
    state.drag = None
    _fix_selection(state)
    return True


def redo(state: AppState) -> bool:
    """Redo the last undone edit; returns whether anything happened."""
    if state.history.redo() is None:
        return False
    state.drag = None
    _fix_selection(state)
    return True


# --------------------------------------------------------------------------------------------
# Region operations (pure: spec in, spec out; SpecError when refused)


def _regions(spec: NoiseSpec) -> list[dict[str, Any]]:
    regions: list[dict[str, Any]] = spec_to_dict(spec)["regions"]
    return regions


def _refuse(field_path: str, message: str) -> SpecError:
    return SpecError("<spec>", [SpecProblem(field_path, None, message)])


def region_sector(spec: NoiseSpec, index: int) -> Sector:
    """Geometry of region ``index`` as a canvas :class:`Sector`."""
    region = spec.regions[index]
    return Sector(tuple(region.frequency), tuple(region.orientation))  # type: ignore[arg-type]


def add_region(spec: NoiseSpec, sector: Sector, weight: float = 1.0) -> NoiseSpec:
    """``spec`` with a region of geometry ``sector`` appended.

    Raises
    ------
    SpecError
        When the spec already has :data:`~designer.spec.MAX_REGIONS` regions, or the region
        is invalid.
    """
    regions = _regions(spec)
    if len(regions) >= MAX_REGIONS:
        raise _refuse("regions", f"already {MAX_REGIONS} regions; allowed: 1 to {MAX_REGIONS}")
    region: dict[str, Any] = {
        "frequency": list(sector.frequency),
        "orientation": list(normalise_orientation(*sector.orientation)),
        "weight": weight,
    }
    if spec.dimension != "2d":
        region["elevation"] = [0.0, 0.0]
    regions.append(region)
    return replace(spec, regions=regions)


def set_region_geometry(spec: NoiseSpec, index: int, sector: Sector) -> NoiseSpec:
    """``spec`` with region ``index`` given the geometry ``sector`` (weight kept)."""
    regions = _regions(spec)
    regions[index]["frequency"] = list(sector.frequency)
    regions[index]["orientation"] = list(sector.orientation)
    return replace(spec, regions=regions)


def set_region_field(spec: NoiseSpec, index: int, name: str, value: Any) -> NoiseSpec:
    """``spec`` with field ``name`` of region ``index`` set to ``value``, re-validated.

    Raises
    ------
    SpecError
        When the value is refused (the message names ``regions[index].name``).
    """
    regions = _regions(spec)
    regions[index][name] = value
    return replace(spec, regions=regions)


def duplicate_region(spec: NoiseSpec, index: int) -> NoiseSpec:
    """``spec`` with a copy of region ``index`` inserted right after it."""
    regions = _regions(spec)
    if len(regions) >= MAX_REGIONS:
        raise _refuse("regions", f"already {MAX_REGIONS} regions; allowed: 1 to {MAX_REGIONS}")
    regions.insert(index + 1, dict(regions[index]))
    return replace(spec, regions=regions)


def remove_region(spec: NoiseSpec, index: int) -> NoiseSpec:
    """``spec`` without region ``index``.

    Raises
    ------
    SpecError
        When it is the only region, or the only one with a positive weight.
    """
    regions = _regions(spec)
    if len(regions) <= 1:
        raise _refuse("regions", "cannot remove the last region; a spec needs at least one")
    del regions[index]
    return replace(spec, regions=regions)


def move_region(spec: NoiseSpec, index: int, offset: int) -> NoiseSpec:
    """``spec`` with region ``index`` moved by ``offset`` places (clamped to the list)."""
    regions = _regions(spec)
    target = max(0, min(len(regions) - 1, index + offset))
    region = regions.pop(index)
    regions.insert(target, region)
    return replace(spec, regions=regions)


def set_region_enabled(state: AppState, index: int, enabled: bool) -> NoiseSpec | None:
    """The spec with region ``index`` enabled or disabled (see the module docstring).

    Parameters
    ----------
    state : AppState
        Its ``disabled_weights`` is updated.
    index : int
    enabled : bool

    Returns
    -------
    NoiseSpec or None
        None when nothing changes.

    Raises
    ------
    SpecError
        When disabling the last enabled region.
    """
    weight = state.spec.regions[index].weight
    if enabled == (weight > 0.0):
        return None
    if enabled:
        restored = state.disabled_weights.pop(index, 1.0)
        return set_region_field(state.spec, index, "weight", restored if restored > 0 else 1.0)
    others = [r.weight for i, r in enumerate(state.spec.regions) if i != index]
    if not any(w > 0 for w in others):
        raise _refuse(f"regions[{index}].weight", "cannot disable the last enabled region")
    new = set_region_field(state.spec, index, "weight", 0.0)
    state.disabled_weights[index] = weight
    return new


def remap_after_remove(state: AppState, index: int) -> None:
    """Shift ``disabled_weights`` and the selection after region ``index`` was removed."""
    state.disabled_weights = {
        (i - 1 if i > index else i): w for i, w in state.disabled_weights.items() if i != index
    }
    if state.selection is not None and state.selection >= index:
        state.selection = max(0, state.selection - 1)


def remap_after_move(state: AppState, index: int, target: int) -> None:
    """Keep ``disabled_weights`` and the selection with their region after a move."""
    order = list(range(len(state.spec.regions)))
    moved = order.pop(index)
    order.insert(target, moved)
    new_of_old = {old: new for new, old in enumerate(order)}
    state.disabled_weights = {new_of_old.get(i, i): w for i, w in state.disabled_weights.items()}
    if state.selection is not None:
        state.selection = new_of_old.get(state.selection, state.selection)
