"""Benchmark records: what a bench script measured, one JSON line per run in a results file.

Every script in ``bench/`` ends with one call of :func:`append_record`, which appends a line
to ``docs/benchmarks/results.jsonl`` (or to ``$GABOR_BENCH_RESULTS``, or to the ``path``
given). The documentation site's benchmarks page is rendered from that file, one table per
machine and date (``docs/_ext/gabor_benchmarks.py``, through :func:`read_records` and
:func:`benchmark_tables`), so a figure on the page is one that a script wrote, not one typed
by hand.

A record (one line; keys in this order, optional ones left out when empty)::

    {"script": "bench_reference.py",            # the script's file name
     "date": "2026-12-17", "time": "11:02:03Z", # UTC; "time" is optional
     "machine": {"cpu": "AMD EPYC", "cores": 2, # CPU model (null: not recorded), cores
                 "description": "..."},         # optional, e.g. "the 2-core development machine"
     "gl_renderer": "llvmpipe (LLVM 15.0.6, 256 bits)",   # GL_RENDERER where GL is used
     "load": [1.02, 1.1, 1.3],                  # load average (1, 5, 15 min) at the end
     "notes": "...",                            # conditions in words, optional
     "source": "...",                           # where a transcribed figure came from, optional
     "figures": [{"name": "isotropic 512^2", "value": 1.02, "unit": "Msamples/s"}, ...]}

A figure's ``value`` is a number, a list of numbers (one per run, shown ``a / b / c``) or
``{"low": a, "high": b}`` (a range as it was written down, shown ``a-b``).

The first records of the file were transcribed once from the figures the README gave before
issue 24 (their ``source`` says so; their date is that of the commit that wrote the figure
down); every later one is a script's own.

This module needs only the standard library (:func:`headless_gl_renderer` imports
``designer.gpu`` when called): the scripts import it as ``record`` (``bench/``
is their ``sys.path[0]``), the Sphinx extension and the tests load it from its file.
"""

from __future__ import annotations

import json
import os
import platform
import re
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "docs" / "benchmarks" / "results.jsonl"
"""The committed results file that the benchmarks page is rendered from."""

RESULTS_VARIABLE = "GABOR_BENCH_RESULTS"
"""Environment variable naming another results file (a scratch run that is not committed)."""

_DATE = re.compile(r"^\d{4}-\d{2}-\d{2}$")
_TIME = re.compile(r"^\d{2}:\d{2}:\d{2}Z$")


class RecordError(ValueError):
    """A results file with a line that is not a valid record: ``PATH:LINE: what is wrong``."""


@dataclass(frozen=True)
class Figure:
    """One measured figure.

    Attributes
    ----------
    name : str
        What was measured, e.g. ``"isotropic 512^2, GPU"``.
    value : float or list of float or dict
        A number; one number per run; or ``{"low": a, "high": b}``, a range.
    unit : str
        Its unit (``"Msamples/s"``, ``"s"``, ``"ms"``, ``"x"`` for a ratio, ``""``).
    """

    name: str
    value: float | list[float] | dict[str, float]
    unit: str

    def as_json(self) -> dict[str, Any]:
        """The figure as the record's JSON object."""
        return {"name": self.name, "value": self.value, "unit": self.unit}

    def shown(self) -> str:
        """The value as the page shows it (``1.02``, ``6.6-9.3``, ``4.8 / 6.4``)."""
        if isinstance(self.value, dict):
            return f"{_number(self.value['low'])}-{_number(self.value['high'])}"
        if isinstance(self.value, list):
            return " / ".join(_number(v) for v in self.value)
        return _number(self.value)


