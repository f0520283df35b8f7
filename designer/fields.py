"""Fields over the plane, ready to sample: variation and masks read at impulse positions.

The spec describes its fields (:mod:`designer.spec.fields`); this module turns them into
:class:`FieldSampler` objects (image maps read with OpenImageIO, at render time, relative to the
spec file), samples them at points (pure numpy; ``shaders/lib/fields.glsl`` does the same
arithmetic), builds the per-spec :class:`VariationTables` the impulse generators use, and
gives the *frozen design* at a point, :func:`local_design` (contract, "Variation across the
plane").

Conventions (``docs/variation.md``):

- rotation fields are sampled as the doubled-angle unit vector ``(cos 2 phi, sin 2 phi)``: an
  image bilinearly between its pixels' vectors (then ``phi = atan2(s, c) / 2``); a linear or
  radial ramp turns along the shorter way of the doubled angle (``v1 - v0`` wrapped to
  ``[-90, 90)`` degrees), uniformly in angle; a vortex is the polar angle itself.
- other fields interpolate their values linearly (images bilinearly between pixel centres).
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .spec import SpecError, SpecProblem, replace
from .spec.fields import FIELD_ROLES, FieldSpec, is_identity

if TYPE_CHECKING:
    from .spec import NoiseSpec

__all__ = [
    "FieldSampler",
    "VariationTables",
    "band_oscillation",
    "check_maps",
    "field_image_path",
    "field_sampler",
    "local_design",
    "non_constant_field",
    "read_field_image",
    "sample_bilinear",
    "variation_tables",
]

Window = tuple[float, float, float, float]


def sample_bilinear(
    pixels: NDArray[np.floating], window: Window, wrap: str, points: ArrayLike
) -> NDArray[np.float64]:
    """Bilinear samples of an image laid over a window of the plane.

    Pixel (row r, column c) of a W x H image sits at ``x = x0 + (c + 0.5) (x1 - x0) / W``,
    ``y = y1 - (r + 0.5) (y1 - y0) / H`` (contract, "Images": row 0 at the top, y up); between
    pixel centres the value is bilinear. Beyond the outer centres ``"clamp"`` holds the edge
    pixels' values and ``"repeat"`` tiles the image with period ``(x1 - x0, y1 - y0)``.

    Parameters
    ----------
    pixels : ndarray, shape (H, W) or (H, W, C)
        The image.
    window : (x0, y0, x1, y1)
        Where it lies, noise units.
    wrap : {"clamp", "repeat"}
    points : array_like of float, shape (N, 2)
        Noise-unit positions.

    Returns
    -------
    values : ndarray of float64, shape (N,) or (N, C)
    """
    image = np.asarray(pixels, dtype=np.float64)
    flat = image.ndim == 2
    if flat:
        image = image[:, :, None]
    height, width = image.shape[:2]
    xy = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    x0, y0, x1, y1 = window
    u = (xy[:, 0] - x0) / (x1 - x0) * width - 0.5
    v = (y1 - xy[:, 1]) / (y1 - y0) * height - 0.5
    column, row = np.floor(u), np.floor(v)
    fu, fv = (u - column)[:, None], (v - row)[:, None]
    c0, r0 = column.astype(np.int64), row.astype(np.int64)
    if wrap == "repeat":
        c0, r0 = c0 % width, r0 % height
        c1, r1 = (c0 + 1) % width, (r0 + 1) % height
    else:
        c1, r1 = np.clip(c0 + 1, 0, width - 1), np.clip(r0 + 1, 0, height - 1)
        c0, r0 = np.clip(c0, 0, width - 1), np.clip(r0, 0, height - 1)
    top = image[r0, c0] * (1.0 - fu) + image[r0, c1] * fu
    bottom = image[r1, c0] * (1.0 - fu) + image[r1, c1] * fu
    values = top * (1.0 - fv) + bottom * fv
    return values[:, 0] if flat else values


def field_image_path(spec: NoiseSpec, field: FieldSpec) -> Path:
    """Where an image field's map is: its path relative to the spec file's folder.

    Parameters
    ----------
    spec : NoiseSpec
        Its :attr:`~designer.spec.NoiseSpec.source` (the file it was read from) anchors
        relative paths; a spec not read from a file resolves them against the working
        directory.
    field : FieldSpec
        An image field.

    Returns
    -------
    pathlib.Path
    """
    assert field.image is not None
    path = Path(field.image)
    if path.is_absolute() or spec.source is None:
        return path
    return Path(spec.source).parent / path


def _field_error(spec: NoiseSpec, path: str, value: object, message: str) -> SpecError:
    return SpecError(spec.source or "<spec>", [SpecProblem(path, value, message)])


@functools.lru_cache(maxsize=32)
def _cached_image(
    path: str, stamp: tuple[int, int], channel: int, lo: float, hi: float
) -> tuple[NDArray[np.float32], str]:
    """(values of one channel, shape (H, W), read-only; an error message or '')."""
    from .imageio import read_image  # OpenImageIO only where a map is read

    pixels, metadata = read_image(path)
    if channel >= pixels.shape[2]:
        count = pixels.shape[2]
        message = (
            f"{path} has {count} channel{'s' if count != 1 else ''}; channel {channel} is "
            f"out of range; allowed: 0 to {count - 1}"
        )
        return np.zeros((1, 1), np.float32), message
    values = pixels[:, :, channel]
    if "float" not in str(metadata.get("format", "")) and "half" not in str(
        metadata.get("format", "")
    ):
        values = (np.float32(lo) + values * np.float32(hi - lo)).astype(np.float32)
    values = np.ascontiguousarray(values, dtype=np.float32)
    values.setflags(write=False)
    return values, ""


def read_field_image(
    spec: NoiseSpec, field: FieldSpec, path: str, role: str
) -> NDArray[np.float32]:
    """The values of an image field, checked for its role.

    Integer images (8/16-bit) map [0, 1] to the field's ``range``; float images are taken as
    they are. Read through OpenImageIO and cached by file, modification time and size.

    Parameters
    ----------
    spec : NoiseSpec
        The spec (its source file anchors the relative path and names errors).
    field : FieldSpec
        An image field.
    path : str
        The field's path in the spec, for errors (``variation.rotation``).
    role : {"rotation", "frequency_scale", "mask"}
        What the values must satisfy (:data:`designer.spec.fields.FIELD_ROLES`).

    Returns
    -------
    values : ndarray of float32, shape (H, W)
        Read-only.

    Raises
    ------
    SpecError
        One line naming the field and the map: a missing or unreadable file, a channel the
        image does not have, NaN or infinity, or values outside the role's range.
    """
    file = field_image_path(spec, field)
    where = f"{path}.image"
    try:
        status = os.stat(file)
    except OSError as error:
        reason = (
            "no such file"
            if isinstance(error, FileNotFoundError)
            else (error.strerror or str(error))
        )
        raise _field_error(spec, where, field.image, f"cannot read {file}: {reason}") from None
    lo, hi = field.image_range
    try:
        values, problem = _cached_image(
            os.fspath(file), (status.st_mtime_ns, status.st_size), field.image_channel, lo, hi
        )
    except OSError as error:  # designer.imageio.ImageIOError: names the file already
        raise _field_error(spec, where, field.image, " ".join(str(error).split())) from None
    if problem:
        raise _field_error(spec, f"{path}.channel", field.image_channel, problem)
    if not np.all(np.isfinite(values)):
        raise _field_error(spec, where, field.image, f"{file} holds NaN or infinite values")
    allowed = FIELD_ROLES[role]
    low, high = float(values.min()), float(values.max())
    for extreme in (low, high):
        if extreme not in allowed:
            raise _field_error(
                spec,
                where,
                field.image,
                f"{file} holds {extreme:g}, out of range for {role}; allowed: {allowed}",
            )
    return values


@dataclass(frozen=True)
class FieldSampler:
    """One field of a spec, ready to sample (images read).

    Attributes
    ----------
    kind : str
        ``"constant"``, ``"linear"``, ``"radial"``, ``"vortex"`` or ``"image"``.
    rotation : bool
        A rotation field: samples are radians, interpolated as doubled angles.
    values : (float, float)
        ``(v0, v1)`` of a ramp, the constant twice for a constant (degrees for rotation; for a
        rotation ramp ``v1`` is ``v0`` plus the shorter doubled-angle turn).
    start : (float, float)
        Linear: ``from``; radial and vortex: the centre.
    direction : (float, float)
        Linear: ``(to - from) / |to - from|^2``; radial: ``(1 / R, 0)``.
    pixels : ndarray of float32, shape (H, W) or (H, W, 2), or None
        Image fields: the values, or for rotation ``(cos 2 phi, sin 2 phi)``.
    window : (float, float, float, float)
        Image fields: where the image lies.
    wrap : str
        Image fields: ``"clamp"`` or ``"repeat"``.
    """

    kind: str
    rotation: bool
    values: tuple[float, float]
    start: tuple[float, float] = (0.0, 0.0)
    direction: tuple[float, float] = (0.0, 0.0)
    pixels: NDArray[np.float32] | None = None
    window: Window = (0.0, 0.0, 1.0, 1.0)
    wrap: str = "clamp"

    def sample(self, points: ArrayLike) -> NDArray[np.float64]:
        """The field at points.

        Parameters
        ----------
        points : array_like of float, shape (N, 2)
            Noise units.

        Returns
        -------
        values : ndarray of float64, shape (N,)
            Radians for a rotation field, else the field's values.
        """
        xy = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        v0, v1 = self.values
        if self.kind == "constant":
            value = math.radians(v0) if self.rotation else v0
            return np.full(len(xy), value)
        if self.kind == "vortex":
            return np.arctan2(xy[:, 1] - self.start[1], xy[:, 0] - self.start[0])
        if self.kind == "image":
            assert self.pixels is not None
            sampled = sample_bilinear(self.pixels, self.window, self.wrap, xy)
            if self.rotation:
                return 0.5 * np.arctan2(sampled[:, 1], sampled[:, 0])
            return np.asarray(sampled, dtype=np.float64)
        dx, dy = xy[:, 0] - self.start[0], xy[:, 1] - self.start[1]
        if self.kind == "linear":
            t = dx * self.direction[0] + dy * self.direction[1]
        else:
            t = np.sqrt(dx * dx + dy * dy) * self.direction[0]
        ramp = v0 + np.clip(t, 0.0, 1.0) * (v1 - v0)
        return np.asarray(np.radians(ramp) if self.rotation else ramp, dtype=np.float64)

    @property
    def is_constant(self) -> bool:
        """True for a constant field."""
        return self.kind == "constant"


def _shorter_turn(v0: float, v1: float) -> float:
    """``v1`` moved by multiples of 180 degrees to within ``[-90, 90)`` of ``v0``."""
    return v0 + ((v1 - v0 + 90.0) % 180.0 - 90.0)


def field_sampler(spec: NoiseSpec, field: FieldSpec, path: str, role: str) -> FieldSampler:
    """A spec's field ready to sample (an image field's map read and checked).

    Parameters
    ----------
    spec : NoiseSpec
    field : FieldSpec
    path : str
        The field's path in the spec (``regions[1].mask``), for errors.
    role : {"rotation", "frequency_scale", "mask"}

    Returns
    -------
    FieldSampler

    Raises
    ------
    SpecError
        An image map that cannot be used (:func:`read_field_image`).
    """
    rotation = role == "rotation"
    if field.constant is not None:
        return FieldSampler("constant", rotation, (field.constant, field.constant))
    if field.linear is not None:
        (x0, y0), (x1, y1) = field.linear.start, field.linear.end
        length2 = (x1 - x0) ** 2 + (y1 - y0) ** 2
        v0, v1 = field.linear.values
        if rotation:
            v1 = _shorter_turn(v0, v1)
        return FieldSampler(
            "linear", rotation, (v0, v1), (x0, y0), ((x1 - x0) / length2, (y1 - y0) / length2)
        )
    if field.radial is not None:
        v0, v1 = field.radial.values
        if rotation:
            v1 = _shorter_turn(v0, v1)
        return FieldSampler(
            "radial", rotation, (v0, v1), field.radial.center, (1.0 / field.radial.radius, 0.0)
        )
    if field.vortex is not None:
        return FieldSampler("vortex", True, (0.0, 0.0), field.vortex.center)
    values = read_field_image(spec, field, path, role)
    if rotation:
        doubled = np.radians(2.0 * values.astype(np.float64))
        pixels = np.stack([np.cos(doubled), np.sin(doubled)], axis=-1).astype(np.float32)
    else:
        pixels = values
    window = field.window if field.window is not None else spec.view.window
    return FieldSampler(
        "image", rotation, (0.0, 0.0), pixels=pixels, window=window, wrap=field.image_wrap
    )


@dataclass(frozen=True)
class VariationTables:
    """What the impulse generators need to vary a design (absent when nothing varies).

    Attributes
    ----------
    rotation : FieldSampler or None
        Added to each impulse's orientation (radians).
    frequency_scale : FieldSampler or None
        Multiplies each impulse's frequency.
    masks : tuple of (FieldSampler or None), or None
        One per region (None: ``m = 1``); None when no region has a mask.
    weights : ndarray of float64, shape (R,)
        The regions' weights ``w_j``.
    energy_rate : float
        ``c = 2 pi^2 / q`` with ``q`` the envelope rate: ``exp(-2 pi F^2 / a^2) = exp(-c Fc^2)``
        for ``Fc`` in cycles per cell.
    sigma_ratio : float
        ``sigma / sqrt(lambda (1 - t^2) / (12 a^2))``: an impulse's amplitude factor is
        ``sigma_ratio / sqrt(sum_j p_j (1 + X_j(s)))`` (``X_j`` from :func:`band_oscillation`),
        so that the common division by the design's ``sigma`` leaves it divided by
        ``sigma(x_i)``, the frozen design's sigma in closed form (the untruncated kernel
        energy times ``1 - t^2``: exact at F = 0 and far above ``a``, within 0.25 % between).
    constant_gain : float or None
        That factor when neither a frequency scale nor a mask is given (a rotation alone does
        not change sigma), computed once; None otherwise.
    """

    rotation: FieldSampler | None
    frequency_scale: FieldSampler | None
    masks: tuple[FieldSampler | None, ...] | None
    weights: NDArray[np.float64]
    energy_rate: float
    sigma_ratio: float
    constant_gain: float | None = None

    @property
    def gain_varies(self) -> bool:
        """True when the amplitude factor depends on the position (a scale or a mask)."""
        return self.constant_gain is None


def variation_tables(spec: NoiseSpec, sigma: float, envelope_rate: float) -> VariationTables | None:
    """The variation of a spec whose fields are not all constant, else None.

    Parameters
    ----------
    spec : NoiseSpec
    sigma : float
        The design's analytic sigma (what every output is divided by).
    envelope_rate : float
        ``q``, per squared cell (:class:`designer.params.NoiseParams`).

    Returns
    -------
    VariationTables or None
        None when the spec has no field, or only constant ones (then :func:`local_design` is
        the whole design).

    Raises
    ------
    SpecError
        An image map that cannot be used.
    """
    if not spec.has_variation:
        return None
    if all(field.constant is not None for _, field in spec.fields):
        factors = [1.0 if r.mask is None else r.mask.constant or 0.0 for r in spec.regions]
        if any(r.weight * m > 0 for r, m in zip(spec.regions, factors, strict=True)):
            return None  # the design is local_design(spec, anywhere)
    variation = spec.variation
    rotation = scale = None
    if variation is not None and not is_identity(variation.rotation, 0.0):
        assert variation.rotation is not None
        rotation = field_sampler(spec, variation.rotation, "variation.rotation", "rotation")
    if variation is not None and not is_identity(variation.frequency_scale, 1.0):
        assert variation.frequency_scale is not None
        scale = field_sampler(
            spec, variation.frequency_scale, "variation.frequency_scale", "frequency_scale"
        )
    masks: tuple[FieldSampler | None, ...] | None = None
    if any(region.mask is not None for region in spec.regions):
        masks = tuple(
            None
            if region.mask is None
            else field_sampler(spec, region.mask, f"regions[{index}].mask", "mask")
            for index, region in enumerate(spec.regions)
        )
    kernel = spec.kernel
    radius = math.sqrt(-math.log(kernel.truncation) / math.pi) / kernel.bandwidth
    density = kernel.impulses_per_kernel / (math.pi * radius**2)
    base = density * (1.0 - kernel.truncation**2) / (12.0 * kernel.bandwidth**2)
    weights = np.array([region.weight for region in spec.regions], dtype=np.float64)
    energy_rate = 2.0 * math.pi**2 / envelope_rate
    sigma_ratio = sigma / math.sqrt(base)
    constant_gain = None
    if scale is None and masks is None:  # sigma(x_i) is the same everywhere
        cell = radius / 2.0  # designer.params.CELLS_PER_RADIUS
        f_min = np.array([region.frequency[0] for region in spec.regions]) * cell
        f_max = np.array([region.frequency[1] for region in spec.regions]) * cell
        oscillation = band_oscillation(f_min**2, f_max**2 - f_min**2, np.array(energy_rate))
        energy = float(np.sum(weights / weights.sum() * (1.0 + oscillation)))
        constant_gain = sigma_ratio / math.sqrt(energy)
    return VariationTables(
        rotation=rotation,
        frequency_scale=scale,
        masks=masks,
        weights=weights,
        energy_rate=energy_rate,
        sigma_ratio=sigma_ratio,
        constant_gain=constant_gain,
    )


def check_maps(spec: NoiseSpec) -> int:
    """Read and check every image map of a spec's fields (what a render would read).

    Parameters
    ----------
    spec : NoiseSpec
        Its maps resolve against :attr:`~designer.spec.NoiseSpec.source`.

    Returns
    -------
    int
        The number of maps read (0 for a spec without image fields).

    Raises
    ------
    SpecError
        The first map that cannot be used (:func:`read_field_image`), one line naming the
        field and the file.
    """
    roles = {"variation.rotation": "rotation", "variation.frequency_scale": "frequency_scale"}
    images = [(path, field) for path, field in spec.fields if field.image is not None]
    for path, field in images:
        read_field_image(spec, field, path, roles.get(path, "mask"))
    return len(images)


def non_constant_field(spec: NoiseSpec) -> tuple[str, FieldSpec] | None:
    """The first field of ``spec`` that is not a constant (path and field), else None.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    (str, FieldSpec) or None
        A spec whose fields are all constant renders as its frozen design on every backend.
    """
    fields = spec.fields if getattr(spec, "has_variation", False) else []
    for path, field in fields:
        if field.constant is None:
            return path, field
    return None


def band_oscillation(
    fc2_min: NDArray[np.float64], fc2_span: NDArray[np.float64], rate: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``X = E[exp(-c Fc^2)]`` for ``Fc^2 ~ U[fc2_min, fc2_min + fc2_span]``, closed form.

    Parameters
    ----------
    fc2_min, fc2_span : ndarray of float64
        Squared frequency band, cycles per cell squared (broadcast together).
    rate : ndarray of float64
        ``c s^2`` (the energy rate times the squared frequency scale), broadcast.

    Returns
    -------
    ndarray of float64
        ``exp(-c m) (1 - exp(-c d)) / (c d)``, and ``exp(-c m)`` where ``c d`` is tiny.
    """
    low = rate * fc2_min
    width = rate * fc2_span
    small = width < 1e-6
    safe = np.where(small, 1.0, width)
    spread = np.where(small, 1.0 - 0.5 * width, -np.expm1(-safe) / safe)
    return np.exp(-low) * spread


