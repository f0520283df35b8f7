"""Export a design as a self-contained shader: a GLSL library, a ShaderToy pass, a WebGL page,
HLSL, WGSL, an OSL shader or a MaterialX node.

Contract: "Exported shaders". Every target is generated from the project's own GLSL library
(``shaders/lib``) and the export templates (``shaders/export``), so the exported noise uses the
same hash, random stream, Poisson table, region sampling and truncation test as the renderer
(:mod:`designer.export.program`):

1. :func:`designer.gpu.shaderlib.flatten` inlines the includes, each file once, without
   include guards or ``#line`` markers.
2. *Uniforms as constants*: every ``uniform`` the text declares becomes a ``const`` with the
   spec's value (``uniform float u_inv_sigma;`` -> ``const float GN_INV_SIGMA = ...;`` and
   every use of ``u_inv_sigma`` renamed), every uniform block becomes ``const`` declarations
   of its members (``_gn_poisson_cdf``, ``_gn_region_frequency``, ...), sized to the spec
   (:func:`uniforms_to_constants`). The values are the renderer's own: the block members by
   name from :func:`designer.gpu.blocks.poisson_members` and
   :func:`~designer.gpu.blocks.regions_members` (what the renderer packs with the std140
   packer of :class:`designer.gpu.blocks.UniformBlock`), the plain uniforms from
   :func:`~designer.gpu.blocks.scalar_uniforms`, written as exact float32 literals
   (:mod:`designer.export.uniforms`). A uniform without a value is an error, so a new uniform
   in the library cannot silently stay unset. Only the WebGL page keeps its view uniforms,
   and a design with image fields its field atlas ``u_field_atlas`` (the ``GnFields`` block
   is baked like the others, so procedural fields are code; :mod:`designer.export.maps`).
3. Portability: ``precise`` (GLSL 4.00 / ES 3.20) becomes ``GN_PRECISE``, defined as
   ``precise`` where the version has it and empty elsewhere; backslash-continued macro lines
   are joined (GLSL 3.30 has no line continuation); only the ``#define`` lines the text uses
   are emitted, with the renderer's compile-time switches for the spec.
4. The header comments and page are Jinja2 templates in ``shaders/export``
   (:mod:`designer.export.templates`).

Periodic noise (spec v3 ``view.periodic``) exports with ``GN_PERIODIC`` defined (the
renderer's switch): the library's hash then takes cells modulo ``GN_PERIOD_CELLS`` and scales
offsets by ``GN_CELL_SCALE``, as in the renderer. What the renderer's pixel tables do on the
CPU the export does in ``shaders/export/split.glsl``: the point form reduces ``p.xy`` modulo
``GN_PERIOD`` in float32 and splits it with the periodic cell sides
(``GN_PERIODIC_CELL_SIZE = P / k``, :func:`designer.params.split_periodic` in float32), and
every cell form wraps its cells to ``cell mod k`` plus ``k * ceil((2R + 1) / k)`` (so the
hash's ``uvec2(cell) % k`` sees no negative cell). The ShaderToy and WebGL views use the
per-axis cell sides and split their centre with :func:`designer.params.split_axis`.

One module per target (:mod:`designer.export.glsl`, :mod:`~designer.export.shadertoy`,
:mod:`~designer.export.webgl`, :mod:`~designer.export.hlsl`, :mod:`~designer.export.wgsl`,
:mod:`~designer.export.osl`, :mod:`~designer.export.mtlx`), each a function
``(spec, params) -> str``; a new target is a module and a row of :data:`TARGETS`. The last
four are not built from the GLSL library but from one description of the algorithm in a
small IR (:mod:`designer.export.ir`), emitted per language; they also export phasor outputs.

Public names
------------
TARGETS, ExportTarget
    The targets (``glsl``, ``shadertoy``, ``webgl``, ``hlsl``, ``wgsl``, ``osl``, ``mtlx``)
    with their default file suffixes.
companion_files(spec, target)
    The files a target writes beside its main one (``mtlx``: its function files).
field_texture_file(spec, target)
    The field texture (image fields, :mod:`designer.export.maps`) it writes beside it.
export_shader(spec, target) -> str
    The exported text.
write_shader(spec, path, target=None)
    Write it atomically (target from the file name when omitted).
target_for_path, default_filename
    File-name helpers (for the CLI and the GUI's *Export shader...*).
PUBLIC_FUNCTIONS
    The GLSL functions an exported shader offers its user (``gn_*``); the library's own
    functions are ``_gn_*``.
GRADIENT_FUNCTIONS
    Those a gradient export adds (``gn_noise_gradient``).
uniforms_to_constants
    The uniforms-to-constants rewrite of a GLSL text.
"""

from __future__ import annotations