@dataclass(frozen=True)
class Record:
    """One run of one bench script, as read back from a results file.

    Attributes
    ----------
    script : str
        The script's file name, e.g. ``"bench_reference.py"``.
    date : str
        UTC date of the run, ``YYYY-MM-DD``.
    machine : dict
        ``cpu`` (str or None), ``cores`` (int or None), optional ``description`` (str).
    figures : list of Figure
        What the run measured, in the order printed.
    time : str or None
        UTC time of day, ``HH:MM:SSZ``.
    gl_renderer : str or None
        The OpenGL renderer string where the script used GL.
    load : list of float or None
        Load average (1, 5, 15 minutes) at the end of the run.
    notes : str or None
        Conditions in words.
    source : str or None
        Where a transcribed record's figures came from.
    line : int
        Line number in the results file (1-based; 0 for a record not read from a file).
    """

    script: str
    date: str
    machine: dict[str, Any]
    figures: list[Figure]
    time: str | None = None
    gl_renderer: str | None = None
    load: list[float] | None = None
    notes: str | None = None
    source: str | None = None
    line: int = 0

    def as_json(self) -> dict[str, Any]:
        """The record as one JSON object, optional keys left out when empty."""
        data: dict[str, Any] = {"script": self.script, "date": self.date}
        if self.time:
            data["time"] = self.time
        data["machine"] = self.machine
        for key in ("gl_renderer", "load", "notes", "source"):
            if getattr(self, key) is not None:
                data[key] = getattr(self, key)
        data["figures"] = [figure.as_json() for figure in self.figures]
        return data


def _number(value: float) -> str:
    return f"{value:g}"


def cpu_model() -> str | None:
    """The CPU's model name (``/proc/cpuinfo`` on Linux), or None where it cannot be read."""
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def this_machine(description: str | None = None) -> dict[str, Any]:
    """The machine running the script: CPU model and core count (and a description)."""
    machine: dict[str, Any] = {"cpu": cpu_model(), "cores": os.cpu_count()}
    if description:
        machine["description"] = description
    return machine


def machine_label(machine: dict[str, Any]) -> str:
    """The heading of a machine's tables: ``AMD EPYC, 2 cores``, or with a description
    ``the 2-core development machine (CPU model not recorded, 2 cores)``."""
    cpu = machine.get("cpu") or "CPU model not recorded"
    cores = machine.get("cores")
    label = f"{cpu}, {cores} cores" if cores else cpu
    if machine.get("description"):
        label = f"{machine['description']} ({label})"
    return str(label)


def headless_gl_renderer() -> str | None:
    """``GL_RENDERER`` of a headless context (``designer.gpu``), or None where none can be made.

    For scripts that render through ``designer.render`` and hold no context of their own.
    """
    try:
        from designer.gpu import create_headless_context

        ctx = create_headless_context()
    except Exception:  # no EGL, no OpenGL 4.3: the figures are the CPU's
        return None
    try:
        return str(ctx.info["GL_RENDERER"])
    finally:
        ctx.release()


def results_path(path: str | os.PathLike[str] | None = None) -> Path:
    """Where a record goes: ``path``, else ``$GABOR_BENCH_RESULTS``, else :data:`RESULTS`."""
    if path is not None:
        return Path(path)
    return Path(os.environ.get(RESULTS_VARIABLE) or RESULTS)


