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
    """Around every GL test (marked ``gl`` or using the session context or renderer): the
    session context current and free of GL errors before; after, no GL error left in the
    context the test left current nor in the session context.

    moderngl issues GL calls to whichever context is current, and code under test may leave
    another one current (``designer.render``'s shared renderer, a CLI command's: by design,
    see designer.gpu.context); a later test that uses ``gl_context`` directly would then send
    its calls there (GL_INVALID_OPERATION on the session context's object names). Hence the
    session context is made current before each test, and errors are read in both.
    """
    uses_context = {"gl_context", "renderer"} & set(request.fixturenames)
    if request.node.get_closest_marker("gl") is None and not uses_context:
        yield
        return
    ctx: moderngl.Context = request.getfixturevalue("gl_context")
    ctx.__enter__()
    assert ctx.error == "GL_NO_ERROR", "a GL error was pending before the test"
    yield
    assert ctx.error == "GL_NO_ERROR", "a GL error left in the context the test left current"
    ctx.__enter__()
    assert ctx.error == "GL_NO_ERROR", "a GL error left in the session context"


@pytest.fixture(scope="session")
def renderer(gl_context: moderngl.Context) -> Iterator[GpuRenderer]:
    """A renderer with the default settings (method "auto"), shared by the session."""
    instance = GpuRenderer(gl_context)
    yield instance
    instance.release()
