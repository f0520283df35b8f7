"""Fixtures of the material-preview tests: one headless GL context and renderer per module."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest


@pytest.fixture(scope="session")
def gl_context() -> Iterator[Any]:
    """A standalone EGL OpenGL 4.3+ context (llvmpipe in CI); skips when none can be made."""
    moderngl = pytest.importorskip("moderngl")
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=430)
    except Exception as error:  # no EGL / GL 4.3 on this machine
        pytest.skip(f"no OpenGL 4.3 context: {error}")
    yield ctx
    ctx.release()


@pytest.fixture(scope="session")
def preview_renderer(gl_context: Any) -> Iterator[Any]:
    """A :class:`MaterialPreviewRenderer` on the session context."""
    from designer.material.preview import MaterialPreviewRenderer

    renderer = MaterialPreviewRenderer(gl_context)
    yield renderer
    renderer.release()


@pytest.fixture
def checked_gl(gl_context: Any) -> Iterator[Any]:
    """The context, asserted free of GL errors before and after the test."""
    assert gl_context.error == "GL_NO_ERROR"
    yield gl_context
    assert gl_context.error == "GL_NO_ERROR"