def append_record(
    script: str,
    figures: Iterable[Figure | tuple[str, float | list[float] | dict[str, float], str]],
    *,
    gl_renderer: str | None = None,
    notes: str | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Path:
    """Append one record of this run to the results file; return the file's path.

    Parameters
    ----------
    script : str
        The calling script, ``__file__`` or its name; only the file name is kept.
    figures : iterable of Figure or (name, value, unit)
        What the run measured. Numbers are kept to 4 significant digits.
    gl_renderer : str, optional
        ``ctx.info["GL_RENDERER"]`` where the script rendered with OpenGL.
    notes : str, optional
        Conditions in words (sizes, backend, ...).
    path : path-like, optional
        The results file (default: ``$GABOR_BENCH_RESULTS``, else
        ``docs/benchmarks/results.jsonl``); created with its folder when missing.

    Returns
    -------
    pathlib.Path
        The file the record was appended to.
    """
    now = time.gmtime()
    kept = [f if isinstance(f, Figure) else Figure(f[0], _rounded(f[1]), f[2]) for f in figures]
    try:
        load: list[float] | None = [round(v, 2) for v in os.getloadavg()]
    except OSError:
        load = None
    entry = Record(
        script=Path(script).name,
        date=time.strftime("%Y-%m-%d", now),
        time=time.strftime("%H:%M:%SZ", now),
        machine=this_machine(),
        gl_renderer=gl_renderer,
        load=load,
        notes=notes,
        figures=kept,
    )
    _check(entry.as_json(), "<new record>", 0)
    target = results_path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    with target.open("a", encoding="utf-8") as stream:
        stream.write(json.dumps(entry.as_json(), ensure_ascii=False) + "\n")
    print(f"record appended to {target}")
    return target


BACKEND_LABELS: dict[str, str] = {
    "binned": "GPU binned",
    "direct": "GPU direct",
    "cpu": "CPU reference",
}
"""How a ratio table names the renderer's methods and the numpy reference."""


def ratio_row(
    label: str,
    rates: dict[str, float],
    base: dict[str, float],
    baseline: str,
    unit: str,
) -> tuple[list[str], list[tuple[str, float, str]]]:
    """One row of a "rate and ratio to the baseline" table, and its figures for the record.

    Parameters
    ----------
    label : str
        The row's case (``"animated"``, ...).
    rates : dict of str to float
        Rate per backend key of :data:`BACKEND_LABELS`, in ``unit``.
    base : dict of str to float
        The baseline row's rates, same keys (measured in the same run).
    baseline : str
        The baseline row's label; that row records no ratio figure.
    unit : str
        ``"frames/s"``, ``"Msamples/s"``, ...

    Returns
    -------
    cells : list of str
        ``label`` then rate and ``ratio x`` per backend.
    figures : list of (str, float, str)
        ``"<label>, <backend>"`` in ``unit`` and ``"<label> / <baseline>, <backend>"`` in x.
    """
    cells = [label]
    figures: list[tuple[str, float, str]] = []
    for key, rate in rates.items():
        where = BACKEND_LABELS[key]
        cells += [f"{rate:.2f}", f"{rate / base[key]:.2f}x"]
        figures.append((f"{label}, {where}", rate, unit))
        if label != baseline:
            figures.append((f"{label} / {baseline}, {where}", rate / base[key], "x"))
    return cells, figures


def _rounded(value: Any) -> Any:
    if isinstance(value, dict):
        return {key: _rounded(v) for key, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    return float(f"{float(value):.4g}")


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _check(data: Any, path: str, line: int) -> Record:
    """The record of one parsed line; :class:`RecordError` naming ``path:line`` if invalid."""

    def fail(message: str) -> RecordError:
        return RecordError(f"{path}:{line}: {message}")

    if not isinstance(data, dict):
        raise fail(f"a record is a JSON object, not {type(data).__name__}")
    for key, kind in (("script", str), ("date", str), ("machine", dict), ("figures", list)):
        if key not in data:
            raise fail(f"missing key {key!r}")
        if not isinstance(data[key], kind):
            raise fail(f"{key!r} must be a {kind.__name__}")
    if not _DATE.match(data["date"]):
        raise fail(f"date {data['date']!r} is not YYYY-MM-DD")
    if data.get("time") is not None and not _TIME.match(str(data["time"])):
        raise fail(f"time {data['time']!r} is not HH:MM:SSZ")
    machine = data["machine"]
    if machine.get("cpu") is not None and not isinstance(machine["cpu"], str):
        raise fail("machine.cpu must be a string or null")
    cores = machine.get("cores")
    if cores is not None and (not isinstance(cores, int) or cores < 1):
        raise fail(f"machine.cores {cores!r} must be a positive integer or null")
    load = data.get("load")
    if load is not None and not (isinstance(load, list) and all(map(_is_number, load))):
        raise fail("load must be a list of numbers")
    if not data["figures"]:
        raise fail("a record has at least one figure")
    figures = []
    for index, figure in enumerate(data["figures"]):
        where = f"figures[{index}]"
        if not isinstance(figure, dict) or not {"name", "value", "unit"} <= set(figure):
            raise fail(f"{where} must be an object with name, value and unit")
        if not isinstance(figure["name"], str) or not isinstance(figure["unit"], str):
            raise fail(f"{where}: name and unit must be strings")
        value = figure["value"]
        valid = (
            _is_number(value)
            or (isinstance(value, list) and len(value) >= 2 and all(map(_is_number, value)))
            or (
                isinstance(value, dict)
                and set(value) == {"low", "high"}
                and all(map(_is_number, value.values()))
            )
        )
        if not valid:
            raise fail(
                f"{where} ({figure['name']!r}): value {value!r} must be a number, a list of "
                "numbers or {\"low\": a, \"high\": b}"
            )
        figures.append(Figure(figure["name"], value, figure["unit"]))
    optional = {key: data.get(key) for key in ("time", "gl_renderer", "notes", "source")}
    for key, value in optional.items():
        if value is not None and not isinstance(value, str):
            raise fail(f"{key!r} must be a string")
    return Record(
        script=data["script"],
        date=data["date"],
        machine=machine,
        figures=figures,
        load=load,
        line=line,
        **optional,
    )


def read_records(path: str | os.PathLike[str] | None = None) -> list[Record]:
    """Every record of a results file, in file order (blank lines are skipped).

    Parameters
    ----------
    path : path-like, optional
        The results file (default as for :func:`append_record`).

    Returns
    -------
    list of Record
        The records, each with its line number.

    Raises
    ------
    RecordError
        On the first line that is not JSON or not a valid record, as ``PATH:LINE: reason``.
    """
    source = results_path(path)
    records = []
    for number, text in enumerate(source.read_text(encoding="utf-8").splitlines(), start=1):
        if not text.strip():
            continue
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise RecordError(f"{source}:{number}: not JSON: {error.msg}") from None
        records.append(_check(data, str(source), number))
    return records


@dataclass
class BenchmarkTable:
    """The figures of one machine on one date, in the order of the records.

    Attributes
    ----------
    machine : str
        The machine's label (:func:`machine_label`).
    date : str
        ``YYYY-MM-DD``.
    records : list of Record
        The runs of that machine on that date, in file order.
    """

    machine: str
    date: str
    records: list[Record] = field(default_factory=list)

    @property
    def key(self) -> str:
        """An id for the table: ``<date>-<machine>`` in lower case, other than [a-z0-9] as -."""
        return re.sub(r"[^a-z0-9]+", "-", f"{self.date} {self.machine}".lower()).strip("-")

    def rows(self) -> list[tuple[str, str, str, str, str]]:
        """(script, figure, value, unit, conditions) per figure; script and conditions on the
        first row of each record only."""
        out = []
        for entry in self.records:
            for index, figure in enumerate(entry.figures):
                first = index == 0
                out.append(
                    (
                        entry.script if first else "",
                        figure.name,
                        figure.shown(),
                        figure.unit,
                        conditions(entry) if first else "",
                    )
                )
        return out


def conditions(entry: Record) -> str:
    """The run's conditions in one cell: time, GL renderer, load, notes, source."""
    parts = []
    if entry.time:
        parts.append(f"{entry.time[:5]} UTC")
    if entry.gl_renderer:
        parts.append(f"GL: {entry.gl_renderer}")
    if entry.load:
        parts.append("load " + " / ".join(f"{v:g}" for v in entry.load))
    if entry.notes:
        parts.append(entry.notes)
    if entry.source:
        parts.append(f"source: {entry.source}")
    return "; ".join(parts)


def benchmark_tables(records: Sequence[Record]) -> list[BenchmarkTable]:
    """One table per machine and date: newest date first, machines in order of appearance.

    Parameters
    ----------
    records : sequence of Record
        As :func:`read_records` returns them.

    Returns
    -------
    list of BenchmarkTable
        Sorted by date (newest first); within a date by the first appearance of the machine.
    """
    tables: dict[tuple[str, str], BenchmarkTable] = {}
    for entry in records:
        label = machine_label(entry.machine)
        table = tables.setdefault((entry.date, label), BenchmarkTable(label, entry.date))
        table.records.append(entry)
    ordered = list(tables.values())
    ordered.sort(key=lambda table: table.date, reverse=True)  # stable: appearance within a date
    return ordered
