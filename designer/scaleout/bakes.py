"""Baking many specs' texture sets, here, on a local process pool or on a Dask cluster."""

from __future__ import annotations

import time
import traceback
import warnings
from dataclasses import dataclass

__all__ = ["BakeOutcome", "BakeRequest", "bake_one"]


@dataclass(frozen=True)
class BakeRequest:
    """One texture set to bake (picklable: it travels to the worker).

    Attributes
    ----------
    spec_json : str
        The effective spec (``--seed`` folded in), as :func:`designer.spec.dumps_spec` writes.
    source : str
        The spec file, for messages.
    directory : str
        Absolute output folder (shared by every task; file names start with the spec's name).
    width, height : int
        Texture size, pixels.
    tile, normal, backend, antialias, displace
        As :func:`designer.bake` takes them; backend "auto" is resolved by the process that
        bakes (its GPU when it can make a context, else the CPU).
    """

    spec_json: str
    source: str
    directory: str
    width: int
    height: int
    tile: bool = True
    normal: str = "opengl"
    backend: str = "auto"
    antialias: bool = False
    displace: int | None = None


@dataclass(frozen=True)
class BakeOutcome:
    """What one bake did: its files (role to path) or its one-line error."""

    files: dict[str, str]
    backend: str
    seconds: float
    error: str | None = None
    detail: str | None = None


def bake_one(request: BakeRequest) -> BakeOutcome:
    """Bake one texture set in this process; never raises (errors come back in the outcome).

    Parameters
    ----------
    request : BakeRequest

    Returns
    -------
    BakeOutcome
    """
    from .. import api
    from ..baking import bake
    from ..spec import parse_spec

    start = time.perf_counter()
    backend = request.backend
    try:
        if backend == "auto":
            try:
                api.shared_gpu_renderer()
                backend = "gpu"
            except api.BackendUnavailable:
                backend = "cpu"
        spec = parse_spec(request.spec_json, source=request.source)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            result = bake(
                spec,
                request.directory,
                (request.width, request.height),
                tile=request.tile,
                normal=request.normal,  # type: ignore[arg-type]
                backend=backend,  # type: ignore[arg-type]
                antialias=request.antialias,
                displace=request.displace,
            )
    except Exception as error:  # one failing spec must not stop the others
        message = " ".join(f"{type(error).__name__}: {error}".split())
        return BakeOutcome(
            {}, backend, time.perf_counter() - start, message, traceback.format_exc()
        )
    files = {role: str(path) for role, path in result.files.items()}
    return BakeOutcome(files, backend, time.perf_counter() - start)
