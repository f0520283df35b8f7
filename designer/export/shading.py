"""What the ``hlsl``, ``wgsl``, ``osl`` and ``mtlx`` targets share: the noise emitted from its
one description (:mod:`designer.export.ir`) and the template context of their headers.

Each of those targets is a template (``shaders/export/<target>.*.j2``) around
:func:`emitted_code`: the IR module of the spec (:func:`designer.export.ir.noise_module`)
emitted in the target's language, so the four files differ only in spelling.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .glsl import precision_context
from .header import header_context, spec_json
from .ir import EMITTERS, noise_module

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["emitted_code", "shading_context"]


def emitted_code(spec: NoiseSpec, params: NoiseParams, language: str) -> tuple[str, list[str]]:
    """The spec's noise in ``language`` and the declarations of its public functions.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.
    language : {"glsl", "hlsl", "wgsl", "osl"}

    Returns
    -------
    code : str
        Constants, tables and functions, ending with a line end.
    signatures : list of str
        e.g. ``"float gn_noise(float2 p)"``, in definition order.
    """
    module = noise_module(spec, params)
    emitter = EMITTERS[language](module)
    code = emitter.emit()
    signatures = [emitter.signature(f).removesuffix(" {") for f in module.functions if f.public]
    return code, signatures


def shading_context(spec: NoiseSpec, params: NoiseParams, language: str) -> dict[str, object]:
    """The template context of an IR target: the header's (:func:`header_context`), the
    precision notes of the glsl target, ``code``, ``signatures``, ``spec_json``.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
    language : str

    Returns
    -------
    dict
    """
    code, signatures = emitted_code(spec, params, language)
    return {
        **header_context(spec, params),
        **precision_context(spec, params),
        "language": language,
        "code": code,
        "signatures": signatures,
        "spec_json": spec_json(spec, indent=None),
    }