import contextlib
import functools
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..atomic import write_text
from ..baking import file_stem
from ..fields import non_constant_field
from ..params import NoiseParams, noise_params
from .glsl import export_glsl
from .hlsl import export_hlsl
from .maps import field_texture, field_texture_name, image_field_paths, write_field_texture
from .mtlx import export_mtlx, mtlx_companions
from .osl import export_osl
from .shadertoy import export_shadertoy
from .uniforms import uniforms_to_constants
from .webgl import export_webgl
from .wgsl import export_wgsl

if TYPE_CHECKING:
    from ..spec import NoiseSpec

__all__ = [
    "GRADIENT_FUNCTIONS",
    "PUBLIC_FUNCTIONS",
    "TARGETS",
    "TARGET_NAMES",
    "ExportTarget",
    "companion_files",
    "default_filename",
    "export_shader",
    "field_texture_file",
    "target_for_path",
    "uniforms_to_constants",
    "write_shader",
]

PUBLIC_FUNCTIONS: tuple[str, ...] = (
    "gn_noise",
    "gn_noise_colormap",
    "gn_noise_plane",
    "gn_colormap",
    "gn_display_unit",
)
"""The GLSL functions of an exported shader meant for its user (``shaders/export/noise*.glsl``,
``lib/colormap_lookup.glsl``): the noise, its colour, the noise on the view plane, the
colormap and the display mapping ``clamp(0.5 + n / 6, 0, 1)``. Every other function of an
exported file is the library's (``_gn_*``, private; its names may change between versions)."""

GRADIENT_FUNCTIONS: tuple[str, ...] = ("gn_noise_gradient",)
"""The functions a ``glsl`` export with ``gradient=True`` offers besides
:data:`PUBLIC_FUNCTIONS` (``export/gradient*.glsl``)."""



@dataclass(frozen=True)
class ExportTarget:
    """One kind of exported shader.

    Attributes
    ----------
    name : str
        ``"glsl"``, ``"shadertoy"`` or ``"webgl"`` (the CLI's ``--target``).
    suffix : str
        Default file-name suffix, e.g. ``".shadertoy.glsl"``; :func:`target_for_path` picks
        the target of a file name by it.
    extension : str
        The file type (last extension, ``".glsl"`` or ``".html"``), for file dialogs.
    label : str
        One line for menus and ``--help``.
    render : callable
        ``render(spec, params) -> str``, the target's text for a spec and its
        ``noise_params`` (the target's module, e.g. :func:`designer.export.glsl.export_glsl`).
    companions : callable or None
        ``companions(spec, params) -> {file name: text}``: files written beside the main one
        (the ``mtlx`` target's function files); None for a single-file target.
    phasor : bool
        Whether the target exports phasor outputs (``output.mode == "phasor"``): the targets
        emitted from the noise's one description (:mod:`designer.export.ir`) do.
    fields : {"none", "procedural", "embedded", "texture"}
        How it carries fields that vary across the plane (:mod:`designer.export.maps`):
        refused, procedural ones only, image fields inside the file, or image fields in a
        texture written beside it (:func:`field_texture_file`).
    """

    name: str
    suffix: str
    extension: str
    label: str
    render: Callable[[NoiseSpec, NoiseParams], str] = field(repr=False, compare=False)
    companions: Callable[[NoiseSpec, NoiseParams], dict[str, str]] | None = field(
        default=None, repr=False, compare=False
    )
    phasor: bool = False
    fields: str = "none"


TARGETS: tuple[ExportTarget, ...] = (
    ExportTarget(
        "glsl",
        ".glsl",
        ".glsl",
        "GLSL library (#version 330+): gn_noise, no uniforms",
        export_glsl,
        fields="texture",
    ),
    ExportTarget(
        "shadertoy",
        ".shadertoy.glsl",
        ".glsl",
        "ShaderToy image pass (GLSL ES 3.00 mainImage)",
        export_shadertoy,
        fields="procedural",
    ),
    ExportTarget(
        "webgl", ".html", ".html", "Standalone WebGL2 page with pan and zoom", export_webgl,
        fields="embedded",
    ),
    ExportTarget(
        "hlsl", ".hlsl", ".hlsl",
        "HLSL (shader model 5): Unity Custom Function, Unreal Custom node", export_hlsl,
        phasor=True, fields="texture",
    ),
    ExportTarget(
        "wgsl", ".wgsl", ".wgsl", "WGSL: WebGPU and three.js", export_wgsl, phasor=True,
        fields="texture",
    ),
    ExportTarget(
        "osl", ".osl", ".osl", "OSL shader: Blender Cycles, RenderMan, Arnold", export_osl,
        phasor=True, fields="texture",
    ),
    ExportTarget(
        "mtlx", ".mtlx", ".mtlx", "MaterialX 1.39 node (GLSL and OSL) and example material",
        export_mtlx, mtlx_companions, phasor=True, fields="texture",
    ),
)
"""The export targets, in menu order."""

