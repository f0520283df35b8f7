"""The Variation panel's logic: procedural fields and painted maps on a spec (no window, no GL).

Every function takes a spec and returns a new, validated spec (or raises
:class:`~designer.spec.SpecError`), so a refused edit leaves the design as it was.

Painted maps (:mod:`designer.gui.brushes`) live in memory as numpy arrays (the
:class:`PaintedMaps` of the session); :func:`write_maps` writes them as one-channel float32 EXR
files in a folder ``<spec stem>_maps/`` beside the spec (atomically, :mod:`designer.atomic`)
and :func:`with_painted_maps` makes the spec reference them by relative path, with the map's
window the spec's ``view.window``. Float EXR keeps the values exact (degrees in [0, 180) for
a comb map, [0, 1] for a mask, > 0 for a scale), so no ``range`` is needed.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from designer.gui.brushes import comb_degrees, empty_map
from designer.spec import NoiseSpec, relocate_maps, replace, spec_to_dict

__all__ = [
    "FIELD_CHOICES",
    "PaintedMaps",
    "map_file_names",
    "procedural_field",
    "set_region_mask",
    "set_variation_field",
    "with_painted_maps",
    "write_map",
    "write_maps",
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


@dataclass
class PaintedMaps:
    """The maps painted in this session, in memory until Save writes them.

    Attributes
    ----------
    shape : (int, int)
        ``(H, W)`` of every map.
    rotation : ndarray or None
        Comb map, doubled-angle vectors, shape (H, W, 2).
    frequency_scale : ndarray or None
        Shape (H, W).
    masks : dict of int to ndarray
        Region index to its mask, shape (H, W).
    """

    shape: tuple[int, int] = (256, 256)
    rotation: NDArray[np.float64] | None = None
    frequency_scale: NDArray[np.float64] | None = None
    masks: dict[int, NDArray[np.float64]] = field(default_factory=dict)

    def get(self, kind: str, region: int) -> NDArray[np.float64]:
        """The map a brush paints on, started from the identity when there is none yet.

        Parameters
        ----------
        kind : {"comb", "mask", "scale"}
        region : int
            The selected region (mask only).

        Returns
        -------
        ndarray of float64
        """
        if kind == "comb":
            return self.rotation if self.rotation is not None else empty_map(kind, self.shape)
        if kind == "scale":
            found = self.frequency_scale
            return found if found is not None else empty_map(kind, self.shape)
        found = self.masks.get(region)
        return found if found is not None else empty_map(kind, self.shape)

    def with_map(self, kind: str, region: int, values: NDArray[np.float64]) -> PaintedMaps:
        """A copy holding ``values`` as the map of a brush.

        Parameters
        ----------
        kind : {"comb", "mask", "scale"}
        region : int
        values : ndarray of float64

        Returns
        -------
        PaintedMaps
        """
        masks = dict(self.masks)
        rotation, scale = self.rotation, self.frequency_scale
        if kind == "comb":
            rotation = values
        elif kind == "scale":
            scale = values
        else:
            masks[region] = values
        return PaintedMaps(self.shape, rotation, scale, masks)

    def images(self) -> dict[str, NDArray[np.float32]]:
        """Each painted map as the values its image field reads, by file stem.

        Returns
        -------
        dict of str to ndarray of float32, shape (H, W)
            ``rotation`` (degrees), ``frequency_scale``, ``mask<j>`` (region j, 0-based).
        """
        found: dict[str, NDArray[np.float32]] = {}
        if self.rotation is not None:
            found["rotation"] = comb_degrees(self.rotation).astype(np.float32)
        if self.frequency_scale is not None:
            found["frequency_scale"] = self.frequency_scale.astype(np.float32)
        for index, mask in sorted(self.masks.items()):
            found[f"mask{index}"] = mask.astype(np.float32)
        return found


def map_file_names(spec_path: str | os.PathLike[str], maps: PaintedMaps) -> dict[str, str]:
    """Where each painted map goes, relative to the spec: ``<stem>_maps/<name>.exr``.

    Parameters
    ----------
    spec_path : str or path-like
        The spec file being saved.
    maps : PaintedMaps

    Returns
    -------
    dict of str to str
        Map stem (as in :meth:`PaintedMaps.images`) to its relative POSIX path.
    """
    stem = Path(spec_path).stem
    return {name: f"{stem}_maps/{name}.exr" for name in maps.images()}


def with_painted_maps(spec: NoiseSpec, maps: PaintedMaps, names: Mapping[str, str]) -> NoiseSpec:
    """The spec with its fields reading the painted maps' files.

    Parameters
    ----------
    spec : NoiseSpec
    maps : PaintedMaps
    names : mapping of str to str
        From :func:`map_file_names`.

    Returns
    -------
    NoiseSpec
        Each painted map replaces its field by ``{"image": path, "window": view.window}``.
    """
    window = list(spec.view.window)
    out = spec
    for name in maps.images():
        image = {"image": names[name], "window": window}
        if name in ("rotation", "frequency_scale"):
            out = set_variation_field(out, name, image)
        else:
            out = set_region_mask(out, int(name.removeprefix("mask")), image)
    return out


def write_map(path: str | os.PathLike[str], values: NDArray[np.float32]) -> None:
    """Write one map as a one-channel float32 EXR, atomically.

    Parameters
    ----------
    path : str or path-like
        ``.exr``; its folder is made if missing.
    values : ndarray of float32, shape (H, W)

    Raises
    ------
    OSError
        When the file cannot be written (the old file, if any, is unchanged).
    """
    import OpenImageIO as oiio

    from designer.atomic import commit, staged

    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    pixels = np.ascontiguousarray(values, dtype=np.float32)[:, :, None]
    height, width = pixels.shape[:2]
    with staged(target) as temp:
        output = oiio.ImageOutput.create(temp)
        if output is None:
            raise OSError(f"cannot write {target}: {oiio.geterror() or 'no EXR writer'}")
        image_spec = oiio.ImageSpec(width, height, 1, oiio.FLOAT)
        image_spec.channelnames = ("Y",)
        ok = output.open(temp, image_spec) and output.write_image(pixels)
        message = output.geterror()
        output.close()
        if not ok:
            raise OSError(f"cannot write {target}: {message or 'write failed'}")
        commit(temp, target)


def write_maps(spec: NoiseSpec, spec_path: str | os.PathLike[str], maps: PaintedMaps) -> NoiseSpec:
    """Write the painted maps beside ``spec_path``; the spec that references them.

    Parameters
    ----------
    spec : NoiseSpec
    spec_path : str or path-like
        The spec file about to be written.
    maps : PaintedMaps

    Returns
    -------
    NoiseSpec
        :func:`with_painted_maps` of the written files, located at ``spec_path`` (its other
        relative maps rewritten for that folder); ``spec`` itself without painted maps.

    Raises
    ------
    OSError
        When a map cannot be written.
    """
    images = maps.images()
    if not images:
        return spec
    names = map_file_names(spec_path, maps)
    folder = Path(spec_path).parent
    for name, values in images.items():
        write_map(folder / names[name], values)
    moved = relocate_maps(spec, spec_path).located(os.path.abspath(spec_path))
    return with_painted_maps(moved, maps, names).located(os.path.abspath(spec_path))
