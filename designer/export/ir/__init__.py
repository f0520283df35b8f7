"""One description of the exported noise, emitted per language.

:mod:`~designer.export.ir.nodes` is a small typed IR (expressions, statements, functions,
constant tables), :mod:`~designer.export.ir.noise` the algorithm of ``shaders/lib`` written
once in it for a spec, and :mod:`~designer.export.ir.emitters` one emitter per language
(HLSL, WGSL, OSL, GLSL). The ``hlsl``, ``wgsl``, ``osl`` and ``mtlx`` export targets are
this module's output inside their templates.
"""

from __future__ import annotations

from .emitters import EMITTERS, emit
from .noise import PUBLIC_NAMES, noise_module

__all__ = ["EMITTERS", "PUBLIC_NAMES", "emit", "noise_module"]
