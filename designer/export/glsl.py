"""The ``glsl`` target: a self-contained GLSL library (#version 330+, also GLSL ES 3.00).

The public functions of ``shaders/export/noise*.glsl`` for the spec's dimension with the
library below them, baked (:mod:`designer.export.program`), behind the include guard
``GN_EXPORTED_NOISE``; the header comment (``shaders/export/glsl.glsl.j2``) says how to call
them, how precise they are, and embeds the spec.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .header import header_context, spec_json
from .program import GRADIENT_TEMPLATES, NOISE_TEMPLATES, program
from .templates import render

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["export_glsl", "precision_context"]

_SIGNATURES = {
    "2d": ("gn_noise(vec2 p)", "gn_noise(ivec2 cell, vec2 frac)", "gn_noise(uv * 4.0)"),
    "solid": ("gn_noise(vec3 p)", "gn_noise(ivec3 cell, vec3 frac)", "gn_noise(position)"),
    "surface": (
        "gn_noise(vec3 p, vec3 normal)",
        "gn_noise(ivec3 cell, vec3 frac, vec3 normal)",
        "gn_noise(position, normal)",
    ),
}
"""(point form, exact cell form, a sample call) of gn_noise per dimension."""


def _exact_reduction_reach(params: NoiseParams) -> float:
    """|p| (noise units) below which the point form's float32 ``mod(p, P)`` is exact: ``P``
    a float32 of ``b`` significant bits makes ``n P`` exact for ``|n| < 2^(24 - b)`` (and the
    subtraction ``p - n P`` is exact by Sterbenz's lemma); 0 when a period is no float32."""
    assert params.period is not None
    reach = math.inf
    for period in params.period:
        single = np.float32(period)
        if float(single) != period:
            return 0.0
        mantissa = int(np.frexp(single)[0] * 2**24)  # the 24-bit significand
        bits = 24 - (mantissa & -mantissa).bit_length() + 1
        reach = min(reach, 2.0 ** (24 - bits) * period)
    return reach


def _precision_bound(spec: NoiseSpec) -> float:
    """|p| (noise units) where 99 % of the float32 point form's errors are within 5e-4:
    ``max(F_max, a) * |p| = 1000`` (measured, tested; docs/export.md)."""
    f_max = max(region.frequency[1] for region in spec.regions)
    return 1000.0 / max(f_max, spec.kernel.bandwidth)


def precision_context(spec: NoiseSpec, params: NoiseParams) -> dict[str, float]:
    """The numbers of the header's "Precision" paragraph.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams

    Returns
    -------
    dict
        ``precision_bound`` (|p| where 99 % of the float32 point form's errors are within
        5e-4), ``truncation_step`` (t / sigma); periodic also ``period_resolution`` and
        ``exact_reduction_reach``.
    """
    context = {
        "precision_bound": _precision_bound(spec),
        "truncation_step": spec.kernel.truncation / params.sigma,
    }
    if params.period is not None:
        context["period_resolution"] = max(params.period) * 6e-8
        context["exact_reduction_reach"] = _exact_reduction_reach(params)
    return context


def export_glsl(spec: NoiseSpec, params: NoiseParams, gradient: bool = False) -> str:
    """The ``glsl`` target's text.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.
    gradient : bool, optional
        Compile the library with ``GN_GRADIENT``: ``gn_noise_gradient`` is defined too.

    Returns
    -------
    str
    """
    point, cell, example = _SIGNATURES[spec.dimension]
    return render(
        "glsl.glsl.j2",
        **header_context(spec, params),
        point=point,
        cell=cell,
        example=example,
        **precision_context(spec, params),
        animated=params.motion is not None,
        spec_json=spec_json(spec, indent=None),
        program=program(
            spec,
            params,
            [NOISE_TEMPLATES[spec.dimension]]
            + ([GRADIENT_TEMPLATES[spec.dimension]] if gradient else []),
            switches={"GN_GRADIENT": None} if gradient else None,
        ),
    )
