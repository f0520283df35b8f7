"""The ``mtlx`` target: a MaterialX 1.39 document (node definition ``ND_gabor_designer_<name>``,
its implementations for GLSL and OSL code generation, an example material) and the two
function files its implementations name, written beside it.

The node's functions are the noise emitted from its one description (:mod:`designer.export.ir`)
as GLSL and OSL (``shaders/export/mtlx_genglsl.glsl.j2``, ``mtlx_genosl.osl.j2``); the
document is ``shaders/export/mtlx.mtlx.j2``. The function files are named after the node (not
after the document's file name), so a renamed document still finds them:
``gabor_designer_<name>.genglsl.glsl`` and ``gabor_designer_<name>.genosl.osl``.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from .shading import shading_context
from .templates import render

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["export_mtlx", "mtlx_companions", "node_name"]


def node_name(spec: NoiseSpec) -> str:
    """The MaterialX node of a spec: ``gabor_designer_`` + its name as an identifier.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    str
        e.g. ``"gabor_designer_wood_grain"``.
    """
    identifier = re.sub(r"[^A-Za-z0-9]+", "_", spec.name).strip("_").lower() or "noise"
    return f"gabor_designer_{identifier}"


def _names(spec: NoiseSpec) -> dict[str, str]:
    node = node_name(spec)
    return {
        "node": node,
        "function": "gn_mx_" + node.removeprefix("gabor_designer_"),
        "glsl_file": f"{node}.genglsl.glsl",
        "osl_file": f"{node}.genosl.osl",
    }


def export_mtlx(spec: NoiseSpec, params: NoiseParams) -> str:
    """The ``mtlx`` target's document.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.

    Returns
    -------
    str
        The MaterialX XML.
    """
    return render("mtlx.mtlx.j2", **shading_context(spec, params, "glsl"), **_names(spec))


def mtlx_companions(spec: NoiseSpec, params: NoiseParams) -> dict[str, str]:
    """The function files the document's implementations name, by file name.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams

    Returns
    -------
    dict of str to str
        ``{"<node>.genglsl.glsl": GLSL, "<node>.genosl.osl": OSL}``.
    """
    names = _names(spec)
    return {
        names["glsl_file"]: render(
            "mtlx_genglsl.glsl.j2", **shading_context(spec, params, "glsl"), **names
        ),
        names["osl_file"]: render(
            "mtlx_genosl.osl.j2", **shading_context(spec, params, "osl"), **names
        ),
    }
