"""The spec models: :class:`NoiseSpec` and its sections, frozen pydantic models.

Each field's checks run as "before" validators on the raw values (so a message shows the value
as written: 40 stays 40, -1.0 stays -1.0) and raise one-line messages through
:mod:`designer.spec.errors`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    SerializerFunctionWrapHandler,
    ValidationError,
    model_serializer,
    model_validator,
)

from .errors import (
    UNSET,
    Invalid,
    Range,
    from_validation_error,
    integer_value,
    list_items,
    number_field,
    ordered_pair,
    real_value,
    short_repr,
    string_value,
    wrong_type,
)
from .fields import FieldSpec, MaskField, Variation

FORMAT = "gabor-noise-spec"
"""The required value of a spec's ``format`` field."""

CURRENT_VERSION = 4
"""The spec format version this module reads and writes."""

MAX_REGIONS = 16
"""Most frequency regions a spec may have."""

UINT32_MAX = 2**32 - 1
"""Largest ``seed``."""

NAMED_COLORMAPS: dict[str, tuple[tuple[float, str], ...]] = {
    "grey": ((0.0, "#000000"), (1.0, "#ffffff")),
    # viridis and magma: matplotlib's maps sampled at 9 evenly spaced positions.
    "viridis": (
        (0.0, "#440154"),
        (0.125, "#472d7b"),
        (0.25, "#3b528b"),
        (0.375, "#2c728e"),
        (0.5, "#21918c"),
        (0.625, "#28ae80"),
        (0.75, "#5ec962"),
        (0.875, "#addc30"),
        (1.0, "#fde725"),
    ),
    "magma": (
        (0.0, "#000004"),
        (0.125, "#1d1147"),
        (0.25, "#51127c"),
        (0.375, "#832681"),
        (0.5, "#b73779"),
        (0.625, "#e75263"),
        (0.75, "#fc8961"),
        (0.875, "#fec488"),
        (1.0, "#fcfdbf"),
    ),
    "wood": ((0.0, "#4a2512"), (0.35, "#6e3b1e"), (0.65, "#a0652f"), (1.0, "#d9a66b")),
    "marble": ((0.0, "#2e2b28"), (0.2, "#7d7870"), (0.45, "#cfcac0"), (1.0, "#f8f6f1")),
    "ocean": (
        (0.0, "#03045e"),
        (0.3, "#023e8a"),
        (0.6, "#0096c7"),
        (0.85, "#48cae4"),
        (1.0, "#caf0f8"),
    ),
    # terrain: matplotlib's piecewise-linear "terrain" map, water to snow.
    "terrain": (
        (0.0, "#333399"),
        (0.15, "#0099ff"),
        (0.25, "#00cc66"),
        (0.5, "#ffff99"),
        (0.75, "#805c54"),
        (1.0, "#ffffff"),
    ),
}
"""Colormaps usable as ``{"name": ...}``: name -> stops ``(position, "#rrggbb")``."""

_HEX_COLOUR = re.compile(r"^#(?:[0-9a-fA-F]{3}|[0-9a-fA-F]{6})$")
_HEX_PATTERN = _HEX_COLOUR.pattern


def _name(value: object) -> str:
    text = string_value(value)
    if not text.strip():
        raise Invalid(f"{short_repr(value)} is empty; expected a non-empty name")
    return text


def _seed(value: object) -> int:
    return integer_value(value, Range(0, UINT32_MAX))


def _version(value: object) -> int:
    n = integer_value(value)
    if n > CURRENT_VERSION:
        raise Invalid(f"{n} is newer than this tool supports ({CURRENT_VERSION})")
    if n != CURRENT_VERSION:
        raise Invalid(f"{n} is not supported; expected {CURRENT_VERSION}")
    return n


def _regions(value: object) -> object:
    if not isinstance(value, list | tuple):
        raise wrong_type(value, "a list of regions")
    if not 1 <= len(value) <= MAX_REGIONS:
        raise Invalid(f"{len(value)} regions; allowed: 1 to {MAX_REGIONS}")
    return value


def _some_weight(regions: tuple[Region, ...]) -> tuple[Region, ...]:
    if not any(region.weight > 0 for region in regions):
        raise Invalid(
            "all weights are 0; at least one region needs weight > 0",
            [region.weight for region in regions],
        )
    return regions


_UNIT = Range(0.0, 1.0)


def _stop(value: object) -> tuple[float, str]:
    raw = list_items(value, ("position", "colour"))
    position = real_value(raw[0], "position", _UNIT)
    colour = raw[1]
    if not isinstance(colour, str) or not _HEX_COLOUR.fullmatch(colour):
        raise Invalid(
            f"colour {short_repr(colour)} is not a hex colour; expected '#rgb' or '#rrggbb'", colour
        )
    return position, colour


