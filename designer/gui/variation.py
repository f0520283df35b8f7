"""The Variation panel's logic: procedural fields and painted maps on a spec (no window, no GL).

Every function takes a spec and returns a new, validated spec (or raises
:class:`~designer.spec.SpecError`), so a refused edit leaves the design as it was.

Painted maps (:mod:`designer.gui.brushes`) live in memory as numpy arrays
(:class:`MapScratch`); each stroke also writes its map to a new scratch file (float32 EXR) that
the spec being edited references by absolute path, so the renderers read it and every undo
step keeps its own map. Save (:func:`save_painted_maps`) writes the maps the saved spec uses to
``<spec stem>_maps/`` beside it (atomically, :mod:`designer.atomic`) and references them by
relative path, with the window they were painted over. Float EXR keeps the values exact
(degrees in [0, 180) for a comb map, [0, 1] for a mask, > 0 for a scale), so no ``range`` is
needed.

Painting is live (:class:`LivePaint`): the press starts a :class:`~designer.gui.brushes.LiveStroke`
on the field's map, every mouse move stamps the new stretch at once (the overlay samples that
map in memory every frame, :func:`live_overlay`), and the spec reading the map so far
(:func:`live_stroke_spec`) replaces the design at most every :data:`LIVE_INTERVAL` seconds, so
the preview follows the brush; all of a stroke's specs share one undo key
(:attr:`LivePaint.undo_key`), so the stroke stays one undo step, and the spec at the release is
the one :func:`stroke_spec` gives for the whole drag.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from designer.gui.brushes import (
    Brush,
    LiveStroke,
    comb_degrees,
    empty_map,
    paint_stroke,
    pixel_centres,
)
from designer.gui.preview import Throttle
from designer.spec import NoiseSpec, relocate_maps, replace, spec_to_dict

__all__ = [
    "BRUSH_ROLES",
    "FIELD_CHOICES",
    "LIVE_INTERVAL",
    "LOCAL_WINDOW",
    "MAP_SHAPE",
    "LivePaint",
    "LocalProbe",
    "MapScratch",
    "Overlay",
    "Painting",
    "begin_live_stroke",
    "brush_field",
    "finish_live_stroke",
    "live_overlay",
    "live_stroke_spec",
    "local_probe",
    "overlay_samples",
    "painted_spec",
    "procedural_field",
    "save_painted_maps",
    "set_region_mask",
    "set_variation_field",
    "starting_map",
    "stroke_spec",
    "write_map",
]

FIELD_CHOICES: dict[str, tuple[str, ...]] = {
    "rotation": ("none", "constant", "linear", "radial", "vortex"),
    "frequency_scale": ("none", "constant", "linear", "radial"),
    "mask": ("none", "constant", "linear", "radial"),
}
"""The procedural kinds the panel offers for each role (``none`` removes the field)."""

_IDENTITY = {"rotation": 0.0, "frequency_scale": 1.0, "mask": 1.0}
_RAMP = {"rotation": (0.0, 90.0), "frequency_scale": (1.0, 2.0), "mask": (1.0, 0.0)}


def procedural_field(
    kind: str, role: str, window: tuple[float, float, float, float]
) -> dict[str, Any] | None:
    """A starting field of a kind for a role, laid out over the view window.

    Parameters
    ----------
    kind : str
        One of :data:`FIELD_CHOICES` ``[role]``.
    role : {"rotation", "frequency_scale", "mask"}
    window : (x0, y0, x1, y1)
        The spec's ``view.window``, noise units.

    Returns
    -------
    dict or None
        The field as JSON-like values (a linear ramp from the window's left edge to its right
        edge at mid-height, a radial ramp from its centre to half its smaller side, a vortex
        around its centre); None for ``"none"``.
    """
    if kind not in FIELD_CHOICES[role]:
        raise ValueError(f"{kind!r} is not a {role} field; expected {FIELD_CHOICES[role]}")
    x0, y0, x1, y1 = window
    centre = [(x0 + x1) / 2, (y0 + y1) / 2]
    ramp = list(_RAMP[role])
    if kind == "none":
        return None
    if kind == "constant":
        return {"constant": _IDENTITY[role]}
    if kind == "linear":
        return {"linear": {"from": [x0, centre[1]], "to": [x1, centre[1]], "values": ramp}}
    if kind == "radial":
        radius = min(x1 - x0, y1 - y0) / 2
        return {"radial": {"center": centre, "radius": radius, "values": ramp}}
    return {"vortex": {"center": centre}}


def _field_data(value: Mapping[str, Any] | Any | None) -> Any:
    if value is None or isinstance(value, Mapping):
        return value
    return value.model_dump(mode="json")


def set_variation_field(
    spec: NoiseSpec, role: str, value: Mapping[str, Any] | Any | None
) -> NoiseSpec:
    """The spec with ``variation.<role>`` replaced (None removes it).

    Parameters
    ----------
    spec : NoiseSpec
    role : {"rotation", "frequency_scale"}
    value : mapping, FieldSpec or None
        The new field.

    Returns
    -------
    NoiseSpec
        Validated; ``variation`` is dropped when no field is left.

    Raises
    ------
    SpecError
        When the field is not allowed (e.g. a 3D spec, a scale <= 0).
    """
    if role not in ("rotation", "frequency_scale"):
        raise ValueError(f"{role!r}; expected rotation or frequency_scale")
    data = spec_to_dict(spec)
    variation = dict(data.get("variation") or {})
    new = _field_data(value)
    if new is None:
        variation.pop(role, None)
    else:
        variation[role] = new
    return replace(spec, variation=variation or None)


def set_region_mask(
    spec: NoiseSpec, index: int, value: Mapping[str, Any] | Any | None
) -> NoiseSpec:
    """The spec with ``regions[index].mask`` replaced (None removes it).

    Parameters
    ----------
    spec : NoiseSpec
    index : int
        The region (0-based).
    value : mapping, FieldSpec or None

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        When the mask is not allowed.
    """
    regions = [region.model_dump(mode="json") for region in spec.regions]
    new = _field_data(value)
    if new is None:
        regions[index].pop("mask", None)
    else:
        regions[index]["mask"] = new
    return replace(spec, regions=regions)


MAP_SHAPE = (256, 256)
"""``(H, W)`` of a new painted map (over the spec's ``view.window``)."""

BRUSH_ROLES = {"comb": "rotation", "scale": "frequency_scale", "mask": "mask"}
"""The field role each brush paints."""


@dataclass
class MapScratch:
    """The painted maps of a session: in memory, each also in a scratch file the renderer reads.

    Every stroke makes a new map, kept here by the absolute path of its scratch file (never
    rewritten), so each undo step's spec keeps reading its own map; Save copies the ones the
    saved spec uses beside it (:func:`save_painted_maps`).

    Attributes
    ----------
    folder : Path or None
        The scratch folder (made at the first stroke, in the system's temporary folder;
        removed when the app exits: Save keeps the maps the design uses).
    maps : dict of str to ndarray
        Scratch path to the map as the brush paints it (comb: doubled-angle vectors, shape
        (H, W, 2); mask and scale: shape (H, W)).
    strokes : int
        Maps written so far (names the scratch files; a live stroke writes several).
    strokes_begun : int
        Strokes begun so far (names each stroke's undo key).
    """

    folder: Path | None = None
    maps: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    strokes: int = 0
    strokes_begun: int = 0

    def owns(self, image: str | None) -> bool:
        """True when ``image`` is one of this session's scratch maps.

        Parameters
        ----------
        image : str or None
            An image field's path.

        Returns
        -------
        bool
        """
        return image is not None and image in self.maps

    def add(self, role: str, values: NDArray[np.float64]) -> str:
        """Keep a new map and write its scratch file; its absolute path.

        Parameters
        ----------
        role : {"rotation", "frequency_scale", "mask"}
        values : ndarray of float64
            As the brush paints it.

        Returns
        -------
        str
        """
        if self.folder is None:
            self.folder = Path(tempfile.mkdtemp(prefix="gabor-maps-"))
            atexit.register(shutil.rmtree, self.folder, ignore_errors=True)
        self.strokes += 1
        path = os.fspath(self.folder / f"stroke{self.strokes:04d}-{role}.exr")
        write_map(path, field_values(role, values), durable=False)
        self.maps[path] = values
        return path

    def forget(self, image: str) -> None:
        """Drop a map no spec of the history reads any more (a live stroke's superseded map);
        its file stays until the app exits (a render may still be reading it).

        Parameters
        ----------
        image : str
            A scratch path from :meth:`add`.
        """
        self.maps.pop(image, None)


def field_values(role: str, values: NDArray[np.float64]) -> NDArray[np.float32]:
    """A painted map as its image field reads it.

    Parameters
    ----------
    role : {"rotation", "frequency_scale", "mask"}
    values : ndarray of float64
        As the brush paints it (comb: doubled-angle vectors, shape (H, W, 2)).

    Returns
    -------
    ndarray of float32, shape (H, W)
        Degrees in [0, 180) for rotation, the values themselves otherwise.
    """
    if role == "rotation":
        return comb_degrees(values).astype(np.float32)
    return np.asarray(values, dtype=np.float32)


def brush_field(spec: NoiseSpec, kind: str, region: int) -> tuple[str, Any]:
    """The field a brush paints on: its path in the spec and its current value.

    Parameters
    ----------
    spec : NoiseSpec
    kind : {"comb", "mask", "scale"}
    region : int
        The selected region (mask only).

    Returns
    -------
    path : str
        ``variation.rotation``, ``variation.frequency_scale`` or ``regions[j].mask``.
    field : FieldSpec or None
    """
    role = BRUSH_ROLES[kind]
    if role == "mask":
        return f"regions[{region}].mask", spec.regions[region].mask
    variation = spec.variation
    return f"variation.{role}", None if variation is None else getattr(variation, role)


def starting_map(
    spec: NoiseSpec, scratch: MapScratch, kind: str, region: int
) -> tuple[NDArray[np.float64], tuple[float, float, float, float]]:
    """The map a stroke starts from, and the window it covers.

    A scratch map is taken as it is; any other field (procedural or a file) is sampled at the
    pixel centres of a :data:`MAP_SHAPE` map over ``view.window``, so painting refines it; no
    field gives the identity (:func:`designer.gui.brushes.empty_map`).

    Parameters
    ----------
    spec : NoiseSpec
    scratch : MapScratch
    kind : {"comb", "mask", "scale"}
    region : int

    Returns
    -------
    values : ndarray of float64
    window : (x0, y0, x1, y1)

    Raises
    ------
    SpecError
        When the current field's map cannot be read.
    """
    from designer.fields import field_sampler

    path, current = brush_field(spec, kind, region)
    role = BRUSH_ROLES[kind]
    window = tuple(spec.view.window)[:4]
    if current is not None and scratch.owns(current.image):
        assert current.window is not None
        return np.array(scratch.maps[current.image]), current.window
    if current is None:
        return empty_map(kind, MAP_SHAPE), window  # type: ignore[return-value]
    points = pixel_centres(window, MAP_SHAPE).reshape(-1, 2)  # type: ignore[arg-type]
    sampled = field_sampler(spec, current, path, role).sample(points).reshape(MAP_SHAPE)
    if role == "rotation":
        return np.stack([np.cos(2 * sampled), np.sin(2 * sampled)], axis=-1), window  # type: ignore[return-value]
    return sampled, window  # type: ignore[return-value]


def stroke_spec(
    spec: NoiseSpec, scratch: MapScratch, brush: Brush, points: ArrayLike, region: int
) -> NoiseSpec:
    """The spec after one brush stroke (one undo step): its field reads the new map.

    Parameters
    ----------
    spec : NoiseSpec
    scratch : MapScratch
        Keeps the new map (and writes its scratch file).
    brush : Brush
    points : array_like of float, shape (N, 2)
        The stroke, noise units.
    region : int
        The selected region (mask brush).

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        When the spec cannot take the field (e.g. a 3D spec).
    """
    values, window = starting_map(spec, scratch, brush.kind, region)
    painted = paint_stroke(values, window, brush, points)
    return painted_spec(spec, scratch, brush.kind, painted, window, region)


def painted_spec(
    spec: NoiseSpec,
    scratch: MapScratch,
    kind: str,
    values: NDArray[np.float64],
    window: tuple[float, float, float, float],
    region: int,
) -> NoiseSpec:
    """The spec whose brush field reads a painted map (kept in ``scratch``, a new file).

    Parameters
    ----------
    spec : NoiseSpec
    scratch : MapScratch
    kind : {"comb", "mask", "scale"}
    values : ndarray of float64
        The map as the brush paints it.
    window : (x0, y0, x1, y1)
        Noise units the map covers.
    region : int
        The selected region (mask brush).

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        When the spec cannot take the field.
    """
    role = BRUSH_ROLES[kind]
    image = {"image": scratch.add(role, values), "window": list(window)}
    if role == "mask":
        return set_region_mask(spec, region, image)
    return set_variation_field(spec, role, image)


LIVE_INTERVAL = 0.1
"""Seconds between two live specs while a stroke is dragged (each one a new scratch map, a new
design to render: about 10 preview updates a second; the overlay follows every frame)."""


@dataclass
class LivePaint:
    """A stroke being dragged on the preview.

    Attributes
    ----------
    base : NoiseSpec
        The design when the stroke began (each live spec is it with the map so far).
    region : int
        The selected region (mask brush).
    stroke : LiveStroke
        The map being painted.
    undo_key : str
        The undo key every spec of this stroke carries (one undo step per stroke).
    pushed_stamps : int
        :attr:`LiveStroke.stamps` when the last live spec was made (-1: none yet).
    spec : NoiseSpec or None
        The last live spec (None: none yet).
    """

    base: NoiseSpec
    region: int
    stroke: LiveStroke
    undo_key: str
    pushed_stamps: int = -1
    spec: NoiseSpec | None = None

    @property
    def role(self) -> str:
        """The field the stroke paints (``rotation``, ``frequency_scale`` or ``mask``)."""
        return BRUSH_ROLES[self.stroke.brush.kind]


def begin_live_stroke(
    spec: NoiseSpec, scratch: MapScratch, brush: Brush, region: int, point: tuple[float, float]
) -> LivePaint:
    """Start a stroke at ``point`` (stamped at once, but for a comb that needs a direction).

    Parameters
    ----------
    spec : NoiseSpec
        The design now.
    scratch : MapScratch
    brush : Brush
    region : int
    point : (float, float)
        Where the button went down, noise units.

    Returns
    -------
    LivePaint

    Raises
    ------
    SpecError
        When the field's current map cannot be read.
    """
    values, window = starting_map(spec, scratch, brush.kind, region)
    stroke = LiveStroke.begin(values, window, brush)
    stroke.add(point)
    scratch.strokes_begun += 1
    return LivePaint(spec, region, stroke, f"brush stroke {scratch.strokes_begun}")


def live_stroke_spec(live: LivePaint, scratch: MapScratch) -> NoiseSpec | None:
    """The base design reading the map painted so far; None when nothing was stamped since
    the last one (or at all).

    The previous live map is dropped from ``scratch`` (the stroke's undo step now holds this
    one).

    Parameters
    ----------
    live : LivePaint
    scratch : MapScratch

    Returns
    -------
    NoiseSpec or None

    Raises
    ------
    SpecError
        When the spec cannot take the field.
    """
    stamps = live.stroke.stamps
    if stamps == 0 or stamps == live.pushed_stamps:
        return None
    previous = live.spec
    spec = painted_spec(
        live.base,
        scratch,
        live.stroke.brush.kind,
        live.stroke.result(),
        live.stroke.window,
        live.region,
    )
    if previous is not None:
        _, old = brush_field(previous, live.stroke.brush.kind, live.region)
        if old is not None and old.image is not None:
            scratch.forget(old.image)
    live.pushed_stamps = stamps
    live.spec = spec
    return spec


def finish_live_stroke(live: LivePaint, scratch: MapScratch) -> NoiseSpec | None:
    """The design at the release: the base reading the whole stroke's map (the last live spec
    when nothing was stamped since); None for a stroke that stamped nothing.

    Parameters
    ----------
    live : LivePaint
    scratch : MapScratch

    Returns
    -------
    NoiseSpec or None

    Raises
    ------
    SpecError
        When the spec cannot take the field.
    """
    return live_stroke_spec(live, scratch) or live.spec


def live_overlay(overlay: Overlay, live: LivePaint, region: int) -> Overlay:
    """``overlay`` with the field being painted sampled from the live map (every frame).

    Parameters
    ----------
    overlay : Overlay
        Of the design now (:func:`overlay_samples`).
    live : LivePaint
    region : int
        The selected region (the overlay's mask is that region's).

    Returns
    -------
    Overlay
        The rotation (comb) or the mask (mask brush, same region) replaced by bilinear samples
        of the map as stamped so far; ``overlay`` itself for a scale stroke.
    """
    from designer.fields import sample_bilinear

    role = live.role
    if role == "frequency_scale" or (role == "mask" and region != live.region):
        return overlay
    stroke = live.stroke
    flat = overlay.points.reshape(-1, 2)
    shape = overlay.points.shape[:2]
    if role == "rotation":
        c = sample_bilinear(stroke.values[..., 0], stroke.window, "clamp", flat)
        s = sample_bilinear(stroke.values[..., 1], stroke.window, "clamp", flat)
        angles = (0.5 * np.arctan2(s, c)).reshape(shape)
        return Overlay(overlay.points, angles, overlay.mask)
    mask = np.clip(sample_bilinear(stroke.values, stroke.window, "clamp", flat), 0.0, 1.0)
    return Overlay(overlay.points, overlay.angles, mask.reshape(shape))


def write_map(
    path: str | os.PathLike[str], values: NDArray[np.float32], durable: bool = True
) -> None:
    """Write one map as a one-channel float32 EXR.

    Parameters
    ----------
    path : str or path-like
        ``.exr``; its folder is made if missing.
    values : ndarray of float32, shape (H, W)
    durable : bool
        True (Save): atomically (a staged file synced and renamed over the target; the old
        file, if any, is unchanged on failure), zip-compressed. False (a session's scratch
        map, a new path never rewritten, read only once its spec exists): written in place,
        uncompressed and not synced, which is several times cheaper while a stroke is live.

    Raises
    ------
    OSError
        When the file cannot be written.
    """
    from designer.atomic import commit, staged

    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    if not durable:
        _write_exr(os.fspath(target), target, values, "none")
        return
    with staged(target) as temp:
        _write_exr(temp, target, values, "zip")
        commit(temp, target)


def _write_exr(file: str, target: Path, values: NDArray[np.float32], compression: str) -> None:
    import OpenImageIO as oiio

    pixels = np.ascontiguousarray(values, dtype=np.float32)[:, :, None]
    height, width = pixels.shape[:2]
    output = oiio.ImageOutput.create(file)
    if output is None:
        raise OSError(f"cannot write {target}: {oiio.geterror() or 'no EXR writer'}")
    image_spec = oiio.ImageSpec(width, height, 1, oiio.FLOAT)
    image_spec.channelnames = ("Y",)
    image_spec.attribute("compression", compression)
    ok = output.open(file, image_spec) and output.write_image(pixels)
    message = output.geterror()
    output.close()
    if not ok:
        raise OSError(f"cannot write {target}: {message or 'write failed'}")


def save_painted_maps(
    spec: NoiseSpec, spec_path: str | os.PathLike[str], scratch: MapScratch
) -> NoiseSpec:
    """Write the painted maps the spec uses beside ``spec_path``; the spec that reads them.

    Maps saved with the spec before (in ``<old stem>_maps/`` beside its file) are copied to
    ``<stem>_maps/`` when the spec goes elsewhere (Save As), so the copy owns its maps. Each
    field reading a scratch map is written to ``<stem>_maps/<name>.exr`` (``rotation``,
    ``frequency_scale``, ``mask<j>``; float32 EXR, atomically) and referenced by that relative
    path; the spec's other relative maps are rewritten for the new folder
    (:func:`designer.spec.relocate_maps`). Save it with :func:`designer.spec.save_spec`.

    Parameters
    ----------
    spec : NoiseSpec
    spec_path : str or path-like
        The spec file about to be written.
    scratch : MapScratch

    Returns
    -------
    NoiseSpec
        Located at ``spec_path``; ``spec`` itself when it reads no scratch map.

    Raises
    ------
    OSError
        When a map cannot be written, or a map to copy is missing (naming it and its field).
    """
    target = os.path.abspath(spec_path)
    stem = Path(target).stem
    spec = _copy_own_maps(spec, target)
    painted: list[tuple[str, int, str]] = []
    if spec.variation is not None:
        for role in ("rotation", "frequency_scale"):
            found = getattr(spec.variation, role)
            if found is not None and found.image is not None and scratch.owns(found.image):
                painted.append((role, -1, found.image))
    for index, region in enumerate(spec.regions):
        mask = region.mask
        if mask is not None and mask.image is not None and scratch.owns(mask.image):
            painted.append(("mask", index, mask.image))
    if not painted:
        return spec
    out = relocate_maps(spec, target).located(target)
    for role, index, image in painted:
        name = role if role != "mask" else f"mask{index}"
        relative = f"{stem}_maps/{name}.exr"
        write_map(Path(target).parent / relative, field_values(role, scratch.maps[image]))
        old = getattr(out.variation, role) if role != "mask" else out.regions[index].mask
        assert old is not None
        data = old.model_dump(mode="json")
        data["image"] = relative
        if role == "mask":
            out = set_region_mask(out, index, data)
        else:
            out = set_variation_field(out, role, data)
    return out.located(target)


@dataclass
class Painting:
    """The Variation panel's brush and what it is painting (part of the session, not the spec).

    Attributes
    ----------
    tool : {"comb", "mask", "scale"} or None
        The brush a left drag on the preview paints with; None: the drag pans.
    radius, hardness, strength, erase, factor
        The brush's settings (:class:`~designer.gui.brushes.Brush`).
    stroke : list of (float, float)
        The stroke being dragged, noise units (drawn over the preview).
    live : LivePaint or None
        The stroke being painted, while the button is down.
    throttle : Throttle
        Paces the live specs of a stroke (:data:`LIVE_INTERVAL`).
    scratch : MapScratch
        The maps painted so far.
    overlay : bool
        Draw the fields over the preview (arrows for rotation, a tint for the mask).
    hover : (float, float) or None
        The cursor over the preview this frame, noise units (None elsewhere): the spectrum
        canvas and the FFT panel show the local design there (:func:`local_probe`).
    measured_at : tuple or None
        The probe the FFT panel's measurement was last asked for (point and window).
    """

    tool: str | None = None
    radius: float = 0.1
    hardness: float = 0.5
    strength: float = 1.0
    erase: bool = False
    factor: float = 2.0
    stroke: list[tuple[float, float]] = field(default_factory=list)
    live: LivePaint | None = None
    throttle: Throttle = field(default_factory=lambda: Throttle(LIVE_INTERVAL))
    scratch: MapScratch = field(default_factory=MapScratch)
    overlay: bool = True
    hover: tuple[float, float] | None = None
    measured_at: tuple[Any, ...] | None = None

    def brush(self) -> Brush:
        """The current brush.

        Returns
        -------
        Brush

        Raises
        ------
        ValueError
            When no tool is chosen or a setting is out of range.
        """
        if self.tool is None:
            raise ValueError("no brush chosen")
        return Brush(self.tool, self.radius, self.hardness, self.strength, self.erase, self.factor)

    @property
    def is_painting(self) -> bool:
        """Whether a stroke is being dragged (the preview treats it as a drag: drafts)."""
        return self.live is not None


@dataclass(frozen=True)
class Overlay:
    """What the preview overlay draws: the fields sampled on a grid over the shown window.

    Attributes
    ----------
    points : ndarray of float64, shape (N, N, 2)
        Grid cell centres, noise units, row 0 at the top.
    angles : ndarray of float64, shape (N, N), or None
        The rotation field there, radians (None without one).
    mask : ndarray of float64, shape (N, N), or None
        The selected region's mask there (None without one).
    """

    points: NDArray[np.float64]
    angles: NDArray[np.float64] | None
    mask: NDArray[np.float64] | None


def overlay_samples(
    spec: NoiseSpec, window: tuple[float, float, float, float], region: int, count: int
) -> Overlay:
    """The rotation field and the selected region's mask on a ``count`` x ``count`` grid.

    Parameters
    ----------
    spec : NoiseSpec
    window : (x0, y0, x1, y1)
        The window shown, noise units.
    region : int
        The selected region.
    count : int
        Grid cells per side.

    Returns
    -------
    Overlay

    Raises
    ------
    SpecError
        When a field's map cannot be read.
    """
    key = (spec, spec.source, tuple(window), region, count)
    cached = _OVERLAYS.get(key)
    if cached is None:
        cached = _overlay_samples(spec, window, region, count)
        _remember(_OVERLAYS, key, cached)
    return cached


_CACHE_SIZE = 4
_OVERLAYS: dict[tuple[Any, ...], Overlay] = {}
_FROZEN: dict[tuple[Any, ...], NoiseSpec | None] = {}


def _remember(cache: dict[tuple[Any, ...], Any], key: tuple[Any, ...], value: Any) -> None:
    """Keep the newest few (the overlay and the probe are asked every frame for the design
    shown: sampling a map's field, e.g. a rotation's doubled angles, is milliseconds)."""
    cache[key] = value
    while len(cache) > _CACHE_SIZE:
        del cache[next(iter(cache))]


def _overlay_samples(
    spec: NoiseSpec, window: tuple[float, float, float, float], region: int, count: int
) -> Overlay:
    from designer.fields import field_sampler

    points = pixel_centres(window, (count, count))
    flat = points.reshape(-1, 2)
    angles = mask = None
    rotation = spec.variation.rotation if spec.variation is not None else None
    if rotation is not None:
        sampler = field_sampler(spec, rotation, "variation.rotation", "rotation")
        angles = sampler.sample(flat).reshape(count, count)
    if 0 <= region < len(spec.regions) and spec.regions[region].mask is not None:
        found = spec.regions[region].mask
        assert found is not None
        sampler = field_sampler(spec, found, f"regions[{region}].mask", "mask")
        mask = sampler.sample(flat).reshape(count, count)
    return Overlay(points, angles, mask)


LOCAL_WINDOW = 128
"""Side, in preview pixels, of the window around the cursor the FFT panel measures."""


@dataclass(frozen=True)
class LocalProbe:
    """The design frozen under the cursor, and the preview pixels around it.

    Attributes
    ----------
    spec : NoiseSpec
        :func:`designer.fields.local_design` at the cursor (no variation).
    point : (float, float)
        The cursor, noise units.
    rows, cols : (int, int)
        The window of the preview image to measure, ``[start, stop)`` (None-free; empty when
        the image is smaller than a Welch segment).
    """

    spec: NoiseSpec
    point: tuple[float, float]
    rows: tuple[int, int]
    cols: tuple[int, int]


def local_probe(
    spec: NoiseSpec,
    point: tuple[float, float] | None,
    image_shape: tuple[int, int] | None,
    window: tuple[float, float, float, float] | None,
    side: int = LOCAL_WINDOW,
) -> LocalProbe | None:
    """The local design at the cursor and the preview window around it.

    Parameters
    ----------
    spec : NoiseSpec
    point : (float, float) or None
        The cursor over the preview, noise units; None when it is elsewhere.
    image_shape : (int, int) or None
        ``(H, W)`` of the preview image (None: no image yet; the window is then empty).
    window : (x0, y0, x1, y1) or None
        The noise window the image shows.
    side : int
        Pixels per side of the measured window (clamped into the image).

    Returns
    -------
    LocalProbe or None
        None without variation, without a cursor point, where every mask is 0, or when a
        field's map cannot be read (the preview's error line says so).
    """
    from designer.fields import local_design
    from designer.spec import SpecError

    if point is None or not spec.has_variation:
        return None
    key = (spec, spec.source, float(point[0]), float(point[1]))
    if key in _FROZEN:
        frozen = _FROZEN[key]
    else:
        try:
            frozen = local_design(spec, point)
        except SpecError:
            return None
        _remember(_FROZEN, key, frozen)
    if frozen is None:
        return None
    rows = cols = (0, 0)
    if image_shape is not None and window is not None:
        height, width = image_shape
        x0, y0, x1, y1 = window
        col = (point[0] - x0) / (x1 - x0) * width
        row = (y1 - point[1]) / (y1 - y0) * height
        side_r, side_c = min(side, height), min(side, width)
        r0 = int(min(max(round(row - side_r / 2), 0), height - side_r))
        c0 = int(min(max(round(col - side_c / 2), 0), width - side_c))
        rows, cols = (r0, r0 + side_r), (c0, c0 + side_c)
    return LocalProbe(frozen, (float(point[0]), float(point[1])), rows, cols)


def _copy_own_maps(spec: NoiseSpec, target: str) -> NoiseSpec:
    """``spec`` with the maps of its own ``<stem>_maps/`` folder copied for ``target``."""
    if spec.source is None or not spec.uses_images:
        return spec
    source = Path(os.path.abspath(spec.source))
    own = source.parent / f"{source.stem}_maps"
    new_folder = Path(target).parent / f"{Path(target).stem}_maps"
    if own == new_folder:
        return spec
    from designer.atomic import commit, staged

    moved = relocate_maps(spec, target).located(target)
    out = moved
    for where, found in spec.fields:
        image = found.image
        if image is None or Path(image).is_absolute():
            continue
        resolved = Path(os.path.abspath(source.parent / image))
        if resolved.parent != own:
            continue
        if not resolved.is_file():
            raise OSError(f"{where}.image: cannot copy {resolved}: no such file")
        destination = new_folder / resolved.name
        new_folder.mkdir(parents=True, exist_ok=True)
        with staged(destination) as temp:
            shutil.copyfile(resolved, temp)
            commit(temp, destination)
        data = found.model_dump(mode="json")
        data["image"] = f"{new_folder.name}/{resolved.name}"
        if where.startswith("variation."):
            out = set_variation_field(out, where.removeprefix("variation."), data)
        else:  # regions[j].mask
            out = set_region_mask(out, int(where.split("[")[1].split("]")[0]), data)
    return out.located(target)
