"""The ``wgsl`` target: the noise as WGSL (WebGPU, three.js), emitted from its one
description (:mod:`designer.export.ir`) inside ``shaders/export/wgsl.wgsl.j2``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .shading import shading_context
from .templates import render

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["FIELD_ATLAS_BINDING", "FIELD_ATLAS_GROUP", "export_wgsl"]

FIELD_ATLAS_GROUP = 1
"""The bind group of the field atlas (``u_field_atlas``) in an export with image fields."""

FIELD_ATLAS_BINDING = 0
"""Its binding in that group."""


def export_wgsl(spec: NoiseSpec, params: NoiseParams) -> str:
    """The ``wgsl`` target's text.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.

    Returns
    -------
    str
    """
    return render(
        "wgsl.wgsl.j2",
        **shading_context(spec, params, "wgsl"),
        field_group=FIELD_ATLAS_GROUP,
        field_binding=FIELD_ATLAS_BINDING,
    )
