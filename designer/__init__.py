"""Gabor Designer: spectral-domain design of procedural sparse Gabor noise.

Public entry points (stable, see the README and ``CONTRACT.md``):

- :func:`load_spec`, :func:`save_spec` (atomic), :func:`parse_spec`
- :func:`render` (``backend`` "auto", "gpu" or "cpu") and :func:`evaluate`
"""

from .api import BackendUnavailable, evaluate, render
from .spec import NoiseSpec, SpecError, load_spec, parse_spec, save_spec

__all__ = [
    "BackendUnavailable",
    "NoiseSpec",
    "SpecError",
    "evaluate",
    "load_spec",
    "parse_spec",
    "render",
    "save_spec",
]

__version__ = "0.1.0"
