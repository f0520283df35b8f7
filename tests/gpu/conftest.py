"""Fixtures of the GPU tests: one EGL context per session, checked free of GL errors.

Tests that need OpenGL are marked ``@pytest.mark.gl``; they are skipped (with the reason) when
no OpenGL 4.3 context can be created (a failure when ``CI`` is set, see ``tests/ci_guard.py``),
and fail if they leave a GL error behind.
"""

from __future__ import annotations

from collections.abc import Iterator

import moderngl
import pytest

from designer.gpu import GpuRenderer


@pytest.fixture(scope="session")
def gl_context() -> Iterator[moderngl.Context]:
    """A standalone OpenGL 4.3 context through EGL (llvmpipe in CI)."""
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=430)
    except Exception as error:  # no EGL / no GL 4.3 on this machine
        pytest.skip(f"no OpenGL 4.3 context through EGL: {error}")
    yield ctx
    ctx.release()


@pytest.fixture(scope="module")
def fresh_context() -> Iterator[moderngl.Context]:
    """A new standalone OpenGL 4.3 context per test module (not the session's nor the
    renderer's): the exported shaders' tests compile in a context of their own."""
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=430)
    except Exception as error:
        pytest.skip(f"no OpenGL 4.3 context through EGL: {error}")
    yield ctx
    ctx.release()


@pytest.fixture(autouse=True)
def _gl_error_free(request: pytest.FixtureRequest) -> Iterator[None]:
    """Around every GL test: no pending GL error before, none left behind after."""
    if request.node.get_closest_marker("gl") is None:
        yield
        return
    ctx: moderngl.Context = request.getfixturevalue("gl_context")
    assert ctx.error == "GL_NO_ERROR", "a GL error was pending before the test"
    yield
    assert ctx.error == "GL_NO_ERROR"


@pytest.fixture(scope="session")
def renderer(gl_context: moderngl.Context) -> Iterator[GpuRenderer]:
    """A renderer with the default settings (method "auto"), shared by the session."""
    instance = GpuRenderer(gl_context)
    yield instance
    instance.release()
