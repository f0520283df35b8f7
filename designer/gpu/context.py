"""Make a renderer's GL context current around its work.

Several moderngl contexts can live in one process (a headless renderer, a material preview,
a test fixture). moderngl issues GL calls to whichever context is *current*, so a renderer
method that runs while another context is current (for example after that one was created or
released) would silently draw into the wrong one. Every public rendering method of the
renderers is wrapped with :func:`in_own_context`, which makes ``self.ctx`` current first and
leaves it current (as creating it did). It does not "exit" the context: moderngl's EGL
backend makes *no* context current on exit, which would break callers that go on using the
same context directly.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, Concatenate, ParamSpec, Protocol, TypeVar

__all__ = ["in_own_context"]

P = ParamSpec("P")
R = TypeVar("R")


class _HasContext(Protocol):
    ctx: Any


S = TypeVar("S", bound=_HasContext)


def in_own_context(method: Callable[Concatenate[S, P], R]) -> Callable[Concatenate[S, P], R]:
    """Decorate a method so that it runs with ``self.ctx`` current (and leaves it current)."""

    @functools.wraps(method)
    def wrapper(self: S, /, *args: P.args, **kwargs: P.kwargs) -> R:
        self.ctx.__enter__()  # make current; deliberately no __exit__ (see module docstring)
        return method(self, *args, **kwargs)

    return wrapper