TARGET_NAMES: tuple[str, ...] = tuple(target.name for target in TARGETS)
"""``("glsl", "shadertoy", "webgl")``."""


def _target(target: str | ExportTarget) -> ExportTarget:
    name = target.name if isinstance(target, ExportTarget) else target
    for candidate in TARGETS:
        if candidate.name == name:
            return candidate
    allowed = ", ".join(TARGET_NAMES)
    raise ValueError(f"target: {name!r} is not allowed; expected one of {allowed}")


def target_for_path(path: str | os.PathLike[str]) -> ExportTarget:
    """The target a file name asks for, by its suffix (the longest that matches).

    Parameters
    ----------
    path : str or path-like
        e.g. ``"wood.shadertoy.glsl"`` (shadertoy), ``"wood.html"`` (webgl), ``"wood.glsl"``
        (glsl); ``.htm`` counts as ``.html``, ``.frag`` as ``.glsl``.

    Returns
    -------
    ExportTarget

    Raises
    ------
    ValueError
        If the suffix names no target.
    """
    name = os.path.basename(os.fspath(path)).lower()
    if name.endswith(".htm"):
        name += "l"
    if name.endswith(".frag"):
        name = name[: -len(".frag")] + ".glsl"
    for target in sorted(TARGETS, key=lambda t: -len(t.suffix)):
        if name.endswith(target.suffix):
            return target
    suffixes = ", ".join(t.suffix for t in TARGETS)
    raise ValueError(
        f"{os.fspath(path)}: cannot tell the export target from the file name; use one of "
        f"{suffixes} or give the target (--target {'|'.join(TARGET_NAMES)})"
    )


def default_filename(spec: NoiseSpec, target: str | ExportTarget) -> str:
    """A file name for an export: the spec's name made file-safe, plus the target's suffix.

    Parameters
    ----------
    spec : NoiseSpec
        The design (its ``name`` is used).
    target : str or ExportTarget
        ``"glsl"``, ``"shadertoy"`` or ``"webgl"`` (see :data:`TARGETS`).

    Returns
    -------
    str
        A bare file name, e.g. ``"wood-grain.glsl"``.

    Examples
    --------
    >>> default_filename(spec, "shadertoy")  # doctest: +SKIP
    'wood-grain.shadertoy.glsl'
    """
    return file_stem(spec.name) + _target(target).suffix


def export_shader(
    spec: NoiseSpec, target: str | ExportTarget = "glsl", gradient: bool = False
) -> str:
    """A design as a self-contained shader (contract: "Exported shaders", "More export targets").

    Parameters
    ----------
    spec : NoiseSpec
    target : {"glsl", "shadertoy", "webgl", "hlsl", "wgsl", "osl", "mtlx"} or ExportTarget
        ``"glsl"``: a GLSL library (#version 330+, also ES 3.00) defining ``gn_noise`` for the
        spec's dimension (``float gn_noise(vec2 p)``, ``gn_noise(vec3 p)`` or
        ``gn_noise(vec3 p, vec3 normal)``, plus exact ``(ivec cell, vec frac)`` forms) and
        ``gn_noise_colormap``; ``"shadertoy"``: a GLSL ES 3.00 ``mainImage`` showing the
        colormapped noise over ``view.window``; ``"webgl"``: a standalone HTML page that draws
        it live with WebGL2, with pan and zoom; ``"hlsl"``, ``"wgsl"``, ``"osl"``, ``"mtlx"``:
        the same functions in HLSL, WGSL, an OSL shader, a MaterialX node (docs/export.md;
        :mod:`designer.export.ir`). A periodic spec (``view.periodic``) exports
        its periodic noise (periodic in x and y; the cell forms then take the cells of
        :func:`designer.params.split_periodic`, of side ``P / k``). Fields that vary across
        the plane (spec version 4) export with the design as :attr:`ExportTarget.fields`
        says: in ``glsl`` procedural fields are code and image fields one texture input
        ``u_field_atlas`` (written beside by :func:`write_shader`); ``shadertoy`` takes the
        procedural ones; ``webgl`` embeds the maps (docs/export.md).
    gradient : bool, optional
        ``glsl`` only: also define ``gn_noise_gradient`` (same arguments as ``gn_noise``;
        ``vec3`` (n, dn/dx, dn/dy) in 2D, ``vec4`` in 3D, per noise unit, analytic: contract
        "Displacement"); the library then sums the value and its gradient together.

    Returns
    -------
    text : str
        The file's contents (UTF-8 text, ``\\n`` line ends).

    Raises
    ------
    ValueError
        For an unknown target, a view too far out for 32-bit cell indices, or a phasor
        output (``output.mode == "phasor"``) to the ``glsl``, ``shadertoy`` or ``webgl``
        target (they compute the Gabor noise only; the other targets export the phasor value);
        or a field that varies across the plane to a target that does not carry it
        (:attr:`ExportTarget.fields`; constant fields export as their frozen design); one
        line, naming the field.

    Examples
    --------
    >>> import designer
    >>> spec = designer.load_spec("presets/wood-grain.json")  # doctest: +SKIP
    >>> glsl = designer.export_shader(spec, "glsl")  # doctest: +SKIP
    """
    chosen = _target(target)
    if spec.output.phasor and not chosen.phasor:
        raise ValueError(
            "output.mode: 'phasor' is not supported by exported shaders (they compute the "
            "Gabor noise n); allowed: 'gabor'"
        )
    _check_fields(spec, chosen)
    if gradient:
        if chosen.name != "glsl":
            raise ValueError(
                f"gradient: the {chosen.name!r} target has no gradient function; allowed: 'glsl'"
            )
        return export_glsl(spec, noise_params(spec), gradient=True)
    return chosen.render(spec, noise_params(spec))


