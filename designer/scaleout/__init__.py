"""Scale-out: batch work on a local process pool or on a Dask distributed cluster.

Contract (section *Scale-out*): the batch commands, ``gallery``, ``bake`` of many specs and
``render`` of one large image in tiles, run on a local process pool by default and on a Dask
distributed cluster when given ``--scheduler ADDRESS`` (or ``DASK_SCHEDULER_ADDRESS``).
Results are identical bit for bit whichever runs them; a lost worker's tasks are retried; an
unreachable scheduler is a one-line error, exit 2.

How
---
Every task is a module-level function of picklable arguments (a spec as its JSON), so the same
task runs in this process, in a ``spawn``-ed pool process or on a Dask worker
(:func:`~designer.scaleout.executor.run_tasks`). Each task resolves backend "auto" in the
process that runs it (its GPU when it can make an OpenGL 4.3 context, else the CPU reference),
and writes its files atomically (temporary file, then rename), so a worker killed mid-task
leaves nothing half-written and the retried task writes the same bytes. Files are written by
the workers into the output folder, which must therefore be the same path on every worker
(one machine, or a shared file system); a tiled render's tiles instead come back to the client,
which writes the EXR.

Modules
-------
:mod:`~designer.scaleout.executor` (connecting, running tasks, cancelling),
:mod:`~designer.scaleout.tiles` (one image in tiles into tiled EXRs),
:mod:`~designer.scaleout.bakes` (one texture-set bake as a task).
"""

from __future__ import annotations

from .bakes import BakeOutcome, BakeRequest, bake_one
from .executor import (
    RETRIES,
    SCHEDULER_VARIABLE,
    SchedulerLost,
    SchedulerUnreachable,
    connect,
    cpu_count,
    quiet_dask_logs,
    run_tasks,
    scheduler_address,
    worker_count,
)
from .tiles import (
    DEFAULT_TILE,
    EXR_TILE,
    TiledRender,
    TileRequest,
    check_tile,
    pending_tiles,
    render_tile,
    render_tiled,
    tile_grid,
)

__all__ = [
    "DEFAULT_TILE",
    "EXR_TILE",
    "RETRIES",
    "SCHEDULER_VARIABLE",
    "BakeOutcome",
    "BakeRequest",
    "SchedulerLost",
    "SchedulerUnreachable",
    "TileRequest",
    "TiledRender",
    "bake_one",
    "check_tile",
    "connect",
    "cpu_count",
    "pending_tiles",
    "quiet_dask_logs",
    "render_tile",
    "render_tiled",
    "run_tasks",
    "scheduler_address",
    "tile_grid",
    "worker_count",
]
