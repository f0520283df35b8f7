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
from .maps import FIELD_TEXTURE_INPUT, field_texture, field_texture_name, image_field_paths

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["emitted_code", "fields_context", "shading_context"]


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


def fields_context(spec: NoiseSpec, params: NoiseParams) -> dict[str, object]:
    """What the headers say about variation across the plane (spec version 4).

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams

    Returns
    -------
    dict
        ``varying_fields``: ``[(path, kind), ...]`` of the fields that vary (empty when none
        does); ``field_file``: the field atlas's file name beside the export
        (:func:`designer.export.maps.field_texture_name`), None without image fields;
        ``image_fields``: their paths; ``atlas_size``: ``(width, rows)`` in texels;
        ``field_input``: the texture input's name in HLSL and WGSL.
    """
    varying: list[tuple[str, str]] = []
    if params.variation is not None:
        varying = [(path, field.kind) for path, field in spec.fields if field.constant is None]
    images = image_field_paths(spec) if varying else []
    atlas = field_texture(params) if images else None
    return {
        "varying_fields": varying,
        "image_fields": images,
        "field_file": field_texture_name(spec) if atlas is not None else None,
        "atlas_size": (0, 0) if atlas is None else (atlas.shape[1], atlas.shape[0]),
        "field_input": FIELD_TEXTURE_INPUT,
    }


def shading_context(spec: NoiseSpec, params: NoiseParams, language: str) -> dict[str, object]:
    """The template context of an IR target: the header's (:func:`header_context`), the
    precision notes of the glsl target, the fields' (:func:`fields_context`), ``code``,
    ``signatures``, ``spec_json``.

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
        **fields_context(spec, params),
        "language": language,
        "code": code,
        "signatures": signatures,
        "spec_json": spec_json(spec, indent=None),
    }
