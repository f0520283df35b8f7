"""Gabor Designer: spectral-domain design of procedural sparse Gabor noise.

Public entry points (stable, see the README and ``CONTRACT.md``):

- :func:`load_spec`, :func:`save_spec` (atomic), :func:`parse_spec`
- :func:`render` (``backend`` "auto", "gpu" or "cpu") and :func:`evaluate`
- :func:`bake`: a tileable texture set and a glTF 2.0 plane (``designer.baking``)
"""

from .api import BackendUnavailable, evaluate, render
from .baking import bake
from .spec import NoiseSpec, SpecError, load_spec, parse_spec, save_spec

__all__ = [
    "BackendUnavailable",
    "NoiseSpec",
    "SpecError",
    "bake",
    "evaluate",
    "load_spec",
    "parse_spec",
    "render",
    "save_spec",
]

__version__ = "0.1.0"
