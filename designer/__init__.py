"""Gabor Designer: spectral-domain design of procedural sparse Gabor noise.

Public entry points (stable, see ``docs/api/`` and ``CONTRACT.md``):

- :func:`load_spec`, :func:`save_spec` (atomic), :func:`parse_spec`
- :func:`render` (``backend`` "auto", "gpu" or "cpu") and :func:`evaluate`
- :func:`export_shader` (a self-contained GLSL, ShaderToy or WebGL shader of a design;
  :mod:`designer.export` also writes files and lists the targets)
- :func:`bake`: a tileable texture set and a glTF 2.0 plane (``designer.baking``)
- :func:`fit`: a spec (regions, bandwidth, colormap) fitted to an exemplar image (noise by
  example; the module ``designer.fit``, reached with ``from designer.fit import ...``: the
  name ``designer.fit`` itself is this function)
"""

from typing import TYPE_CHECKING

from .api import BackendUnavailable, evaluate, render
from .baking import bake
from .fit import fit
from .spec import NoiseSpec, SpecError, load_spec, parse_spec, save_spec
from .version import __version__

if TYPE_CHECKING:
    from .export import ExportTarget

__all__ = [
    "BackendUnavailable",
    "NoiseSpec",
    "SpecError",
    "__version__",
    "bake",
    "evaluate",
    "export_shader",
    "fit",
    "load_spec",
    "parse_spec",
    "render",
    "save_spec",
]


def export_shader(
    spec: NoiseSpec, target: "str | ExportTarget" = "glsl", gradient: bool = False
) -> str:
    """A design as a self-contained shader: ``"glsl"``, ``"shadertoy"`` or ``"webgl"``.

    See :func:`designer.export.export_shader` (imported on first use, so that ``import
    designer`` stays free of the GL modules).

    Parameters
    ----------
    spec : NoiseSpec
        The design.
    target : {"glsl", "shadertoy", "webgl"} or ExportTarget
        What to write (see :data:`designer.export.TARGETS`).
    gradient : bool, optional
        ``glsl`` only: also define ``gn_noise_gradient`` (the analytic gradient).

    Returns
    -------
    str
        The shader (or page) text.
    """
    from .export import export_shader as export

    return export(spec, target, gradient)
