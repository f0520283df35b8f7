"""Every numeric field of the designer with its unit: the tooltips' single source.

Each number widget of the GUI is drawn through :func:`designer.gui.widgets.number` with a key
of :data:`FIELDS`, which shows :func:`tooltip` when hovered: what the number is, its unit
(or "dimensionless") and its allowed range. ``tests/gui/test_fields.py`` checks that every
numeric imgui widget of the GUI goes through it with a key of this table and that every row
names a unit.

Pure: no imgui.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DIMENSIONLESS", "FIELDS", "UNITS", "FieldInfo", "tooltip"]

DIMENSIONLESS = "dimensionless"

UNITS = (
    "cycles per noise unit",
    "per noise unit",
    "degrees",
    "noise units",
    "object units",
    "pixels",
    "cycles per second",
    "noise units per second",
    "seconds",
    DIMENSIONLESS,
)
"""The units a field may have."""


@dataclass(frozen=True)
class FieldInfo:
    """A numeric field of the GUI.

    Attributes
    ----------
    label : str
        Its name in the panel.
    unit : str
        One of :data:`UNITS`.
    meaning : str
        What it does, in a few words.
    allowed : str
        Its allowed range.
    """

    label: str
    unit: str
    meaning: str
    allowed: str


FIELDS: dict[str, FieldInfo] = {
    "kernel.bandwidth": FieldInfo(
        "bandwidth a",
        "per noise unit",
        "kernel envelope exp(-pi a^2 |x|^2); also the width of each spectral blob",
        "> 0",
    ),
    "kernel.truncation": FieldInfo(
        "truncation t", DIMENSIONLESS, "envelope value where each kernel is cut", "(0, 0.5]"
    ),
    "kernel.impulses_per_kernel": FieldInfo(
        "impulses / kernel",
        DIMENSIONLESS,
        "expected impulses within one kernel radius",
        "(0, 256]",
    ),
    "seed": FieldInfo("seed", DIMENSIONLESS, "integer seed of the impulse hash", "0 .. 2^32 - 1"),
    "view.window": FieldInfo(
        "view window", "noise units", "x0, y0, x1, y1 of the rendered window", "x0 < x1, y0 < y1"
    ),
    "view.z": FieldInfo("view z", "noise units", "the slice z of solid noise", "any"),
    "animation.phase_speed": FieldInfo(
        "phase speed",
        "cycles per second",
        "largest phase speed of an impulse: nu_i = v u_i, u_i uniform in [-1, 1]",
        ">= 0",
    ),
    "animation.drift": FieldInfo(
        "drift", "noise units per second", "the whole noise moves along x and y", "any"
    ),
    "animation.loop": FieldInfo(
        "loop", "seconds", "speeds rounded to multiples of 1 / T: frame t + T = frame t", "> 0"
    ),
    "animation.time": FieldInfo("time", "seconds", "the frame the preview shows", "any"),
    "regions.frequency": FieldInfo(
        "F min / F max", "cycles per noise unit", "the region's frequency band", "0 <= min <= max"
    ),
    "regions.orientation": FieldInfo(
        "theta min / theta max",
        "degrees",
        "directions, counter-clockwise from +x",
        "min <= max, span <= 360",
    ),
    "regions.weight": FieldInfo(
        "weight",
        DIMENSIONLESS,
        "relative share of the impulses",
        ">= 0, at least one region > 0",
    ),
    "regions.elevation": FieldInfo(
        "elevation", "degrees", "band of elevations (solid / surface)", "-90 <= min <= max <= 90"
    ),
    "colormap.position": FieldInfo(
        "stop position",
        DIMENSIONLESS,
        "where the colour sits, 0 = -3 sigma, 1 = +3 sigma",
        "0 .. 1",
    ),
    "material.roughness": FieldInfo(
        "roughness", DIMENSIONLESS, "perceptual roughness at t = 0 and t = 1", "0 .. 1"
    ),
    "material.metalness": FieldInfo(
        "metalness", DIMENSIONLESS, "metalness at t = 0 and t = 1", "0 .. 1"
    ),
    "material.height": FieldInfo("height", "object units", "bump height, height * t", "0 .. 0.1"),
    "material.scale": FieldInfo(
        "scale",
        DIMENSIONLESS,
        "multiplier of the object scale, (x1 - x0) / 2 noise units per object unit",
        "(0, 1e6]",
    ),
    "material.uv_scale": FieldInfo(
        "UV scale",
        DIMENSIONLESS,
        "multiplier of the automatic UV scale (periodic spec: periods per UV unit)",
        "(0, 1e6]",
    ),
    "material.displacement.amplitude": FieldInfo(
        "amplitude",
        "object units",
        "A, per unit of n: a point moves by A (n - midlevel) along its normal",
        "-1 .. 1",
    ),
    "material.displacement.midlevel": FieldInfo(
        "midlevel", DIMENSIONLESS, "the value of n (unit variance) that stays in place", "-10 .. 10"
    ),
    "import.regions": FieldInfo(
        "most regions", DIMENSIONLESS, "the most regions of the fitted design", "1 .. 16"
    ),
    "variation.rotation": FieldInfo(
        "rotation", "degrees", "added to every impulse's orientation", "any"
    ),
    "variation.frequency_scale": FieldInfo(
        "frequency scale", DIMENSIONLESS, "multiplies every impulse's frequency", "> 0"
    ),
    "variation.mask": FieldInfo(
        "mask", DIMENSIONLESS, "the selected region's share where it is drawn", "0 to 1"
    ),
    "variation.point": FieldInfo("x / y", "noise units", "a field's from, to or centre", "any"),
    "variation.radius": FieldInfo("radius", "noise units", "the radial ramp's radius", "> 0"),
    "brush.radius": FieldInfo("radius", "noise units", "the brush disc's radius", "> 0"),
    "brush.hardness": FieldInfo(
        "hardness", DIMENSIONLESS, "fraction of the radius painted at full strength", "0 to 1"
    ),
    "brush.strength": FieldInfo(
        "strength", DIMENSIONLESS, "how far one stamp moves towards the target", "0 to 1"
    ),
    "brush.factor": FieldInfo(
        "scale", DIMENSIONLESS, "the frequency scale the Scale brush paints", "> 0"
    ),
}
"""The numeric fields of every panel and dialog, by key (spec path where there is one)."""


def tooltip(key: str) -> str:
    """The tooltip of field ``key``: meaning, unit and allowed range, e.g.
    ``bandwidth a (per noise unit): kernel envelope ...; allowed > 0``.

    Raises
    ------
    KeyError
        For a key :data:`FIELDS` does not have.
    """
    info = FIELDS[key]
    return f"{info.label} ({info.unit}): {info.meaning}; allowed {info.allowed}"