def local_design(spec: NoiseSpec, point: ArrayLike) -> NoiseSpec | None:
    """The design frozen at a point: the spec without variation, its fields read at ``point``.

    Its regions are turned by the rotation, their frequencies scaled, their weights multiplied
    by the masks. Where the fields are constant over the kernel disc around ``point``, the noise
    there has this design's unit variance and analytic spectrum (the local expected spectrum).

    Parameters
    ----------
    spec : NoiseSpec
    point : array_like of 2 float
        Noise units.

    Returns
    -------
    NoiseSpec or None
        ``spec`` itself when it has no variation; None where every weighted mask is 0 (no
        impulse is drawn there).

    Raises
    ------
    SpecError
        An image map that cannot be used.
    """
    if not spec.has_variation:
        return spec
    xy = np.asarray(point, dtype=np.float64).reshape(1, 2)
    variation = spec.variation
    turn = 0.0
    factor = 1.0
    if variation is not None and variation.rotation is not None:
        sampler = field_sampler(spec, variation.rotation, "variation.rotation", "rotation")
        if sampler.is_constant:
            turn = sampler.values[0]  # exactly as written
        else:
            turn = float(np.degrees(sampler.sample(xy)[0]))
    if variation is not None and variation.frequency_scale is not None:
        sampler = field_sampler(
            spec, variation.frequency_scale, "variation.frequency_scale", "frequency_scale"
        )
        factor = float(sampler.sample(xy)[0])
    regions = []
    for index, region in enumerate(spec.regions):
        weight = region.weight
        if region.mask is not None:
            mask = field_sampler(spec, region.mask, f"regions[{index}].mask", "mask")
            weight = weight * float(mask.sample(xy)[0])
        data = region.model_dump(mode="json")
        data.pop("mask", None)
        data["weight"] = weight
        if turn != 0.0:
            data["orientation"] = [region.orientation[0] + turn, region.orientation[1] + turn]
        if factor != 1.0:
            data["frequency"] = [region.frequency[0] * factor, region.frequency[1] * factor]
        regions.append(data)
    if not any(region["weight"] > 0 for region in regions):
        return None
    return replace(spec, variation=None, regions=regions)