def _stops(value: object) -> object:
    if not isinstance(value, list | tuple):
        raise wrong_type(value, "a list of [position, colour] stops")
    if len(value) < 2:
        raise Invalid(f"{len(value)} stop{'s' if len(value) != 1 else ''}; allowed: at least 2")
    # Order is checked here, on the raw values, once every stop is well formed (a malformed
    # stop is reported by _stop, with its index).
    positions: list[float] = []
    for item in value:
        try:
            positions.append(_stop(item)[0])
        except Invalid:
            return value
    for index in range(1, len(positions)):
        if positions[index] < positions[index - 1]:
            raise Invalid(
                f"position {short_repr(value[index][0])} < previous position "
                f"{short_repr(value[index - 1][0])}; positions must be non-decreasing",
                value[index],
                at=(index,),
            )
    return value


def _colormap_name(value: object) -> str:
    name = string_value(value)
    if name not in NAMED_COLORMAPS:
        raise Invalid(
            f"{short_repr(value)} is not a known colormap; allowed: {', '.join(NAMED_COLORMAPS)}"
        )
    return name


def _window(value: object) -> tuple[float, float, float, float]:
    names = ("x0", "y0", "x1", "y1")
    raw = list_items(value, names)
    x0, y0, x1, y1 = (real_value(v, name) for v, name in zip(raw, names, strict=True))
    if x0 >= x1:
        raise Invalid(f"x0 {short_repr(raw[0])} >= x1 {short_repr(raw[2])}; need x0 < x1")
    if y0 >= y1:
        raise Invalid(f"y0 {short_repr(raw[1])} >= y1 {short_repr(raw[3])}; need y0 < y1")
    return x0, y0, x1, y1


def _hex_to_rgb(colour: str) -> tuple[float, float, float]:
    digits = colour[1:]
    if len(digits) == 3:
        digits = "".join(c * 2 for c in digits)
    r, g, b = (int(digits[i : i + 2], 16) / 255.0 for i in (0, 2, 4))
    return r, g, b


# --------------------------------------------------------------------------------------------
# Models


def _describe_model(schema: dict[str, Any], cls: type) -> None:
    """JSON Schema description of a model: the first paragraph of its docstring."""
    doc = schema.get("description", "")
    schema["description"] = " ".join(doc.split("\n\n")[0].split())


_CONFIG = ConfigDict(
    extra="forbid",
    frozen=True,
    allow_inf_nan=False,
    json_schema_extra=_describe_model,
)

_Degrees = Annotated[float, Field(allow_inf_nan=False)]
_Frequency = Annotated[float, Field(ge=0)]
_Elevation = Annotated[float, Field(ge=-90, le=90)]


class Kernel(BaseModel):
    """The Gabor kernel shared by all impulses.

    Attributes
    ----------
    bandwidth : float
        ``a`` > 0, per noise unit: the Gaussian envelope is ``exp(-pi a^2 |x|^2)``.
    truncation : float
        ``t`` in (0, 0.5]: the envelope value at which the kernel is cut to zero, at radius
        ``sqrt(-ln t / pi) / a`` noise units.
    impulses_per_kernel : float
        ``n`` in (0, 256]: mean number of impulses within one kernel radius (area in 2D,
        volume in 3D).
    """

    model_config = _CONFIG

    bandwidth: Annotated[float, number_field(Range(0.0, lo_open=True))] = Field(
        16.0, gt=0, description="Gaussian bandwidth a, per noise unit."
    )
    truncation: Annotated[float, number_field(Range(0.0, 0.5, lo_open=True))] = Field(
        0.05, gt=0, le=0.5, description="Envelope value t at the cut-off radius."
    )
    impulses_per_kernel: Annotated[float, number_field(Range(0.0, 256.0, lo_open=True))] = Field(
        64.0, gt=0, le=256, description="Mean impulses per kernel area (2D) or volume (3D)."
    )

    @property
    def radius(self) -> float:
        """Kernel radius ``r = sqrt(-ln t / pi) / a``, in noise units."""
        return math.sqrt(-math.log(self.truncation) / math.pi) / self.bandwidth


