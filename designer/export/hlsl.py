"""The ``hlsl`` target: the noise as HLSL (shader model 5; Unity's Custom Function node,
Unreal's Custom node), emitted from its one description (:mod:`designer.export.ir`) inside
``shaders/export/hlsl.hlsl.j2``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..baking import file_stem
from .shading import shading_context
from .templates import render

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["export_hlsl"]


def export_hlsl(spec: NoiseSpec, params: NoiseParams) -> str:
    """The ``hlsl`` target's text.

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
        "hlsl.hlsl.j2", **shading_context(spec, params, "hlsl"), stem=file_stem(spec.name)
    )