def _check_fields(spec: NoiseSpec, target: ExportTarget) -> None:
    varying = non_constant_field(spec)
    if varying is None:
        return
    path, field = varying
    if target.fields == "none":
        raise ValueError(
            f"{path}: a {field.kind} field is not supported by the {target.name!r} target; "
            "allowed: constant fields"
        )
    images = image_field_paths(spec)
    if target.fields == "procedural" and images:
        raise ValueError(
            f"{images[0]}: an image field cannot be loaded by the {target.name!r} target; "
            "allowed: constant, linear, radial or vortex fields (or export to a target that "
            "takes textures)"
        )


def field_texture_file(spec: NoiseSpec, target: str | ExportTarget) -> str | None:
    """The field texture a target writes beside its file, if any (:mod:`designer.export.maps`).

    Parameters
    ----------
    spec : NoiseSpec
    target : str or ExportTarget

    Returns
    -------
    str or None
        ``<stem>_fields.exr`` when the target carries image fields as a texture input and the
        spec has one; None otherwise.
    """
    chosen = _target(target)
    if chosen.fields != "texture" or not image_field_paths(spec):
        return None
    return field_texture_name(spec)


def companion_files(spec: NoiseSpec, target: str | ExportTarget) -> dict[str, str]:
    """The files a target writes beside its main file (the ``mtlx`` function files).

    Parameters
    ----------
    spec : NoiseSpec
    target : str or ExportTarget

    Returns
    -------
    dict of str to str
        File name (no folder) to text; empty for single-file targets.

    Raises
    ------
    ValueError
        As :func:`export_shader`.
    """
    chosen = _target(target)
    if chosen.companions is None:
        return {}
    export_shader(spec, chosen)  # the same checks
    return chosen.companions(spec, noise_params(spec))


def write_shader(
    spec: NoiseSpec,
    path: str | os.PathLike[str],
    target: str | ExportTarget | None = None,
) -> ExportTarget:
    """Export ``spec`` to ``path`` atomically (the old file or the new one, never half).

    A target with companion files (``mtlx``'s function files, the field texture of a design
    with image fields: :func:`field_texture_file`) writes them beside ``path`` first, each
    atomically; if any file cannot be written, the companions this call wrote are removed.

    Parameters
    ----------
    spec : NoiseSpec
    path : str or path-like
        Destination file; its directory must exist.
    target : {"glsl", "shadertoy", "webgl", "hlsl", "wgsl", "osl", "mtlx"}, optional
        Default: from the file name (:func:`target_for_path`).

    Returns
    -------
    ExportTarget
        The target written.

    Raises
    ------
    ValueError
        Unknown target or a file name that names none; nothing is written.
    OSError
        If a file cannot be written; nothing new is left behind.
    """
    chosen = target_for_path(path) if target is None else _target(target)
    text = export_shader(spec, chosen)
    folder = os.path.dirname(os.fspath(path))
    beside: list[tuple[str, Callable[[str], None]]] = []
    texture_name = field_texture_file(spec, chosen)
    if texture_name is not None:
        atlas = field_texture(noise_params(spec))
        assert atlas is not None
        write_atlas = functools.partial(write_field_texture, atlas=atlas, spec=spec)
        beside.append((texture_name, write_atlas))
    for name, companion in companion_files(spec, chosen).items():
        beside.append((name, functools.partial(write_text, text=companion)))
    written: list[str] = []
    try:
        for name, write in beside:
            companion_path = os.path.join(folder, name)
            existed = os.path.exists(companion_path)
            write(companion_path)
            if not existed:
                written.append(companion_path)
        write_text(path, text)
    except OSError:
        for companion_path in written:
            with contextlib.suppress(OSError):
                os.remove(companion_path)
        raise
    return chosen
