"""The build: plan, render (serially or in a process pool), contact sheet, page, summary."""

from __future__ import annotations

import dataclasses
import os
import sys
import time
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..atomic import write_text
from ..scaleout import connect, cpu_count, quiet_dask_logs, run_tasks, worker_count
from .page import render_index
from .plan import (
    CONTACT_SHEET,
    EXIT_BAD_INPUT,
    EXIT_RENDER_FAILED,
    INDEX_HTML,
    MAX_SIZE,
    MIN_SIZE,
    cache_key,
    canonical_json,
    load_entries,
    one_line,
    preset_files,
)
from .results import GalleryResult, PresetResult
from .sheet import read_rgb, write_contact_sheet
from .tasks import (
    Outcome,
    Task,
    cached_outcome,
    local_from_record,
    render_task,
    resolve_backend,
)

if TYPE_CHECKING:
    from distributed import Client
    from rich.console import Console


class OutputUnwritable(OSError):
    """The gallery's output cannot be written (full disk, read-only folder): one line."""


def _job_count(jobs: int, pending: int) -> int:
    if jobs < 0:
        raise ValueError(f"jobs: {jobs} is out of range; allowed: >= 0 (0: one per CPU core)")
    wanted = cpu_count() if jobs == 0 else jobs
    return max(1, min(wanted, pending))


def build_gallery(
    inputs: Sequence[Path],
    out_dir: Path,
    size: int = 512,
    jobs: int = 1,
    force: bool = False,
    backend: str = "auto",
    progress: bool = True,
    *,
    console: Console | None = None,
    antialias: bool = False,
    scheduler: str | None = None,
) -> GalleryResult:
    """Render presets into a gallery: images, spectra, specs, a contact sheet and a web page.

    See the module docstring for the layout of ``out_dir``, the cache and the exit statuses.

    Parameters
    ----------
    inputs : sequence of Path
        Preset files, or directories whose ``*.json`` files are taken (sorted, not recursive).
    out_dir : Path
        Output directory (created if needed).
    size : int
        Longer side of each render, pixels (16 to 8192).
    jobs : int
        Worker processes for the renders; 1 renders in this process, 0 uses one per CPU core.
    force : bool
        Render every preset again even when its outputs are up to date.
    backend : {"auto", "gpu", "cpu"}
        As in :func:`designer.render`; "auto" falls back to the CPU with one RuntimeWarning.
    progress : bool
        Show a progress bar over the presets, report failures as they happen and print a
        summary table at the end (on ``console``).
    console : rich.console.Console, optional
        Where progress and the summary go; default a console on stderr for the bar and
        failures and stdout for the table.
    antialias : bool
        Render with the analytic pixel filter (as :func:`designer.render`); the spectra are
        then scored against the filtered theory. Part of the cache key.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://HOST:8786``): the presets render on its workers
        (``jobs`` is then ignored), each resolving backend "auto" itself, and write their files
        into ``out_dir``, which must be the same path on every worker (:mod:`designer.scaleout`).
        Same files, same cache as a local build.

    Returns
    -------
    GalleryResult
        Per-preset statuses; ``exit_status`` is 0, 1 (a render failed) or 2 (invalid input).

    Raises
    ------
    ValueError
        If ``size``, ``jobs`` or ``backend`` is out of range, or ``inputs`` names no preset.
    designer.scaleout.SchedulerUnreachable
        (a ValueError) If no scheduler answers at ``scheduler``; nothing is written then.
    designer.BackendUnavailable
        If ``backend="gpu"`` and no GPU context can be made.
    """

    started = time.perf_counter()
    if isinstance(size, bool) or not isinstance(size, int) or not MIN_SIZE <= size <= MAX_SIZE:
        raise ValueError(f"size: {size!r} is out of range; allowed: {MIN_SIZE} to {MAX_SIZE}")
    if backend not in ("auto", "gpu", "cpu"):
        raise ValueError(f"backend: {backend!r} is not allowed; expected 'auto', 'gpu' or 'cpu'")
    if jobs < 0:
        raise ValueError(f"jobs: {jobs} is out of range; allowed: >= 0 (0: one per CPU core)")
    files = preset_files(inputs)
    if not files:
        shown = ", ".join(str(item) for item in inputs) or "(nothing)"
        raise ValueError(f"no presets found in {shown}")
    client = connect(scheduler) if scheduler is not None else None  # before anything is written
    try:
        return _build(
            files,
            Path(out_dir),
            size,
            jobs,
            force,
            backend,
            progress,
            console,
            antialias,
            client,
            started,
        )
    finally:
        if client is not None:
            client.close()


