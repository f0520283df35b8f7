"""Fields over the plane (format version 4): the values that vary a design across space.

A *field* gives a number at every point of the plane. :class:`Variation` holds the two fields
that change every impulse's kernel (``rotation`` in degrees, ``frequency_scale`` > 0) and a
region's ``mask`` (in [0, 1]) is one too; all of them are read at each impulse's position
(contract, "Variation across the plane"). Each field is exactly one of::

    {"constant": v}
    {"linear": {"from": [x, y], "to": [x, y], "values": [v0, v1]}}
    {"radial": {"center": [x, y], "radius": R, "values": [v_centre, v_edge]}}
    {"vortex": {"center": [x, y]}}                                    (rotation only)
    {"image": PATH, "channel": 0, "window": [x0, y0, x1, y1], "range": [lo, hi], "wrap": "clamp"}

This module only checks what is written (the ranges each role allows); reading and sampling
image maps is :mod:`designer.fields`, at render time, so the spec models import no image
library.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    model_serializer,
    model_validator,
)

from .errors import Invalid, Range, integer_value, list_items, real_value, short_repr, string_value

__all__ = [
    "FIELD_KINDS",
    "FIELD_ROLES",
    "FieldSpec",
    "ImageWrap",
    "LinearField",
    "RadialField",
    "Variation",
    "VortexField",
    "check_field",
    "is_identity",
]

FIELD_KINDS = ("constant", "linear", "radial", "vortex", "image")
"""The keys that name a field's kind; a field has exactly one of them."""

FIELD_ROLES: dict[str, Range] = {
    "rotation": Range(),
    "frequency_scale": Range(0.0, lo_open=True),
    "mask": Range(0.0, 1.0),
}
"""What each use of a field allows as its values (degrees; a scale; a mask)."""

_IMAGE_OPTIONS = ("channel", "window", "range", "wrap")

ImageWrap = Literal["clamp", "repeat"]

_CONFIG = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _point(value: object, label: str) -> tuple[float, float]:
    raw = list_items(value, ("x", "y"))
    return real_value(raw[0], f"{label} x"), real_value(raw[1], f"{label} y")


def _pair(value: object, names: tuple[str, str], allowed: Range) -> tuple[float, float]:
    raw = list_items(value, names)
    first, second = (real_value(v, name, allowed) for v, name in zip(raw, names, strict=True))
    return first, second


