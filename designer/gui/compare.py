"""A/B compare: the design (A) beside a snapshot of it (B), and what differs between them.

*Hold as B* (Ctrl+B) snapshots the current design as B; the preview, the spectrum canvas and
the FFT estimate then show A, B, or both side by side with a split line (:class:`Compare`).
B is read-only: every edit acts on A. :func:`region_diff` says which regions were added,
removed or changed from B to A (and which fields of a changed one), :func:`field_changes` what
else differs (kernel, seed, colormap, ...).

Pure: no imgui, no GL. The app renders B once when it is held (and again when the view
changes, never while A is being dragged) and keeps the result in B's
:class:`~designer.gui.view.DesignView`, filled by the same steps as A's.

Matching regions
----------------
A spec's regions carry no identity, so B's and A's are matched by an order-keeping alignment
(edit distance): keeping an equal region costs 0, removing or adding one costs 1, matching a
region to a different one costs ``2 * (fields that differ) / (fields compared)``. A region
moved on the canvas (frequency and orientation changed, weight kept) is therefore "changed",
and one that differs in every field counts as removed and added. Ties prefer removal and
addition over a change.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

from designer.gui.view import DesignView
from designer.spec import NoiseSpec, spec_to_dict

__all__ = [
    "MODES",
    "Compare",
    "FieldChange",
    "Piece",
    "RegionChange",
    "RegionDiff",
    "compare_pieces",
    "field_changes",
    "image_uv",
    "move_split",
    "region_diff",
]

Mode = Literal["a", "b", "split"]
MODES: tuple[Mode, ...] = ("a", "b", "split")
"""What the compared panels show: A, B, or A left and B right of the split line."""

Window = tuple[float, float, float, float]

SPLIT_MARGIN = 0.02
"""The split line stays this fraction of the width away from either edge."""

_REGION_FIELDS_2D = ("frequency", "orientation", "weight")
_REGION_FIELDS_3D = (*_REGION_FIELDS_2D, "elevation")


@dataclass(frozen=True)
class FieldChange:
    """One field whose value differs between B and A.

    Attributes
    ----------
    field : str
        Its path: ``frequency`` in a region, ``kernel.bandwidth`` in the spec.
    b, a : object
        Its value in B and in A (JSON-like: floats, lists, strings).
    """

    field: str
    b: Any
    a: Any


@dataclass(frozen=True)
class RegionChange:
    """A region of B matched to a different region of A.

    Attributes
    ----------
    b_index, a_index : int
        Its index in B and in A (zero-based; the panels number from 1).
    fields : tuple of FieldChange
        The fields that differ, in the order frequency, orientation, weight, elevation.
    """

    b_index: int
    a_index: int
    fields: tuple[FieldChange, ...]


@dataclass(frozen=True)
class RegionDiff:
    """How A's regions differ from B's.

    Attributes
    ----------
    added : tuple of int
        Indices in A of regions B does not have.
    removed : tuple of int
        Indices in B of regions A no longer has.
    changed : tuple of RegionChange
        Matched regions that differ.
    unchanged : int
        How many regions are the same in both.
    """

    added: tuple[int, ...] = ()
    removed: tuple[int, ...] = ()
    changed: tuple[RegionChange, ...] = ()
    unchanged: int = 0

    @property
    def empty(self) -> bool:
        """Whether the regions are the same."""
        return not (self.added or self.removed or self.changed)

    def lines(self) -> list[str]:
        """The differences in words, one per line, regions numbered from 1 (e.g.
        ``region 2 changed: frequency [24, 32] -> [30, 40]``)."""
        out = [f"region {i + 1} added" for i in self.added]
        out += [f"region {i + 1} of B removed" for i in self.removed]
        for change in self.changed:
            where = (
                f"region {change.a_index + 1}"
                if change.a_index == change.b_index
                else f"region {change.b_index + 1} of B (now {change.a_index + 1})"
            )
            parts = [f"{c.field} {_short(c.b)} -> {_short(c.a)}" for c in change.fields]
            out.append(f"{where} changed: " + ", ".join(parts))
        return out


def _short(value: Any) -> str:
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_short(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def _region_fields(region: dict[str, Any], names: tuple[str, ...]) -> tuple[Any, ...]:
    return tuple(region.get(name) for name in names)


def region_diff(b: NoiseSpec, a: NoiseSpec) -> RegionDiff:
    """The regions added, removed and changed from ``b`` (the held design) to ``a``.

    Parameters
    ----------
    b : NoiseSpec
        The design held as B.
    a : NoiseSpec
        The current design.

    Returns
    -------
    RegionDiff
        See the module docstring for how regions are matched.
    """
    solid = b.dimension != "2d" or a.dimension != "2d"
    names = _REGION_FIELDS_3D if solid else _REGION_FIELDS_2D
    rb = [_region_fields(r, names) for r in spec_to_dict(b)["regions"]]
    ra = [_region_fields(r, names) for r in spec_to_dict(a)["regions"]]

    def change_cost(i: int, j: int) -> float:
        differ = sum(x != y for x, y in zip(rb[i], ra[j], strict=True))
        return 2.0 * differ / len(names)

    n, m = len(rb), len(ra)
    cost = [[0.0] * (m + 1) for _ in range(n + 1)]
    for i in range(1, n + 1):
        cost[i][0] = float(i)
    for j in range(1, m + 1):
        cost[0][j] = float(j)
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost[i][j] = min(
                cost[i - 1][j] + 1.0,
                cost[i][j - 1] + 1.0,
                cost[i - 1][j - 1] + change_cost(i - 1, j - 1),
            )
    added: list[int] = []
    removed: list[int] = []
    changed: list[RegionChange] = []
    unchanged = 0
    i, j = n, m
    eps = 1e-12
    while i > 0 or j > 0:  # walk back, preferring removal / addition on ties
        if i > 0 and abs(cost[i][j] - (cost[i - 1][j] + 1.0)) < eps:
            removed.append(i - 1)
            i -= 1
        elif j > 0 and abs(cost[i][j] - (cost[i][j - 1] + 1.0)) < eps:
            added.append(j - 1)
            j -= 1
        else:
            fields = tuple(
                FieldChange(name, x, y)
                for name, x, y in zip(names, rb[i - 1], ra[j - 1], strict=True)
                if x != y
            )
            if fields:
                changed.append(RegionChange(i - 1, j - 1, fields))
            else:
                unchanged += 1
            i, j = i - 1, j - 1
    return RegionDiff(
        tuple(sorted(added)), tuple(sorted(removed)), tuple(reversed(changed)), unchanged
    )


def _flatten(value: Any, prefix: str, out: dict[str, Any]) -> None:
    if isinstance(value, dict):
        for key, item in value.items():
            _flatten(item, f"{prefix}.{key}" if prefix else key, out)
    else:
        out[prefix] = value


def field_changes(b: NoiseSpec, a: NoiseSpec) -> tuple[FieldChange, ...]:
    """The fields other than the regions that differ from ``b`` to ``a``.

    Nested fields are named by their path (``kernel.bandwidth``, ``view.window``,
    ``material.roughness``); a colormap counts as one field (``colormap``).

    Returns
    -------
    tuple of FieldChange
        In the order of the spec's fields.
    """
    flat_b: dict[str, Any] = {}
    flat_a: dict[str, Any] = {}
    for spec, flat in ((b, flat_b), (a, flat_a)):
        data = spec_to_dict(spec)
        data.pop("regions")
        colormap = data.pop("colormap")
        _flatten(data, "", flat)
        flat["colormap"] = colormap.get("name") or colormap.get("stops")
    keys = list(flat_b) + [k for k in flat_a if k not in flat_b]
    return tuple(
        FieldChange(key, flat_b.get(key), flat_a.get(key))
        for key in keys
        if flat_b.get(key) != flat_a.get(key)
    )


def move_split(split: float, dx: float, width: float) -> float:
    """The split line's position (fraction of the width from the left) after dragging it by
    ``dx`` pixels over an image ``width`` pixels wide, kept :data:`SPLIT_MARGIN` from the edges.
    """
    if width <= 0:
        return split
    return min(1.0 - SPLIT_MARGIN, max(SPLIT_MARGIN, split + dx / width))


def image_uv(shown: Window, rendered: Window) -> tuple[float, float, float, float]:
    """Texture coordinates ``(u0, v0, u1, v1)`` (v down, as imgui draws images) that show the
    noise window ``shown`` from an image rendered over ``rendered``.

    Equal windows give ``(0, 0, 1, 1)``. While B's image is being re-rendered after the view
    was panned or zoomed, its old image is drawn with these coordinates, so both sides of the
    split show the same place (the part outside the old image repeats its edge).
    """
    x0, y0, x1, y1 = rendered
    width, height = x1 - x0, y1 - y0
    sx0, sy0, sx1, sy1 = shown
    u0, u1 = (sx0 - x0) / width, (sx1 - x0) / width
    v0, v1 = (y1 - sy1) / height, (y1 - sy0) / height  # row 0 is the top (y1)
    return u0, v0, u1, v1


Rect = tuple[float, float, float, float]
"""A screen rectangle ``(x0, y0, x1, y1)``, pixels."""

FULL_UV = (0.0, 0.0, 1.0, 1.0)


@dataclass(frozen=True)
class Piece:
    """One image drawn in the preview: which design's texture, where, and which part of it.

    Attributes
    ----------
    side : {"a", "b"}
        A's texture (``preview``) or B's (``preview_b``).
    rect : (x0, y0, x1, y1)
        Where on screen, pixels.
    uv : (u0, v0, u1, v1)
        The part of the texture drawn there (v down, as imgui draws images).
    """

    side: Literal["a", "b"]
    rect: Rect
    uv: tuple[float, float, float, float]


def _cut(
    rect: Rect, uv: tuple[float, float, float, float], x_from: float, x_to: float
) -> tuple[Rect, tuple[float, float, float, float]]:
    """The part of ``rect`` between screen x ``x_from`` and ``x_to``, with its texture part."""
    x0, y0, x1, y1 = rect
    u0, v0, u1, v1 = uv
    t0, t1 = (x_from - x0) / (x1 - x0), (x_to - x0) / (x1 - x0)
    return (x_from, y0, x_to, y1), (u0 + t0 * (u1 - u0), v0, u0 + t1 * (u1 - u0), v1)


def compare_pieces(
    rects: list[Rect], mode: Mode, split_x: float, uv_b: tuple[float, float, float, float]
) -> list[Piece]:
    """What the preview draws where: each of ``rects`` (one square, or the copies of *Tile*)
    shows A, B, or, with the split, A left and B right of the screen x ``split_x``.

    Parameters
    ----------
    rects : list of (x0, y0, x1, y1)
        The squares that each show the whole image, pixels.
    mode : {"a", "b", "split"}
        What is shown (:attr:`Compare.mode`; "a" when no B is held or drawn yet).
    split_x : float
        Screen x of the split line (crossing every rectangle it passes, copies included).
    uv_b : (u0, v0, u1, v1)
        The part of B's texture that shows A's window (:func:`image_uv`).

    Returns
    -------
    list of Piece
        In drawing order; a rectangle the split line crosses gives two.

    Examples
    --------
    >>> [p.side for p in compare_pieces([(0, 0, 10, 10), (10, 0, 20, 10)], "split", 15, FULL_UV)]
    ['a', 'a', 'b']
    """
    pieces: list[Piece] = []
    for rect in rects:
        x0, x1 = rect[0], rect[2]
        if mode == "a":
            pieces.append(Piece("a", rect, FULL_UV))
        elif mode == "b":
            pieces.append(Piece("b", rect, uv_b))
        else:
            if split_x > x0:
                pieces.append(Piece("a", *_cut(rect, FULL_UV, x0, min(x1, split_x))))
            if split_x < x1:
                pieces.append(Piece("b", *_cut(rect, uv_b, max(x0, split_x), x1)))
    return pieces


@dataclass
class Compare:
    """The A/B state of the session.

    Attributes
    ----------
    held : NoiseSpec or None
        The design held as B (None: nothing held, only A is shown).
    mode : {"a", "b", "split"}
        What the preview, canvas and FFT panels show.
    split : float
        The split line, as a fraction of the width from the left (A left of it, B right).
    view : DesignView
        What is shown of B (textures ``preview_b``, ``fft_measured_b``, ...), filled by the
        same steps as A's (``frame.update_view``).
    requested : tuple or None
        The key (spec, window, size, anti-aliased) of B's render asked for from the CPU worker
        and not yet shown.
    dragging_split : bool
        Whether the split line is being dragged in the preview.
    """

    held: NoiseSpec | None = None
    mode: Mode = "a"
    split: float = 0.5
    view: DesignView = field(default_factory=lambda: DesignView("_b"))
    requested: tuple[Any, ...] | None = None
    dragging_split: bool = False

    def hold(self, spec: NoiseSpec) -> None:
        """Hold ``spec`` as B (what was shown of the previous B is forgotten)."""
        self.held = spec
        self.view = DesignView("_b")
        self.requested = None

    def release(self) -> None:
        """Let B go: only A is shown."""
        self.held = None
        self.mode = "a"
        self.view = DesignView("_b")
        self.requested = None

    def flip(self) -> Mode:
        """Show B if A (or the split) is shown, else A; nothing without a held B."""
        if self.held is not None:
            self.mode = "a" if self.mode == "b" else "b"
        return self.mode

    def toggle_split(self) -> Mode:
        """Show the split, or A again if the split is shown; nothing without a held B."""
        if self.held is not None:
            self.mode = "a" if self.mode == "split" else "split"
        return self.mode

    @property
    def shows_b(self) -> bool:
        """Whether B is on screen (alone or in the split)."""
        return self.held is not None and self.mode in ("b", "split")