def _build(
    files: list[Path],
    out: Path,
    size: int,
    jobs: int,
    force: bool,
    backend: str,
    progress: bool,
    console: Console | None,
    antialias: bool,
    client: Client | None,
    started: float,
) -> GalleryResult:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn

    from ..progress import progress_bar

    out.mkdir(parents=True, exist_ok=True)
    err_console = console or Console(stderr=True)
    out_console = console or Console()

    entries = load_entries(files)
    results: dict[int, PresetResult] = {}
    tasks: list[Task] = []
    for entry in entries:
        if entry.spec is None:
            results[entry.index] = PresetResult(
                entry.name, entry.source, "failed", failure="invalid", error=entry.error
            )
            continue
        task = Task(
            index=entry.index,
            name=entry.name,
            spec_json=canonical_json(entry.spec),
            source=str(entry.source),
            directory=str((out / entry.name).resolve()),  # the same path on every worker
            size=size,
            backend=backend,
            key=cache_key(entry.spec, size, antialias),
            antialias=antialias,
        )
        record = None if force else cached_outcome(task)
        if record is not None:
            results[entry.index] = PresetResult(
                entry.name,
                entry.source,
                "cached",
                fidelity=float(record["fidelity"]),
                spec=entry.spec,
                width=int(record.get("width", 0)),
                height=int(record.get("height", 0)),
                backend=str(record.get("backend")),
                local=local_from_record(record),
            )
        else:
            tasks.append(task)

    notes: list[str] = []
    used_backend = backend
    cached_backends = {result.backend for result in results.values() if result.status == "cached"}
    if backend == "auto" and len(cached_backends) == 1:
        used_backend = str(cached_backends.pop())
    if tasks and client is None:  # on a cluster each worker resolves "auto" itself
        used_backend, note = resolve_backend(backend)
        if note is not None:
            notes.append(note)
            warnings.warn(note, RuntimeWarning, stacklevel=2)
        tasks = [dataclasses.replace(task, backend=used_backend) for task in tasks]
    workers = _job_count(jobs, len(tasks)) if tasks else 1
    if client is not None:
        workers = worker_count(client, jobs)

    for entry in entries:
        if entry.error is not None and progress:
            err_console.print(
                f"invalid preset: {entry.error}", markup=False, highlight=False, soft_wrap=True
            )

    def finish(task: Task, outcome: Outcome) -> None:
        spec = entries[task.index].spec
        if outcome.error is None:
            results[task.index] = PresetResult(
                task.name,
                Path(task.source),
                "rendered",
                seconds=outcome.seconds,
                fidelity=outcome.fidelity,
                spec=spec,
                width=outcome.width,
                height=outcome.height,
                backend=outcome.backend or task.backend,
                local=outcome.local,
            )
        else:
            results[task.index] = PresetResult(
                task.name,
                Path(task.source),
                "failed",
                seconds=outcome.seconds,
                failure="render",
                error=outcome.error,
                spec=spec,
                backend=outcome.backend or task.backend,
            )
            if progress:
                err_console.print(
                    f"render failed: {task.name} ({task.source}): {outcome.error}",
                    markup=False,
                    highlight=False,
                    soft_wrap=True,
                )

    columns = (
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
    )
    with progress_bar(*columns, console=err_console, disable=not progress) as bar:
        where = (
            f"cluster, {workers} worker thread{'s' * (workers > 1)}"
            if client
            else (f"{used_backend}, {workers} job{'s' * (workers > 1)}")
        )
        bar_task = bar.add_task(f"gallery ({where})", total=len(entries))
        bar.advance(bar_task, len(entries) - len(tasks))
        for position, outcome, error in run_tasks(
            render_task,
            [(task,) for task in tasks],
            jobs=workers,
            client=client,
            names=[f"gallery-{task.name}" for task in tasks],
        ):
            task = tasks[position]
            if outcome is not None and outcome.output_error is not None:
                raise OutputUnwritable(outcome.output_error)  # the queued tasks are cancelled
            if error is not None:  # the worker died (or the cluster gave up on it)
                outcome = Outcome(
                    task.index,
                    0.0,
                    error=one_line(f"worker failed: {type(error).__name__}: {error}"),
                )
            finish(task, outcome)
            bar.update(bar_task, description=f"rendered {task.name}")
            bar.advance(bar_task)
        bar.update(bar_task, description="writing contact sheet and page")
        ordered, sheet = _write_sheet(out, [results[i] for i in range(len(entries))], size)
        index_path = out / INDEX_HTML
        write_text(index_path, render_index(ordered, size, sheet is not None, used_backend))
        bar.update(bar_task, description="gallery done")

    if client is not None:
        rendered = sorted(
            {r.backend for r in results.values() if r.status != "cached" and r.backend}
        )
        if rendered:
            used_backend = "+".join(rendered)
    result = GalleryResult(
        out_dir=out,
        presets=ordered,
        index_html=index_path,
        contact_sheet=sheet,
        backend=used_backend,
        seconds=time.perf_counter() - started,
        jobs=workers,
        notes=tuple(notes),
    )
    if progress:
        out_console.print(result.summary_table())
    return result