class Region(BaseModel):
    """An annular sector of the frequency plane (a band of the sphere in 3D).

    Attributes
    ----------
    frequency : (float, float)
        ``(F_min, F_max)`` in cycles per noise unit, ``0 <= F_min <= F_max``.
    orientation : (float, float)
        ``(theta_min, theta_max)`` in degrees counter-clockwise from +x,
        ``theta_min <= theta_max <= theta_min + 360``; ``(0, 360)`` is isotropic.
    weight : float
        Relative probability (>= 0) that an impulse draws from this region.
    elevation : (float, float)
        ``(phi_min, phi_max)`` in degrees, ``-90 <= phi_min <= phi_max <= 90``; used by solid
        and surface noise only. Isotropic solid noise needs ``(-90, 90)``.
    mask : FieldSpec, optional
        Version 4, 2D only: a field in [0, 1] read at each impulse; the region is drawn with
        probability ``w_j m_j(x_i) / sum_k w_k m_k(x_i)`` (absent: ``m = 1``).
    """

    model_config = _CONFIG

    frequency: Annotated[
        tuple[_Frequency, _Frequency], ordered_pair(("F_min", "F_max"), Range(0.0))
    ] = Field(description="[F_min, F_max] in cycles per noise unit.")
    orientation: Annotated[
        tuple[_Degrees, _Degrees], ordered_pair(("theta_min", "theta_max"), max_span=360.0)
    ] = Field((0.0, 360.0), description="[theta_min, theta_max] in degrees, span at most 360.")
    weight: Annotated[float, number_field(Range(0.0))] = Field(
        1.0, ge=0, description="Relative probability of the region."
    )
    elevation: Annotated[
        tuple[_Elevation, _Elevation], ordered_pair(("phi_min", "phi_max"), Range(-90.0, 90.0))
    ] = Field((0.0, 0.0), description="[phi_min, phi_max] in degrees (solid and surface).")
    mask: MaskField | None = Field(
        None, description="Field in [0, 1] scaling the region's weight at each impulse."
    )

    @model_serializer(mode="wrap")
    def _omit_unset_mask(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        if data.get("mask", UNSET) is None:
            del data["mask"]
        return data

    @property
    def is_isotropic(self) -> bool:
        """True when the orientation covers the full circle (span 360 degrees)."""
        return self.orientation[1] - self.orientation[0] >= 360.0

    @property
    def is_spherically_isotropic(self) -> bool:
        """True when the directions cover the whole sphere (full circle, elevation -90..90)."""
        return self.is_isotropic and self.elevation == (-90.0, 90.0)


_Stop = Annotated[
    tuple[Annotated[float, Field(ge=0, le=1)], Annotated[str, Field(pattern=_HEX_PATTERN)]],
    BeforeValidator(_stop),
]


def _colormap_schema(schema: dict[str, Any], cls: type) -> None:
    _describe_model(schema, cls)
    for key in ("stops", "name"):
        prop = schema["properties"][key]
        (non_null,) = [s for s in prop.pop("anyOf") if s.get("type") != "null"]
        prop.pop("default", None)
        prop.update(non_null)
    schema["properties"]["stops"]["minItems"] = 2
    schema["properties"]["name"]["enum"] = list(NAMED_COLORMAPS)
    schema["oneOf"] = [{"required": ["stops"]}, {"required": ["name"]}]


class Colormap(BaseModel):
    """The map from normalised noise to colour for 8- and 16-bit outputs.

    Exactly one of ``stops`` and ``name`` is given.

    Attributes
    ----------
    stops : tuple of (float, str), optional
        At least two ``(position, "#rrggbb" or "#rgb")`` stops, positions in [0, 1] and
        non-decreasing; colours are interpolated linearly between stops and held constant
        beyond the first and last.
    name : str, optional
        One of :data:`NAMED_COLORMAPS`.
    """

    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, json_schema_extra=_colormap_schema
    )

    stops: Annotated[tuple[_Stop, ...], BeforeValidator(_stops)] | None = Field(
        None, description="[[position, colour], ...], positions in [0, 1] non-decreasing."
    )
    name: Annotated[str, BeforeValidator(_colormap_name)] | None = Field(
        None, description="A named colormap."
    )

    @model_validator(mode="before")
    @classmethod
    def _exactly_one(cls, data: Any) -> Any:
        if not isinstance(data, Mapping) or set(data) - {"stops", "name"}:
            return data  # not an object, or unknown fields: reported by pydantic
        if data.get("stops", UNSET) is None:
            raise Invalid(
                "wrong type null; expected a list of [position, colour] stops", None, at=("stops",)
            )
        if data.get("name", UNSET) is None:
            raise Invalid("wrong type null; expected a string", None, at=("name",))
        if "stops" in data and "name" in data:
            raise Invalid("has both 'stops' and 'name'; expected exactly one", dict(data))
        if "stops" not in data and "name" not in data:
            raise Invalid("has neither 'stops' nor 'name'; expected exactly one", dict(data))
        return data

    @model_serializer(mode="wrap")
    def _omit_unset(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        return {key: value for key, value in data.items() if value is not None}

    def resolved_stops(self) -> tuple[tuple[float, tuple[float, float, float]], ...]:
        """The stops with colours as RGB.

        Returns
        -------
        tuple of (float, (float, float, float))
            ``(position, (r, g, b))`` with position in [0, 1] and r, g, b in [0, 1]
            (sRGB-encoded, as written in the hex colour).
        """
        if self.stops is not None:
            stops: Sequence[tuple[float, str]] = self.stops
        else:
            assert self.name is not None
            stops = NAMED_COLORMAPS[self.name]
        return tuple((float(position), _hex_to_rgb(colour)) for position, colour in stops)


DEFAULT_COLORMAP = Colormap(stops=NAMED_COLORMAPS["grey"])
"""The colormap of a spec that gives none: grey, black at 0 to white at 1."""


def _boolean(value: object) -> bool:
    if not isinstance(value, bool):
        raise wrong_type(value, "a boolean (true or false)")
    return value


class View(BaseModel):
    """The default view of a spec.

    Attributes
    ----------
    window : (float, float, float, float)
        ``(x0, y0, x1, y1)`` in noise units with ``x0 < x1`` and ``y0 < y1``: the region a
        render covers when no window is given.
    z : float
        The slice (solid) or plane (surface) rendered, in noise units.
    periodic : bool
        Version 3. When true the noise is periodic in x and y with period
        ``P = (x1 - x0, y1 - y0)``, exactly: ``n(x + i P_x, y + j P_y) = n(x, y)`` (a texture
        rendered over the window tiles without a seam). Each period must span at least two
        nominal cells, i.e. ``P >= r`` per axis (``r`` the kernel radius). Default false.
    """

    model_config = _CONFIG

    window: Annotated[tuple[float, float, float, float], BeforeValidator(_window)] = Field(
        (0.0, 0.0, 1.0, 1.0), description="[x0, y0, x1, y1] in noise units."
    )
    z: Annotated[float, number_field()] = Field(0.0, description="Slice height in noise units.")
    periodic: Annotated[bool, BeforeValidator(_boolean)] = Field(
        False, description="Periodic (tileable) over the window, period (x1 - x0, y1 - y0)."
    )

    @property
    def period(self) -> tuple[float, float]:
        """``(x1 - x0, y1 - y0)``: the period of periodic noise, noise units."""
        x0, y0, x1, y1 = self.window
        return x1 - x0, y1 - y0


MAPPINGS = ("uv", "surface", "solid")
"""Ways a material maps noise onto a 3D object (:attr:`Material.mapping`)."""

ALBEDO_COLORMAP = "colormap"
""":attr:`Material.albedo` value meaning "the spec's colormap of the noise"."""

_ALBEDO_PATTERN = r"^(?:colormap|#(?:[0-9a-fA-F]{3}|[0-9a-fA-F]{6}))$"


def _albedo(value: object) -> str:
    text = string_value(value)
    if text != ALBEDO_COLORMAP and not _HEX_COLOUR.fullmatch(text):
        raise Invalid(
            f"{short_repr(value)} is not allowed; expected 'colormap' or a hex colour "
            "'#rgb' or '#rrggbb'"
        )
    return text


_Unit = Annotated[float, Field(ge=0, le=1)]


MAX_DISPLACEMENT = 1.0
"""Largest ``|material.displacement.amplitude|``, object units (the object fits the unit sphere)."""

MAX_MIDLEVEL = 10.0
"""Largest ``|material.displacement.midlevel|``, units of ``n`` (sigma)."""


class Displacement(BaseModel):
    """True displacement of the mesh by the noise (format version 4).

    A mesh point ``p`` with unit normal ``nu`` moves to ``p + A (n(p) - midlevel) nu``, ``n``
    the unit-variance noise in the material's mapping. The object fits the unit sphere, so
    ``A = 0.05`` moves points by about ``0.05`` object units per sigma.

    Attributes
    ----------
    amplitude : float
        ``A``, object units per unit of ``n``, ``-1 <= A <= 1``. Default 0: no displacement
        (the mesh is unchanged, bit for bit).
    midlevel : float
        The noise value that leaves a point in place, in units of ``n`` (sigma),
        ``-10 <= midlevel <= 10``. Default 0 (the noise's mean: the displaced surface keeps
        the mesh's mean position).
    """

    model_config = _CONFIG

    amplitude: Annotated[float, number_field(Range(-MAX_DISPLACEMENT, MAX_DISPLACEMENT))] = Field(
        0.0,
        ge=-MAX_DISPLACEMENT,
        le=MAX_DISPLACEMENT,
        description="A: object units per unit of n; points move by A (n - midlevel) along "
        "the normal.",
    )
    midlevel: Annotated[float, number_field(Range(-MAX_MIDLEVEL, MAX_MIDLEVEL))] = Field(
        0.0,
        ge=-MAX_MIDLEVEL,
        le=MAX_MIDLEVEL,
        description="The noise value (sigma units) that leaves a point in place.",
    )


DEFAULT_DISPLACEMENT = Displacement()
"""No displacement (amplitude 0)."""


class Material(BaseModel):
    """How the noise drives a physically based material on a 3D object (format version 2).

    The noise ``n`` at a shaded point is mapped to ``t = clamp(0.5 + n / 6, 0, 1)`` (the same
    +-3 sigma mapping as the colormap of 8-bit images); every channel is then a linear ramp in
    ``t``.

    The preview object is scaled to fit the unit sphere (radius 1 *object unit*) and placed
    with its centre at the centre of ``view.window``, at depth ``view.z``, so that the object
    spans the window's width: a point ``x`` of the object (object units) is the noise point
    ``c + k x`` with ``c = ((x0 + x1) / 2, (y0 + y1) / 2, z)`` and
    ``k = scale * (x1 - x0) / 2`` noise units per object unit.

    Attributes
    ----------
    mapping : {"uv", "surface", "solid"}
        ``"uv"``: the 2D noise of the spec (for a solid or surface spec, its regions' ``theta``
        ranges as a 2D spec) through the mesh's texture coordinates, at
        ``c_xy + uv_scale * k * e * (uv - 0.5)`` where ``e`` is the mesh's *UV extent* (object
        units per UV unit along u and v, e.g. ``(2 pi, pi)`` for the unit sphere); for a
        periodic spec (``view.periodic``) at ``(x0, y0) + uv_scale * P * uv`` instead, the
        texture-set bake's mapping (one period per UV unit, seamless where UVs wrap);
        ``"surface"``: setup-free surface noise at the object point with its normal;
        ``"solid"``: solid noise at the object point. A 2D spec shown with ``"surface"`` or
        ``"solid"`` uses its regions with elevation 0. Default ``"surface"``.
    albedo : str
        ``"colormap"`` (default): the base colour is ``colormap(t)`` of the spec's colormap;
        or a fixed ``"#rrggbb"`` / ``"#rgb"`` colour. sRGB-encoded.
    roughness : (float, float)
        ``(r_min, r_max)``, perceptual roughness at ``t = 0`` and ``t = 1``,
        ``0 <= r_min <= r_max <= 1``; GGX ``alpha = roughness^2``. Default ``(0.35, 0.8)``.
    metalness : (float, float)
        ``(m_min, m_max)``, metalness at ``t = 0`` and ``t = 1``, ``0 <= m_min <= m_max <= 1``.
        Default ``(0, 0)`` (a dielectric).
    height : float
        Bump height in object units: the surface is displaced along its normal by
        ``height * t`` (shading only, bump mapping). ``0 <= height <= 0.1``; 0 turns bumps off.
        Default 0.004.
    scale : float
        Multiplier of the automatic object scale ``(x1 - x0) / 2`` noise units per object unit,
        > 0 (at most 1e6). Default 1: the object's diameter spans the view window's width.
    uv_scale : float
        Multiplier of the automatic UV scale of the ``"uv"`` mapping, > 0 (at most 1e6).
        Default 1: on the sphere's equator UV noise has the feature size of solid noise. For a
        periodic spec, the number of periods per UV unit (whole numbers keep UV seams
        seamless).
    displacement : Displacement
        Version 4: the geometry's displacement by the noise (``gabor-designer displace``, the
        material preview); default none.
    """

    model_config = _CONFIG

    mapping: Literal["uv", "surface", "solid"] = Field(
        "surface", description="'uv' (2D noise through UVs), 'surface' or 'solid'."
    )
    albedo: Annotated[str, BeforeValidator(_albedo)] = Field(
        ALBEDO_COLORMAP,
        pattern=_ALBEDO_PATTERN,
        description="'colormap' (the spec's colormap of the noise) or a hex colour (sRGB).",
    )
    roughness: Annotated[tuple[_Unit, _Unit], ordered_pair(("r_min", "r_max"), _UNIT)] = Field(
        (0.35, 0.8), description="[r_min, r_max]: perceptual roughness at t = 0 and 1."
    )
    metalness: Annotated[tuple[_Unit, _Unit], ordered_pair(("m_min", "m_max"), _UNIT)] = Field(
        (0.0, 0.0), description="[m_min, m_max]: metalness at t = 0 and 1."
    )
    height: Annotated[float, number_field(Range(0.0, 0.1))] = Field(
        0.004, ge=0, le=0.1, description="Bump height in object units (displacement height * t)."
    )
    scale: Annotated[float, number_field(Range(0.0, 1e6, lo_open=True))] = Field(
        1.0, gt=0, le=1e6, description="Multiplier of the object scale (x1 - x0) / 2."
    )
    uv_scale: Annotated[float, number_field(Range(0.0, 1e6, lo_open=True))] = Field(
        1.0, gt=0, le=1e6, description="Multiplier of the automatic UV scale."
    )
    displacement: Displacement = Field(
        DEFAULT_DISPLACEMENT,
        description="Version 4: true displacement, p + A (n - midlevel) along the normal.",
    )

    @property
    def albedo_rgb(self) -> tuple[float, float, float] | None:
        """The fixed albedo as sRGB ``(r, g, b)`` in [0, 1], or None for ``"colormap"``."""
        if self.albedo == ALBEDO_COLORMAP:
            return None
        return _hex_to_rgb(self.albedo)


DEFAULT_MATERIAL = Material()
"""The material of a spec that gives none (and of every migrated version 1 file)."""


OUTPUT_MODES = ("gabor", "phasor")
"""Values of :attr:`Output.mode`."""

PHASOR_PROFILES = ("sine", "square", "triangle", "sawtooth")
"""Values of :attr:`Output.profile` (the periodic waves a phasor output applies to arg Z)."""

GABOR_DISPLAY_SPAN = 6.0
"""Width of the value range an 8/16-bit image spans for mode "gabor": +-3 sigma."""

PHASOR_DISPLAY_SPAN = 2.0
"""Width of the value range an 8/16-bit image spans for mode "phasor": [-1, 1]."""


class Output(BaseModel):
    """What a render outputs (format version 3): the Gabor noise or a phasor profile.

    The complex sum ``Z(x) = sum_i w_i exp(-pi a^2 |x - x_i|^2) exp(i 2 pi F_i <x - x_i,
    omega_i>)`` has ``Re Z = N``, the Gabor noise (Tricard et al. 2019, "Procedural phasor
    noise"). With ``phi = arg Z`` in ``[-pi, pi]`` (``atan2(Im Z, Re Z)``; 0 where ``Z = 0``):

    Attributes
    ----------
    mode : {"gabor", "phasor"}
        ``"gabor"`` (default): the output is ``n = Re Z / sigma``, unit variance.
        ``"phasor"``: the output is ``profile(phi)`` in ``[-1, 1]``, a wave of constant
        contrast whatever the local intensity ``|Z|``; 8- and 16-bit images map it as
        ``0.5 + 0.5 * value`` (the whole colormap) instead of ``0.5 + n / 6``.
    profile : {"sine", "square", "triangle", "sawtooth"}
        The wave of mode ``"phasor"`` (ignored by mode ``"gabor"``, kept so that switching
        the mode back restores it). All are 2 pi-periodic, rise through 0 at ``phi = 0`` and
        have the sign of ``sin(phi)``:
        ``"sine"`` (default) ``sin(phi)`` (``= Im Z / |Z|``);
        ``"square"`` ``+1`` where ``Im Z >= 0`` (``phi`` in ``[0, pi]``), else ``-1`` (so
        ``sign(0)`` is ``+1``: the wave takes the values +-1 only);
        ``"triangle"`` ``(2 / pi) asin(sin(phi))`` ``= (2 / pi) atan2(Im Z, |Re Z|)``: 0 at
        ``phi = 0``, 1 at ``pi / 2``, -1 at ``-pi / 2``;
        ``"sawtooth"`` ``phi / pi``, rising from -1 to 1 across one period, jumping at
        ``phi = +-pi``.
    """

    model_config = _CONFIG

    mode: Literal["gabor", "phasor"] = Field(
        "gabor", description="'gabor' (n = Re Z / sigma) or 'phasor' (profile(arg Z))."
    )
    profile: Literal["sine", "square", "triangle", "sawtooth"] = Field(
        "sine", description="Wave applied to arg Z in mode 'phasor'."
    )

    @property
    def phasor(self) -> bool:
        """True for mode ``"phasor"``."""
        return self.mode == "phasor"

    @property
    def display_span(self) -> float:
        """Width of the output range that 8- and 16-bit images spread over the colormap:
        6 (+-3 sigma) for ``"gabor"``, 2 (``[-1, 1]``) for ``"phasor"``."""
        return PHASOR_DISPLAY_SPAN if self.phasor else GABOR_DISPLAY_SPAN


DEFAULT_OUTPUT = Output()
"""The output of a spec that gives none (and of every migrated version 1 or 2 file)."""


def _drift(value: object) -> tuple[float, float]:
    names = ("vx", "vy")
    raw = list_items(value, names)
    vx, vy = (real_value(v, name) for v, name in zip(raw, names, strict=True))
    return vx, vy


def _loop(value: object) -> float | None:
    if value is None:
        return None
    return real_value(value, allowed=Range(0.0, lo_open=True))


class Animation(BaseModel):
    """Noise in time (format version 4): phase speeds, a drift and an exact loop.

    The frame at time ``t`` (seconds) is ``n(x, t) = (1 / sigma) sum_i w_i g(y - x_i)
    cos(2 pi F_i <y - x_i, omega_i> + 2 pi nu_i t)`` with ``y = x - drift t`` and
    ``nu_i = phase_speed u_i``, ``u_i ~ U[-1, 1]`` per impulse; ``t = 0`` is the still noise.

    Attributes
    ----------
    phase_speed : float
        ``v`` >= 0, cycles per second: the largest phase speed of an impulse. Default 0.
    drift : (float, float)
        ``[vx, vy]``, noise units per second: the whole noise moves along x and y (solid and
        surface noise keep their z). Default ``[0, 0]``.
    loop : float, optional
        ``T`` > 0, seconds: each ``nu_i`` is rounded to the nearest multiple of ``1 / T`` so
        that frame ``t + T`` equals frame ``t``. A drift loops only on a periodic view
        (rounded so that ``drift * T`` is a whole number of periods per axis); a non-zero
        drift with a loop on a view that is not periodic is refused.
    """

    model_config = _CONFIG

    phase_speed: Annotated[float, number_field(Range(0.0))] = Field(
        0.0, ge=0, description="Largest phase speed v of an impulse, cycles per second."
    )
    drift: Annotated[tuple[float, float], BeforeValidator(_drift)] = Field(
        (0.0, 0.0), description="[vx, vy], noise units per second."
    )
    loop: Annotated[float | None, BeforeValidator(_loop)] = Field(
        None, gt=0, description="Loop length T in seconds: frame t + T equals frame t."
    )

    @model_serializer(mode="wrap")
    def _omit_unset(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        return {key: value for key, value in data.items() if value is not None}

    @property
    def moves(self) -> bool:
        """True when some frame differs from the still noise."""
        return self.phase_speed != 0.0 or self.drift != (0.0, 0.0)


DEFAULT_ANIMATION = Animation()
"""The animation of a spec that gives none: still."""


def _loop_closes(spec: NoiseSpec) -> NoiseSpec:
    """Refuse a looping drift on a view that is not periodic (it cannot close)."""
    animation = spec.animation
    if animation.loop is not None and animation.drift != (0.0, 0.0) and not spec.view.periodic:
        raise Invalid(
            "a drift cannot loop on a view that is not periodic; set drift to [0, 0], "
            "remove loop, or make view.periodic true",
            list(animation.drift),
            at=("animation", "drift"),
        )
    return spec


def _period_fits_kernel(spec: NoiseSpec) -> NoiseSpec:
    """Refuse a periodic window smaller than two nominal cells (``r``) along x or y."""
    if not spec.view.periodic:
        return spec
    # The kernel radius r = sqrt(-ln t / pi) / a, as designer.params.kernel_radius computes it
    # (duplicated: this module is the bottom layer and imports nothing above it). The nominal
    # cell side is r / 2 (designer.params.CELLS_PER_RADIUS), so two cells are r.
    radius = math.sqrt(-math.log(spec.kernel.truncation) / math.pi) / spec.kernel.bandwidth
    period_x, period_y = spec.view.period
    if min(period_x, period_y) < radius:
        digits = max(0, 2 - math.floor(math.log10(radius)))
        smallest = math.ceil(radius * 10**digits) / 10**digits
        raise Invalid(
            f"period {period_x:g} x {period_y:g} is too small for the kernel; allowed: "
            f">= {smallest:.{digits}f} per axis (2 cells of r/2)",
            list(spec.view.window),
            at=("view", "window"),
        )
    return spec


_OMITTED_WHEN_UNSET = ("variation",)
"""Optional sections left out of a dumped spec when absent (None)."""


def _spec_fields(spec: NoiseSpec) -> list[tuple[tuple[str | int, ...], FieldSpec]]:
    """Every field of a spec with its path: variation's, then each region's mask."""
    found: list[tuple[tuple[str | int, ...], FieldSpec]] = []
    if spec.variation is not None:
        for key in ("rotation", "frequency_scale"):
            field = getattr(spec.variation, key)
            if field is not None:
                found.append((("variation", key), field))
    for index, region in enumerate(spec.regions):
        if region.mask is not None:
            found.append((("regions", index, "mask"), region.mask))
    return found


def _dotted(path: tuple[str | int, ...]) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


def _variation_fits(spec: NoiseSpec) -> NoiseSpec:
    """Refuse fields on solid and surface specs, and non-periodic fields on periodic specs."""
    fields = _spec_fields(spec)
    if not fields:
        return spec
    if spec.dimension != "2d":
        path, field = fields[0]
        raise Invalid(
            f"{spec.dimension} specs take no variation or masks in version 4; allowed: 2d only",
            field.model_dump(mode="json"),
            at=path,
        )
    if spec.view.periodic:
        period = spec.view.period
        for path, field in fields:
            if field.constant is not None:
                continue
            if field.image is not None and field.image_wrap == "repeat":
                window = field.window or spec.view.window
                size = (window[2] - window[0], window[3] - window[1])
                if all(math.isclose(s, p, rel_tol=1e-9) for s, p in zip(size, period, strict=True)):
                    continue
            raise Invalid(
                f"a {field.kind} field is not periodic; view.periodic allows constant fields "
                "and images with wrap 'repeat' whose window is the period "
                f"{period[0]:g} x {period[1]:g}",
                field.model_dump(mode="json"),
                at=path,
            )
    return spec


class NoiseSpec(BaseModel):
    """A Gabor noise spec, format version 3.

    Attributes
    ----------
    format : "gabor-noise-spec"
        Identifies the file type.
    version : 3
        Format version (version 1 and 2 files are migrated when read).
    name : str
        Non-empty name.
    description : str
        Free text.
    seed : int
        0 to 2**32 - 1; selects the impulses.
    dimension : {"2d", "solid", "surface"}
        Plane noise, solid (3D) noise, or surface noise.
    kernel : Kernel
        The Gabor kernel.
    regions : tuple of Region
        1 to 16 frequency regions, at least one with weight > 0.
    colormap : Colormap
        Colours for 8- and 16-bit outputs.
    view : View
        Default window and slice; ``view.periodic`` (version 3) makes the noise tileable.
    material : Material
        How the noise drives a material on 3D objects (version 2; defaults when absent).
    output : Output
        What a render outputs: the Gabor noise ``n`` or a phasor profile (version 3;
        default mode ``"gabor"``).
    animation : Animation
        Noise in time (version 4; default still): see :class:`Animation`.
    variation : Variation, optional
        Version 4: rotation and frequency-scale fields read at each impulse (2D only; with
        the regions' masks, see :mod:`designer.spec.fields`).
    """

    model_config = _CONFIG

    format: Literal["gabor-noise-spec"] = Field(description="Exactly 'gabor-noise-spec'.")
    version: Annotated[Literal[4], BeforeValidator(_version)] = Field(
        description="Spec format version."
    )
    name: Annotated[str, BeforeValidator(_name)] = Field(
        min_length=1, pattern=r"\S", description="Non-empty name."
    )
    description: Annotated[str, BeforeValidator(string_value)] = Field("", description="Free text.")
    seed: Annotated[int, BeforeValidator(_seed)] = Field(
        0, ge=0, le=UINT32_MAX, description="Random seed, uint32."
    )
    dimension: Literal["2d", "solid", "surface"] = Field(
        "2d", description="'2d' plane, 'solid' 3D, or 'surface' noise."
    )
    kernel: Kernel = Field(Kernel(), description="The Gabor kernel.")
    regions: Annotated[
        tuple[Region, ...], BeforeValidator(_regions), AfterValidator(_some_weight)
    ] = Field(
        description="1 to 16 frequency regions.",
        json_schema_extra={"minItems": 1, "maxItems": MAX_REGIONS},
    )
    colormap: Colormap = Field(DEFAULT_COLORMAP, description="Colours for 8/16-bit outputs.")
    view: View = Field(View(), description="Default window and slice.")
    material: Material = Field(
        DEFAULT_MATERIAL, description="Material preview on 3D objects (version 2)."
    )
    output: Output = Field(
        DEFAULT_OUTPUT, description="Gabor noise or a phasor profile (version 3)."
    )
    animation: Animation = Field(
        DEFAULT_ANIMATION, description="Phase speeds, drift and loop in time (version 4)."
    )
    variation: Variation | None = Field(
        None, description="Rotation and frequency-scale fields over the plane (version 4)."
    )
    _source: str | None = PrivateAttr(None)

    @model_serializer(mode="wrap")
    def _omit_unset_sections(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        for key in _OMITTED_WHEN_UNSET:
            if data.get(key, UNSET) is None:
                del data[key]
        return data

    @model_validator(mode="after")
    def _period_fits(self) -> NoiseSpec:
        return _loop_closes(_variation_fits(_period_fits_kernel(self)))

    @property
    def fields(self) -> list[tuple[str, FieldSpec]]:
        """Every variation field and region mask with its path (``regions[1].mask``)."""
        return [(_dotted(path), field) for path, field in _spec_fields(self)]

    @property
    def uses_images(self) -> bool:
        """True when a field reads an image map (its path is relative to :attr:`source`)."""
        return any(field.image is not None for _, field in _spec_fields(self))

    @property
    def source(self) -> str | None:
        """The file this spec was read from, when it reads image maps (else None): their
        relative paths resolve against its folder."""
        return self._source

    def located(self, source: str | None) -> NoiseSpec:
        """This spec read from ``source`` (a file path): image maps resolve beside it.

        Parameters
        ----------
        source : str or None
            The spec file's path; None forgets it (relative maps resolve against the
            working directory). Ignored, and ``self`` returned, when no field reads an image.

        Returns
        -------
        NoiseSpec
        """
        if not self.uses_images or source == self._source:
            return self
        copy = self.model_copy()
        copy._source = source
        return copy

    @property
    def has_variation(self) -> bool:
        """True when a variation field or a region mask is given (version 4)."""
        return (self.variation is not None and self.variation.is_set) or any(
            region.mask is not None for region in self.regions
        )

    @property
    def dims(self) -> int:
        """Number of spatial dimensions: 2 for ``"2d"``, 3 for ``"solid"`` and ``"surface"``."""
        return 2 if self.dimension == "2d" else 3

    @property
    def region_probabilities(self) -> tuple[float, ...]:
        """Probability of each region, ``weight / sum(weights)``."""
        total = math.fsum(region.weight for region in self.regions)
        return tuple(region.weight / total for region in self.regions)

    def with_changes(self, **changes: Any) -> NoiseSpec:
        """A re-validated copy with some top-level fields replaced; see
        :func:`designer.spec.replace`.

        Parameters
        ----------
        **changes
            Top-level fields and their new values (JSON-like).

        Returns
        -------
        NoiseSpec
        """
        data = self.model_dump(mode="json")
        data.update(changes)
        return validate_current(data, "<spec>").located(self._source)


def validate_current(data: dict[str, Any], source: str) -> NoiseSpec:
    """Validate a raw spec dict of the current version (no migration).

    Parameters
    ----------
    data : dict
        Decoded JSON object whose ``version`` is :data:`CURRENT_VERSION` (any other version is
        reported as a problem of the ``version`` field).
    source : str
        File path or ``"<spec>"``, for error messages.

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        Every validation problem, one line each.
    """
    try:
        return NoiseSpec.model_validate(data)
    except ValidationError as exc:
        raise from_validation_error(exc, source, NoiseSpec) from None