class LinearField(BaseModel):
    """A ramp along a segment, clamped beyond its ends.

    Attributes
    ----------
    start : (float, float)
        ``from``: the point of value ``v0``, noise units.
    end : (float, float)
        ``to``: the point of value ``v1``, noise units (not ``from``).
    values : (float, float)
        ``[v0, v1]``; between the ends the value is ``v0 + t (v1 - v0)`` with ``t`` the
        position of ``x`` projected onto the segment, clamped to [0, 1].
    """

    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, populate_by_name=True
    )

    start: tuple[float, float] = Field(alias="from", description="[x, y] where the value is v0.")
    end: tuple[float, float] = Field(alias="to", description="[x, y] where the value is v1.")
    values: tuple[float, float] = Field(description="[v0, v1] at from and to, clamped beyond.")

    @model_serializer(mode="wrap")
    def _aliases(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        return {"from": data["start"], "to": data["end"], "values": data["values"]}


class RadialField(BaseModel):
    """A ramp from a centre outwards, constant beyond the radius.

    Attributes
    ----------
    center : (float, float)
        Noise units.
    radius : float
        ``R`` > 0, noise units.
    values : (float, float)
        ``[v_centre, v_edge]``: ``v_centre + t (v_edge - v_centre)``, ``t = min(1, |x - c| / R)``.
    """

    model_config = _CONFIG

    center: tuple[float, float] = Field(description="[x, y] of the centre.")
    radius: float = Field(gt=0, description="R > 0, noise units: the value is v_edge beyond.")
    values: tuple[float, float] = Field(description="[v_centre, v_edge].")


class VortexField(BaseModel):
    """Rotation only: ``phi(x)`` is the polar angle of ``x - center`` (degrees).

    Attributes
    ----------
    center : (float, float)
        Noise units.
    """

    model_config = _CONFIG

    center: tuple[float, float] = Field(description="[x, y] the stripes circle.")


def _check_linear(value: object, allowed: Range) -> dict[str, Any]:
    if not isinstance(value, Mapping):
        raise Invalid(f"{short_repr(value)} is not an object; expected from, to, values")
    unknown = set(value) - {"from", "to", "values"}
    if unknown:
        raise Invalid(f"unknown field {sorted(unknown)[0]!r}; allowed: from, to, values")
    for key in ("from", "to", "values"):
        if key not in value:
            raise Invalid(f"missing {key!r}; expected from, to, values")
    start = _check_at(_point, value["from"], ("linear", "from"), "from")
    end = _check_at(_point, value["to"], ("linear", "to"), "to")
    if start == end:
        raise Invalid(f"from {list(start)} == to; need two different points", at=("linear",))
    values = _check_at(_pair, value["values"], ("linear", "values"), ("v0", "v1"), allowed)
    return {"from": start, "to": end, "values": values}


def _check_radial(value: object, allowed: Range) -> dict[str, Any]:
    if not isinstance(value, Mapping):
        raise Invalid(f"{short_repr(value)} is not an object; expected center, radius, values")
    unknown = set(value) - {"center", "radius", "values"}
    if unknown:
        raise Invalid(f"unknown field {sorted(unknown)[0]!r}; allowed: center, radius, values")
    for key in ("center", "radius", "values"):
        if key not in value:
            raise Invalid(f"missing {key!r}; expected center, radius, values")
    center = _check_at(_point, value["center"], ("radial", "center"), "center")
    radius = _check_at(
        real_value, value["radius"], ("radial", "radius"), "", Range(0.0, lo_open=True)
    )
    values = _check_at(
        _pair, value["values"], ("radial", "values"), ("v_centre", "v_edge"), allowed
    )
    return {"center": center, "radius": radius, "values": values}


def _check_vortex(value: object, role: str) -> dict[str, Any]:
    if role != "rotation":
        raise Invalid(f"vortex is a rotation field; {role} allows constant, linear, radial, image")
    if not isinstance(value, Mapping) or set(value) != {"center"}:
        raise Invalid(f"{short_repr(value)} is not allowed; expected {{'center': [x, y]}}")
    return {"center": _check_at(_point, value["center"], ("vortex", "center"), "center")}


def _check_at(check: Any, value: object, at: tuple[str, ...], *args: Any) -> Any:
    """``check(value, *args)``, its error placed at ``at`` under the field."""
    try:
        return check(value, *args)
    except Invalid as error:
        raise Invalid(str(error), value, at=at + error.at) from None


def _check_image(value: Mapping[str, Any], role: str, allowed: Range) -> dict[str, Any]:
    path = _check_at(string_value, value["image"], ("image",))
    if not path.strip():
        raise Invalid(
            "'' is empty; expected a path to an image (relative to the spec)", at=("image",)
        )
    checked: dict[str, Any] = {"image": path}
    if "channel" in value:
        checked["channel"] = _check_at(integer_value, value["channel"], ("channel",), Range(0, 63))
    if "window" in value and value["window"] is not None:
        checked["window"] = _check_at(_image_window, value["window"], ("window",))
    if "range" in value:
        checked["range"] = _check_at(_pair, value["range"], ("range",), ("lo", "hi"), allowed)
    if "wrap" in value:
        wrap = value["wrap"]
        if wrap not in ("clamp", "repeat"):
            raise Invalid(
                f"{short_repr(wrap)} is not allowed; expected 'clamp' or 'repeat'", at=("wrap",)
            )
        checked["wrap"] = wrap
    return checked


def _image_window(value: object) -> tuple[float, float, float, float]:
    names = ("x0", "y0", "x1", "y1")
    raw = list_items(value, names)
    x0, y0, x1, y1 = (real_value(v, name) for v, name in zip(raw, names, strict=True))
    if x0 >= x1 or y0 >= y1:
        raise Invalid(f"{[x0, y0, x1, y1]} needs x0 < x1 and y0 < y1")
    return x0, y0, x1, y1


def check_field(value: object, role: str) -> dict[str, Any]:
    """Check a raw FIELD object for one use of it; the checked, JSON-like dict.

    Parameters
    ----------
    value : object
        The field as decoded from JSON.
    role : {"rotation", "frequency_scale", "mask"}
        Its use, which sets the values allowed (:data:`FIELD_ROLES`) and whether ``vortex``
        is (rotation only).

    Returns
    -------
    dict
        The field with its values as floats (image options only where given).

    Raises
    ------
    Invalid
        One line naming the value and the allowed range; ``at`` is the path below the field.
    """
    allowed = FIELD_ROLES[role]
    if not isinstance(value, Mapping):
        names = ", ".join(FIELD_KINDS)
        raise Invalid(f"{short_repr(value)} is not a field; expected an object with one of {names}")
    kinds = [key for key in FIELD_KINDS if key in value]
    if len(kinds) != 1:
        found = "none" if not kinds else " and ".join(kinds)
        raise Invalid(f"has {found} of {', '.join(FIELD_KINDS)}; expected exactly one", dict(value))
    (kind,) = kinds
    allowed_keys = {kind, *(_IMAGE_OPTIONS if kind == "image" else ())}
    unknown = sorted(str(key) for key in set(value) - allowed_keys)
    if unknown:
        names = ", ".join(sorted(allowed_keys))
        raise Invalid(f"unknown field {unknown[0]!r} for a {kind} field; allowed: {names}")
    if kind == "constant":
        return {"constant": _check_at(real_value, value["constant"], ("constant",), "", allowed)}
    if kind == "linear":
        return {"linear": _check_linear(value["linear"], allowed)}
    if kind == "radial":
        return {"radial": _check_radial(value["radial"], allowed)}
    if kind == "vortex":
        return {"vortex": _check_vortex(value["vortex"], role)}
    return _check_image(value, role, allowed)


def _field_schema(schema: dict[str, Any], cls: type) -> None:
    doc = schema.get("description", "")
    schema["description"] = " ".join(doc.split("\n\n")[0].split())
    for key in FIELD_KINDS + _IMAGE_OPTIONS:
        prop = schema["properties"][key]
        if "anyOf" in prop:
            non_null = [s for s in prop.pop("anyOf") if s.get("type") != "null"]
            prop.update(non_null[0])
        prop.pop("default", None)
    schema["oneOf"] = [{"required": [key]} for key in FIELD_KINDS]


class FieldSpec(BaseModel):
    """A value over the plane (version 4): exactly one of constant, linear, radial, vortex, image.

    Attributes
    ----------
    constant : float, optional
        The same value everywhere.
    linear : LinearField, optional
        A clamped ramp along a segment.
    radial : RadialField, optional
        A ramp from a centre out to a radius.
    vortex : VortexField, optional
        Rotation only: the polar angle around a centre.
    image : str, optional
        Path of an image map, relative to the spec file (OpenImageIO reads it at render time).
    channel : int, optional
        Image channel read (default 0).
    window : (float, float, float, float), optional
        ``[x0, y0, x1, y1]`` the image covers, noise units (pixel centres as in *Images*);
        default the spec's ``view.window``.
    range : (float, float), optional
        Integer images map [0, 1] to ``[lo, hi]`` (default ``[0, 1]``); float images are read
        as they are.
    wrap : {"clamp", "repeat"}, optional
        Beyond the pixel centres of the edges: hold the edge value (default) or tile.
    """

    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, json_schema_extra=_field_schema
    )

    constant: float | None = Field(None, description="The same value everywhere.")
    linear: LinearField | None = Field(None, description="A ramp along a segment, clamped.")
    radial: RadialField | None = Field(None, description="A ramp from a centre to a radius.")
    vortex: VortexField | None = Field(
        None, description="Rotation only: polar angle of x - center."
    )
    image: str | None = Field(None, description="Image map path, relative to the spec file.")
    channel: int | None = Field(None, ge=0, description="Image channel read (default 0).")
    window: tuple[float, float, float, float] | None = Field(
        None, description="[x0, y0, x1, y1] the image covers (default view.window)."
    )
    range: tuple[float, float] | None = Field(
        None, description="[lo, hi] that integer images' [0, 1] maps to (default [0, 1])."
    )
    wrap: Literal["clamp", "repeat"] | None = Field(
        None, description="'clamp' (default) or 'repeat' beyond the image's edge pixels."
    )

    @model_serializer(mode="wrap")
    def _omit_unset(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        return {key: value for key, value in data.items() if value is not None}

    @property
    def kind(self) -> str:
        """Which of :data:`FIELD_KINDS` this field is."""
        for key in FIELD_KINDS:
            if getattr(self, key) is not None:
                return key
        raise AssertionError("a checked field has a kind")

    @property
    def image_channel(self) -> int:
        """The channel an image field reads (default 0)."""
        return 0 if self.channel is None else self.channel

    @property
    def image_range(self) -> tuple[float, float]:
        """``[lo, hi]`` of an integer image (default ``(0, 1)``)."""
        return (0.0, 1.0) if self.range is None else self.range

    @property
    def image_wrap(self) -> str:
        """``"clamp"`` (default) or ``"repeat"``."""
        return "clamp" if self.wrap is None else self.wrap


def _role(role: str) -> BeforeValidator:
    return BeforeValidator(lambda value: check_field(value, role))


RotationField = Annotated[FieldSpec, _role("rotation")]
ScaleField = Annotated[FieldSpec, _role("frequency_scale")]
MaskField = Annotated[FieldSpec, _role("mask")]


class Variation(BaseModel):
    """How the design varies across the plane (version 4; 2D specs only).

    Attributes
    ----------
    rotation : FieldSpec, optional
        Degrees added to every impulse's orientation, read at the impulse (interpolated as
        the doubled-angle unit vector: orientations are defined modulo 180 degrees).
    frequency_scale : FieldSpec, optional
        > 0: multiplies every impulse's frequency, read at the impulse (the bandwidth stays).
    """

    model_config = _CONFIG

    rotation: RotationField | None = Field(
        None, description="Degrees added to each impulse's orientation, read at the impulse."
    )
    frequency_scale: ScaleField | None = Field(
        None, description="Factor (> 0) of each impulse's frequency, read at the impulse."
    )

    @model_serializer(mode="wrap")
    def _omit_unset(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        return {key: value for key, value in data.items() if value is not None}

    @model_validator(mode="before")
    @classmethod
    def _null_fields(cls, data: Any) -> Any:
        if isinstance(data, Mapping):
            for key in ("rotation", "frequency_scale"):
                if key in data and data[key] is None:
                    raise Invalid("wrong type null; expected a field object", None, at=(key,))
        return data

    @property
    def is_set(self) -> bool:
        """True when at least one field is given."""
        return self.rotation is not None or self.frequency_scale is not None


def is_identity(field: FieldSpec | None, identity: float) -> bool:
    """True when ``field`` is absent or the constant ``identity`` (e.g. rotation 0, scale 1).

    Parameters
    ----------
    field : FieldSpec or None
    identity : float
        The value that changes nothing.

    Returns
    -------
    bool
    """
    return field is None or (field.constant is not None and field.constant == identity)