def _write_sheet(
    out: Path, presets: Sequence[PresetResult], size: int
) -> tuple[tuple[PresetResult, ...], Path | None]:
    """Write the contact sheet of the successful presets.

    A preset whose PNG cannot be read back (damaged since it was cached) becomes a render
    failure, and its key is removed so that the next build renders it. Returns the (possibly
    updated) presets and the sheet's path (None, and any old sheet removed, when no preset
    succeeded).
    """
    from ..imageio import ImageIOError

    path = out / CONTACT_SHEET
    updated: list[PresetResult] = []
    tiles: list[tuple[str, NDArray[np.float32]]] = []
    for preset in presets:
        if preset.ok:
            try:
                files = preset.files(out)
                tiles.append((preset.name, read_rgb(files.get("tiled", files["png"]))))
            except (ImageIOError, OSError, ValueError) as error:
                preset.files(out)["key"].unlink(missing_ok=True)  # render it next time
                preset = dataclasses.replace(
                    preset, status="failed", failure="render", error=one_line(str(error))
                )
        updated.append(preset)
    if not tiles:
        path.unlink(missing_ok=True)
        return tuple(updated), None
    write_contact_sheet(path, tiles, size)
    return tuple(updated), path


def gallery_command(
    inputs: Sequence[Path],
    out_dir: Path,
    size: int,
    jobs: int,
    force: bool,
    backend: str,
    antialias: bool = False,
    scheduler: str | None = None,
) -> int:
    """``gabor-designer gallery``: build a gallery and return the exit status.

    Parameters
    ----------
    inputs, out_dir, size, jobs, force, backend, antialias, scheduler
        As in :func:`build_gallery` (progress bar and summary table shown).

    Returns
    -------
    int
        0 when every preset rendered or was up to date; 1 when a preset failed to render (or
        the GPU was asked for and is unavailable); 2 when a preset is invalid input (missing
        file, bad JSON, invalid spec), no presets were found, an option is out of range, or
        the output cannot be written (read-only folder, full disk: the run stops there).
        Errors are one line on stderr.
    """
    from rich.console import Console

    from ..api import BackendUnavailable

    stderr = Console(stderr=True)
    if scheduler is not None:
        quiet_dask_logs()  # a lost scheduler is one line (SchedulerLost), not Dask's tracebacks
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # the fallback note is printed
            result = build_gallery(
                inputs,
                out_dir,
                size=size,
                jobs=jobs,
                force=force,
                backend=backend,
                antialias=antialias,
                scheduler=scheduler,
            )
    except ValueError as error:
        stderr.print(
            f"error: {one_line(str(error))}", markup=False, highlight=False, soft_wrap=True
        )
        return EXIT_BAD_INPUT
    except BackendUnavailable as error:
        stderr.print(
            f"error: {one_line(str(error))}", markup=False, highlight=False, soft_wrap=True
        )
        return EXIT_RENDER_FAILED
    except OSError as error:  # the output folder cannot be made or written: a bad -o
        if error.filename is not None and error.strerror:
            text = f"{os.fsdecode(error.filename)}: {error.strerror}"
        else:
            text = str(error)
        stderr.print(f"error: {one_line(text)}", markup=False, highlight=False, soft_wrap=True)
        return EXIT_BAD_INPUT
    for note in result.notes:
        stderr.print(f"note: {note}", markup=False, highlight=False, soft_wrap=True)
    counts = {status: len(result.by_status(status)) for status in ("rendered", "cached", "failed")}
    print(
        f"wrote {result.index_html} ({counts['rendered']} rendered, {counts['cached']} cached, "
        f"{counts['failed']} failed) in {result.seconds:.1f} s",
        file=sys.stdout,
    )
    return result.exit_status
