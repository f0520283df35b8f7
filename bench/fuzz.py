"""Fuzz the readers of outside input: hostile files fed at scale, every failure kept.

Five kinds of input, each fed to its reader in-process (fast), in a worker subprocess that
bounds memory (``RLIMIT_AS``) and time (a per-case CPU-time alarm, and a wall-clock watchdog
that kills a worker stuck in C code or blocked):

==========  ==========================================================  ==================
kind        reader (entry point)                                         refusal accepted
==========  ==========================================================  ==================
spec        ``designer.spec.load_spec``; every 10th case also the CLI    ``SpecError``;
            ``validate`` in-process                                      CLI exit 2
obj         ``designer.material.meshes.load_obj``                        ``MeshError``
exemplar    ``designer.fit.load_exemplar``                               ``FitError``,
                                                                         ``ImageIOError``
metadata    the CLI ``render --from IMAGE`` in-process, up to the        CLI exit 2
            renderer (stubbed: it checks the size it is asked for)
state       the GUI's state files: ``read_state_file``,                  none (a damaged
            ``read_recovery``, ``find_recovery``, ``read_recent``,       state file is
            ``add_recent``, ``read_last_folders``, ``start_folder``,     ignored)
            ``remember_folder``
==========  ==========================================================  ==================

The accepted refusals are what each reader's docstring promises: ``load_spec`` raises
:class:`~designer.spec.SpecError` for every problem; ``load_obj`` raises
:class:`~designer.material.meshes.MeshError`; ``load_exemplar`` raises
:class:`~designer.fit.FitError` for an unusable image and
:class:`~designer.imageio.ImageIOError` for an unreadable file; the CLI turns bad input into
one line on stderr and exit 2 (anything else, ``error: unexpected ...`` and exit 1, is a
crash); the GUI's state readers return "nothing" for a damaged file and raise nothing. A
refusal must also keep its form: one line (no newline in ``str(error)``) naming the file.

A failure is one of

- ``crash``: any other exception (a warning counts, as under ``pytest``'s
  ``filterwarnings = error``), a CLI exit status other than 0 and 2, or a dead worker
  (signal);
- ``contract``: an accepted refusal that is not one line naming the file, or a result that
  breaks the reader's promise (a mesh outside the unit sphere or not finite, an exemplar
  that is not finite, a render asked for a side outside 1 to 16384 pixels);
- ``hang``: a case over ``--time-bound`` seconds of the worker's CPU time (``ITIMER_PROF``:
  other load on the machine does not count; a case over it is re-run once), or a worker that
  stops reporting for 10 times that long plus 30 s of wall time (blocked, not computing);
- ``memory``: a :class:`MemoryError` under the worker's ``--memory-bound`` address space.

The inputs are generated with Hypothesis (generation only: it explores, the runner records
every failure and goes on): structure-aware mutation of valid files (the presets, a valid
OBJ, PNG/EXR/TIFF/JPEG images written through OpenImageIO, valid state files) and random
bytes. Failures are grouped by signature (failure class, exception type and the innermost
``designer`` frame); the first input of each is minimised (delta debugging on its bytes,
keeping the signature) and written to ``--out`` (default ``out/fuzz``) with its traceback.

Usage::

    python bench/fuzz.py                      # every kind, 100000 cases each
    python bench/fuzz.py --kind obj --cases 10000 --seed 3
    nice -n 10 python bench/fuzz.py --kind spec --cases 100000 --out out/fuzz

Exit status 1 when any failure was found. ``tests/test_fuzz.py`` runs a fixed-seed sample of
every kind in-process (:func:`run_cases`) and keeps each reproducer found as a regression test.
"""

from __future__ import annotations

import argparse
import atexit
import collections
import contextlib
import functools
import io
import json
import math
import os
import queue
import re
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import traceback
import warnings
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parent.parent
PRESETS = ROOT / "presets"
KINDS = ("spec", "obj", "exemplar", "metadata", "state")
DEFAULT_TIME_BOUND = 2.0
"""Seconds of CPU time one case may take."""
DEFAULT_MEMORY_BOUND = 2 << 30
"""Bytes of address space a worker may map (``RLIMIT_AS``); about 0.45 GiB is imports."""
MAX_SIDE = 16384
"""Largest render side the CLI accepts (``designer.cli.base.MAX_SIDE``), pixels."""


# --------------------------------------------------------------------------------------------
# Cases and outcomes


@dataclass(frozen=True)
class Case:
    """One input: the bytes of a file, the file's name, and which reader path it takes.

    Attributes
    ----------
    name : str
        File name (its extension picks the format), e.g. ``"case.json"``.
    data : bytes
        The file's contents.
    variant : str
        Which reader: ``""`` (the kind's only one), ``"cli"`` (spec through ``validate``), or
        the state file (``"recovery"``, ``"recent"``, ``"browser"``).
    """

    name: str
    data: bytes
    variant: str = ""


@dataclass(frozen=True)
class Failure:
    """What went wrong with one case.

    Attributes
    ----------
    category : {"crash", "contract", "hang", "memory"}
    signature : str
        ``category: ExceptionType at file:line`` (the innermost ``designer`` frame, else the
        innermost frame): failures with one signature are one bug.
    message : str
        The exception's text or the broken promise.
    details : str
        The traceback (or CLI output).
    """

    category: str
    signature: str
    message: str
    details: str = ""


class CaseTimeout(BaseException):
    """Raised by the alarm in a case that runs over the time bound (a BaseException, so no
    reader's ``except Exception`` swallows it)."""


class Broken(Exception):
    """A reader's promise broken without an exception (a contract failure).

    Parameters
    ----------
    message : str
        What was broken, with the details.
    key : str
        What was broken, without the details (the failure's signature).
    """

    def __init__(self, message: str, key: str) -> None:
        super().__init__(message)
        self.key = key


def _shape_of(text: str, path: str) -> str:
    """``text`` with the case's path and the numbers and quoted values blanked out: refusals
    of one form share it."""
    text = text.replace(path, "FILE")
    text = re.sub(r"'[^']*'|\"[^\"]*\"", "'…'", text)
    return re.sub(r"\d+(\.\d+)?", "#", text)[:80]


def _innermost(tb: Any) -> str:
    frames = traceback.extract_tb(tb)
    ours = [f for f in frames if "/designer/" in f.filename.replace(os.sep, "/")]
    frame = (ours or frames or [None])[-1]
    if frame is None:
        return "?"
    path = frame.filename.replace(os.sep, "/")
    short = path.split("/designer/", 1)[1] if "/designer/" in path else os.path.basename(path)
    prefix = "designer/" if "/designer/" in path else ""
    return f"{prefix}{short}:{frame.lineno}"


def _failure_of(category: str, error: BaseException) -> Failure:
    details = "".join(traceback.format_exception(type(error), error, error.__traceback__))
    if isinstance(error, Broken):
        return Failure(category, f"{category}: {error.key}", str(error), details)
    where = _innermost(error.__traceback__)
    return Failure(category, f"{category}: {type(error).__name__} at {where}", str(error), details)


def _one_line_naming(error: BaseException, path: str) -> None:
    text = str(error)
    if "\n" in text or "\r" in text:
        key = f"{type(error).__name__} not one line at {_innermost(error.__traceback__)}"
        raise Broken(f"refusal is not one line: {text!r}", key)
    if path not in text:
        key = f"{type(error).__name__} does not name the file: {_shape_of(text, path)}"
        raise Broken(f"refusal does not name the file: {text!r}", key)


# --------------------------------------------------------------------------------------------
# Readers


class Targets:
    """The readers under test, set up once per process in ``workdir``."""

    def __init__(self, workdir: Path) -> None:
        self.workdir = workdir
        self.state_dir = workdir / "state"
        self.state_dir.mkdir(parents=True, exist_ok=True)
        os.environ["GABOR_DESIGNER_STATE_DIR"] = str(self.state_dir)
        import OpenImageIO as oiio

        oiio.attribute("threads", 1)
        self.asked_sizes: list[tuple[int, int]] = []
        self.command: Any = None

    def warm_up(self, kind: str) -> None:
        """Run the reader of ``kind`` once on a valid input, outside the time bound: the first
        case pays for imports (scipy, skimage, typer), and an import cut short by the alarm
        would leave a half-imported module behind."""
        pixels = np.random.default_rng(0).random((64, 64, 3))
        valid = {
            "spec": Case("case.json", (PRESETS / "default.json").read_bytes(), "cli"),
            "obj": Case("case.obj", VALID_OBJ),
            "exemplar": Case("case.png", write_test_image(_scratch / "w.png", pixels, "uint8")),
            "metadata": Case("case.png", _valid_metadata_image()),
            "state": Case("recovery.json", b"{}", "recovery"),
        }[kind]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with contextlib.suppress(Exception):
                self.run(kind, valid)

    # The path a case's file is written to (the watchdog reads its age).
    def case_path(self, case: Case) -> Path:
        if case.variant in ("recovery", "recent", "browser"):
            return self.state_dir / f"{case.variant}.json"
        return self.workdir / case.name

    def run(self, kind: str, case: Case) -> None:
        """Feed ``case`` to the reader of ``kind``; raise on a failure (see module doc)."""
        path = self.case_path(case)
        path.write_bytes(case.data)
        getattr(self, f"_{kind}")(case, str(path))

    def _spec(self, case: Case, path: str) -> None:
        from designer.spec import SpecError, load_spec

        try:
            load_spec(path)
        except SpecError as error:
            _one_line_naming(error, path)
        if case.variant == "cli":
            self._cli(["validate", path], path, lines="any")

    def _obj(self, case: Case, path: str) -> None:
        from designer.material.meshes import MeshError, load_obj

        try:
            mesh = load_obj(path)
        except MeshError as error:
            _one_line_naming(error, path)
            return
        arrays = [mesh.positions, mesh.normals, mesh.uvs, mesh.dpdu, mesh.dpdv]
        if not all(np.all(np.isfinite(a)) for a in arrays):
            raise Broken(
                "mesh has non-finite positions, normals, uvs or tangents", "mesh not finite"
            )
        radius = float(np.max(np.linalg.norm(mesh.positions.astype(np.float64), axis=1)))
        if radius > 1.0 + 1e-5:
            message = f"mesh reaches radius {radius}; promised within the unit sphere"
            raise Broken(message, "mesh outside the unit sphere")
        if not all(math.isfinite(e) and e > 0 for e in mesh.uv_extent):
            message = f"uv_extent {mesh.uv_extent} is not positive and finite"
            raise Broken(message, "uv_extent not positive")

    def _exemplar(self, case: Case, path: str) -> None:
        from designer.fit import FitError, load_exemplar
        from designer.imageio import ImageIOError

        try:
            exemplar = load_exemplar(path)
        except (FitError, ImageIOError) as error:
            _one_line_naming(error, path)
            return
        if not np.all(np.isfinite(exemplar.grey)) or not np.all(np.isfinite(exemplar.colours)):
            raise Broken("exemplar has non-finite pixels", "exemplar not finite")

    def _metadata(self, case: Case, path: str) -> None:
        outputs = [str(self.workdir / "out.png"), str(self.workdir / "out.exr")]
        self.asked_sizes.clear()
        with self._stub_renderer():
            code = self._cli(
                ["render", "--from", path, "-o", outputs[0], "-o", outputs[1]], path, lines="one"
            )
        if code == 0:
            for width, height in self.asked_sizes:
                if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
                    message = f"render asked for {width}x{height}; allowed: 1 to {MAX_SIDE}"
                    raise Broken(message, "render size out of range")

    @contextlib.contextmanager
    def _stub_renderer(self) -> Iterator[None]:
        """The CLI's renderer replaced by one that records the size asked for and, within
        bounds, returns zeros of that size (the reading is under test, not the renderer)."""
        module = sys.modules.get("designer.cli.render")
        if module is None:
            import designer.cli  # noqa: F401  (registers the commands)

            module = sys.modules["designer.cli.render"]
        original = module.render_for_cli

        def stub(spec: Any, width: int, height: int, *args: Any) -> tuple[Any, float]:
            self.asked_sizes.append((width, height))
            if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
                message = f"render asked for {width}x{height}; allowed: 1 to {MAX_SIDE}"
                raise Broken(message, "render size out of range")
            rendered = args[3] if len(args) > 3 else None
            shape = (height, width) if rendered is None else (height, width, len(rendered))
            return np.zeros(shape, dtype=np.float32), 0.0

        module.render_for_cli = stub
        try:
            yield
        finally:
            module.render_for_cli = original

    def _cli(self, args: list[str], path: str, lines: str) -> int:
        """Run the CLI in-process; exit 0, or 2 with error lines naming ``path``."""
        if self.command is None:
            import typer

            import designer.cli  # noqa: F401  (registers the commands)
            from designer.cli.base import app

            self.command = typer.main.get_command(app)  # built once: typer takes ~0.2 s
        stdout, stderr = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            code = self.command.main(args=args, standalone_mode=False)
        errors = stderr.getvalue()
        shown = f"exit {code}; stderr: {errors!r}"
        if code not in (0, 2) or "error: unexpected" in errors:
            # Again with the debug variable set: the exception itself, with its traceback,
            # is the crash (its innermost frame its signature).
            os.environ["GABOR_DESIGNER_DEBUG"] = "1"
            try:
                with contextlib.redirect_stdout(io.StringIO()):
                    with contextlib.redirect_stderr(io.StringIO()):
                        self.command.main(args=args, standalone_mode=False)
            finally:
                del os.environ["GABOR_DESIGNER_DEBUG"]
            raise Broken(f"CLI {args[0]} crashed: {shown}", f"CLI {args[0]} exit {code}")
        if code == 2:
            error_lines = [line for line in errors.splitlines() if line.startswith("error: ")]
            if not error_lines or (lines == "one" and len(errors.strip().splitlines()) != 1):
                key = f"CLI {args[0]} refusal not one line: {_shape_of(errors, path)}"
                raise Broken(f"CLI {args[0]}: refusal is not one error line: {shown}", key)
            if not all(path in line for line in error_lines):
                key = f"CLI {args[0]} refusal does not name the file: {_shape_of(errors, path)}"
                raise Broken(f"CLI {args[0]}: refusal does not name the file: {shown}", key)
        return int(code)

    def _state(self, case: Case, path: str) -> None:
        from designer.gui import browser, files, recent

        formats = {
            "recovery": files.RECOVERY_FORMAT,
            "recent": recent.RECENT_FORMAT,
            "browser": browser.BROWSER_FORMAT,
        }
        result = files.read_state_file(Path(path), formats[case.variant])
        if result is not None and not isinstance(result, dict):
            message = f"read_state_file returned {type(result).__name__}"
            raise Broken(message, "read_state_file result not a dict")
        if case.variant == "recovery":
            files.read_recovery()
            files.find_recovery(None)
            files.find_recovery(str(PRESETS / "default.json"))
        elif case.variant == "recent":
            for entry in recent.read_recent():
                _ = entry.label
            recent.add_recent(str(self.workdir / "design.json"))
        else:
            browser.read_last_folders()
            browser.start_folder("open", None)
            browser.start_folder("save", str(self.workdir / "design.json"))
            browser.remember_folder("open", str(self.workdir))


def check_case(targets: Targets, kind: str, case: Case, time_bound: float) -> Failure | None:
    """Run one case under the time bound and with warnings as errors.

    Returns
    -------
    Failure or None
        None when the reader kept its promise.
    """

    def alarm(signum: int, frame: Any) -> None:
        raise CaseTimeout(f"over {time_bound:g} s of CPU time")

    for attempt in range(2):
        previous = signal.signal(signal.SIGPROF, alarm)
        signal.setitimer(signal.ITIMER_PROF, time_bound)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                targets.run(kind, case)
            return None
        except CaseTimeout as error:
            if attempt == 1:
                return _failure_of("hang", error)
        except MemoryError as error:
            return _failure_of("memory", error)
        except Broken as error:
            return _failure_of("contract", error)
        except Exception as error:
            return _failure_of("crash", error)
        finally:
            signal.setitimer(signal.ITIMER_PROF, 0)
            signal.signal(signal.SIGPROF, previous)
    return None


# --------------------------------------------------------------------------------------------
# Strategies: hostile values


HUGE_INTEGERS = [
    2**31 - 1,
    2**31,
    -(2**31) - 1,
    2**53 + 1,
    2**63,
    -(2**63) - 1,
    2**64,
    10**30,
    10**308,
    10**309,
    10**4299,
    -(10**4299),
]
EDGE_FLOATS = [0.0, -0.0, 5e-324, 1e-320, 1e-300, 1e300, 1.7976931348623157e308, -1e308, 1e-7]


@functools.cache
def hostile_scalars() -> st.SearchStrategy[Any]:
    """JSON scalars that break naive readers: huge and edge numbers, NaN and infinities, odd
    unicode (combining marks, right-to-left, NUL, lone surrogates), booleans and null."""
    return st.one_of(
        st.none(),
        st.booleans(),
        st.integers(),
        st.sampled_from(HUGE_INTEGERS),
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from(EDGE_FLOATS),
        st.text(max_size=40),
        st.sampled_from(
            ["", "\x00", "\ud800", "e\u0301", "\u202e", "16", "nan", "1e999", "#ff00", "#" * 500]
        ),
    )


@functools.cache
def hostile_json() -> st.SearchStrategy[Any]:
    """Any JSON-like value: hostile scalars nested in short lists and dicts."""
    return st.recursive(
        hostile_scalars(),
        lambda children: st.one_of(
            st.lists(children, max_size=5),
            st.dictionaries(st.text(max_size=12), children, max_size=5),
        ),
        max_leaves=12,
    )


MAX_PATHS = 4096
"""Most node paths :func:`_paths` lists (breadth first: the shallow nodes of a huge tree)."""


def _paths(value: Any, limit: int = MAX_PATHS) -> list[tuple[Any, ...]]:
    """Paths to the nodes of a JSON tree, breadth first, at most ``limit`` of them.

    Bounded so that a tree the mutations made huge (a list of a thousand 70-deep nests) costs
    no more to mutate again than a small one: listing every path of such a tree, each as long
    as its depth, once took the harness past the worker's 50 s watchdog (spec, seeds 1200 and
    1205).
    """
    found: list[tuple[Any, ...]] = []
    queue: collections.deque[tuple[tuple[Any, ...], Any]] = collections.deque([((), value)])
    while queue and len(found) < limit:
        path, node = queue.popleft()
        found.append(path)
        if isinstance(node, dict):
            queue.extend(((*path, key), child) for key, child in node.items())
        elif isinstance(node, list):
            queue.extend(((*path, index), child) for index, child in enumerate(node))
    return found


def _get(value: Any, path: tuple[Any, ...]) -> Any:
    for step in path:
        value = value[step]
    return value


MAX_TREE_TEXT = 1 << 20
"""Characters of JSON past which :func:`mutated_tree` stops mutating: spec text over 256 KiB
and state files over 8 MiB are refused by size before they are decoded, so a bigger tree finds
nothing new, and repeating and nesting it further (``nest`` of ``repeat`` of ``nest`` ...)
made generation itself take minutes (seed 1200 of the spec kind: an 11 MB case, the
worker silent for 50 s while the harness, not a reader, enumerated the tree's paths)."""


def _nest(value: Any, depth: int) -> Any:
    for _ in range(depth):
        value = [value]
    return value


@st.composite
def mutated_tree(draw: st.DrawFn, base: Any, field_names: list[str]) -> Any:
    """``base`` (a decoded JSON document, copied) with 1 to 4 structure-aware mutations: a
    node replaced by a hostile value, a number nudged to an edge, a key deleted or added
    (known field names and unknown ones), a node wrapped in a list, nested deep (around the
    reader's bound of 64), or a list made long."""
    tree = json.loads(json.dumps(base))
    for _ in range(draw(st.integers(1, 4))):
        if len(json.dumps(tree)) > MAX_TREE_TEXT:  # big enough: the readers refuse it by size
            break
        paths = _paths(tree)
        path = paths[draw(st.integers(0, len(paths) - 1))]
        operation = draw(
            st.sampled_from(["replace", "edge", "delete", "add", "wrap", "nest", "repeat"])
        )
        if not path:
            if operation == "replace":
                tree = draw(hostile_json())
            continue
        parent, key = _get(tree, path[:-1]), path[-1]
        node = parent[key]
        if operation == "replace":
            parent[key] = draw(hostile_json())
        elif operation == "edge":
            parent[key] = draw(st.sampled_from(HUGE_INTEGERS + EDGE_FLOATS + [-1, 0, 1, 1.5]))
        elif operation == "delete":
            del parent[key]
        elif operation == "add" and isinstance(node, dict):
            name = draw(st.one_of(st.sampled_from(field_names), st.text(max_size=10)))
            node[name] = draw(hostile_json())
        elif operation == "wrap":
            parent[key] = [node]
        elif operation == "nest":
            parent[key] = _nest(node, draw(st.integers(50, 70)))
        elif operation == "repeat" and isinstance(node, list) and node:
            factor = draw(st.sampled_from([2, 17, 100, 1000]))
            # a repeat of a big node stays within MAX_TREE_TEXT (seed 1205: a thousand copies
            # of a tree near the bound ran the harness out of memory while dumping it)
            factor = min(factor, max(1, MAX_TREE_TEXT // max(1, len(json.dumps(node)))))
            # copies, not one node listed `factor` times: a later mutation of a node inside
            # it changed every copy at once (seed 1301: a repeat inside a repeat made a 69 MB
            # tree of a 1 MiB bound)
            parent[key] = json.loads(json.dumps(node * factor))
    return tree


def _dump(tree: Any, draw: st.DrawFn) -> bytes:
    ascii_only, indent = draw(st.booleans()), draw(st.sampled_from([None, 2]))
    compact = json.dumps(tree, ensure_ascii=ascii_only)
    if len(compact) > MAX_TREE_TEXT // 4:  # indenting a deep big tree grows it quadratically
        indent = None
    text = compact if indent is None else json.dumps(tree, ensure_ascii=ascii_only, indent=2)
    data = text.encode("utf-8", errors="surrogatepass")
    return (b"\xef\xbb\xbf" + data) if draw(st.integers(0, 9)) == 0 else data


@st.composite
def mutated_bytes(draw: st.DrawFn, base: bytes) -> bytes:
    """``base`` with 1 to 6 byte-level mutations: truncated, a byte flipped or set to an
    interesting value, a span deleted, duplicated or replaced by random bytes."""
    data = bytearray(base)
    for _ in range(draw(st.integers(1, 6))):
        if not data:
            data = bytearray(draw(st.binary(max_size=16)))
            continue
        at = draw(st.integers(0, len(data) - 1))
        operation = draw(st.sampled_from(["truncate", "flip", "set", "delete", "dup", "insert"]))
        if operation == "truncate":
            del data[at:]
        elif operation == "flip":
            data[at] ^= 1 << draw(st.integers(0, 7))
        elif operation == "set":
            data[at] = draw(st.sampled_from([0x00, 0x01, 0x7F, 0x80, 0xFF, 0x22, 0x5C, 0x7B]))
        elif operation == "delete":
            del data[at : at + draw(st.integers(1, 64))]
        elif operation == "dup":
            data[at:at] = data[at : at + draw(st.integers(1, 64))]
        else:
            data[at:at] = draw(st.binary(min_size=1, max_size=16))
    return bytes(data)


# --------------------------------------------------------------------------------------------
# Strategies per kind


@functools.cache
def _preset_texts() -> list[bytes]:
    return [p.read_bytes() for p in sorted(PRESETS.glob("*.json"))]


@functools.cache
def _preset_documents() -> list[Any]:
    return [json.loads(t) for t in _preset_texts()]


@functools.cache
def _spec_field_names() -> list[str]:
    names: set[str] = set()

    def walk(value: Any) -> None:
        if isinstance(value, dict):
            for key, child in value.items():
                names.add(key)
                walk(child)
        elif isinstance(value, list):
            for child in value:
                walk(child)

    for text in _preset_texts():
        walk(json.loads(text))
    names |= {"material", "output", "periodic", "profile", "mode", "name", "stops", "version"}
    return sorted(names)


def spec_cases() -> st.SearchStrategy[Case]:
    """Spec files: the presets mutated as JSON trees (most), as bytes, and random JSON or
    bytes; one case in ten also goes through the CLI's ``validate``."""
    presets = _preset_documents()
    names = _spec_field_names()

    @st.composite
    def tree_case(draw: st.DrawFn) -> bytes:
        return _dump(draw(mutated_tree(draw(st.sampled_from(presets)), names)), draw)

    texts = _preset_texts()
    data = st.one_of(
        tree_case(),
        tree_case(),
        tree_case(),
        st.sampled_from(texts).flatmap(mutated_bytes),
        st.builds(lambda v: json.dumps(v).encode("utf-8", "surrogatepass"), hostile_json()),
        st.binary(max_size=200),
    )
    return st.builds(lambda d: Case("case.json", d), data)


VALID_OBJ = b"""# a unit cube with texture coordinates and normals
o cube
v -1 -1 -1
v 1 -1 -1
v 1 1 -1
v -1 1 -1
v -1 -1 1
v 1 -1 1
v 1 1 1
v -1 1 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 -1
vn 0 0 1
vn 0 -1 0
vn 0 1 0
vn -1 0 0
vn 1 0 0
s off
f 1/1/1 4/4/1 3/3/1 2/2/1
f 5/1/2 6/2/2 7/3/2 8/4/2
f 1/1/3 2/2/3 6/3/3 5/4/3
f -5/1/4 -6/2/4 -2/3/4 -1/4/4
f 1 5 8 4
f 2//6 3//6 7//6 6//6
"""

OBJ_TOKENS = [
    "nan",
    "inf",
    "-inf",
    "1e309",
    "-1e309",
    "1e-320",
    "-0",
    "0",
    "1",
    "-1",
    "2",
    "-9",
    "99",
    "1.5",
    "0x10",
    "1_0",
    "\u0661",
    "\uff11",
    "",
    "/",
    "//",
    "1/",
    "1//",
    "/1",
    "1/2/3/4",
    "1/1/1",
    "-1/-1/-1",
    "9" * 5000,
    "1e308",
    "3.4e38",
    "1e-45",
    "--1",
    "+1",
]


@st.composite
def obj_text_case(draw: st.DrawFn) -> bytes:
    """The valid OBJ with line and token mutations (tokens replaced by hostile numbers and
    indices, lines dropped, repeated, swapped or made up)."""
    lines = VALID_OBJ.decode().splitlines()
    for _ in range(draw(st.integers(1, 5))):
        at = draw(st.integers(0, len(lines) - 1)) if lines else 0
        operation = draw(st.sampled_from(["token", "token", "drop", "repeat", "new", "swap"]))
        if operation == "token" and lines:
            tokens = lines[at].split(" ")
            index = draw(st.integers(0, len(tokens) - 1))
            tokens[index] = draw(st.one_of(st.sampled_from(OBJ_TOKENS), st.text(max_size=8)))
            lines[at] = " ".join(tokens)
        elif operation == "drop" and lines:
            del lines[at]
        elif operation == "repeat" and lines:
            lines[at:at] = [lines[at]] * draw(st.sampled_from([1, 2, 50]))
        elif operation == "new":
            keyword = draw(st.sampled_from(["v", "vt", "vn", "f", "o", "l", "usemtl", "x"]))
            fields = draw(st.lists(st.sampled_from(OBJ_TOKENS), max_size=8))
            lines.insert(at, " ".join([keyword, *fields]))
        elif operation == "swap" and len(lines) > 1:
            other = draw(st.integers(0, len(lines) - 1))
            lines[at], lines[other] = lines[other], lines[at]
    ending = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    return ending.join(lines).encode("utf-8", errors="surrogatepass")


@st.composite
def obj_grammar_case(draw: st.DrawFn) -> bytes:
    """OBJ files made from the grammar: vertices with any floats (huge, tiny, subnormal,
    repeated), faces with any indices."""
    coordinate = st.one_of(
        st.floats(allow_nan=False, allow_infinity=False),
        st.sampled_from(EDGE_FLOATS),
        st.floats(-2, 2),
    )
    vertices = draw(st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=1, max_size=8))
    count = len(vertices)
    index = st.integers(-count - 1, count + 1)
    faces = draw(st.lists(st.lists(index, min_size=3, max_size=5), min_size=1, max_size=6))
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in vertices]
    if draw(st.booleans()):
        lines += [f"vt {draw(coordinate)!r} {draw(coordinate)!r}" for _ in range(count)]
        lines += [f"f {' '.join(f'{i}/{i}' for i in face)}" for face in faces]
    else:
        lines += [f"f {' '.join(str(i) for i in face)}" for face in faces]
    return "\n".join(lines).encode()


def obj_cases() -> st.SearchStrategy[Case]:
    """OBJ meshes: the valid cube mutated by lines and tokens and by bytes, made from the
    grammar, and random bytes."""
    data = st.one_of(
        obj_text_case(),
        obj_text_case(),
        obj_grammar_case(),
        mutated_bytes(VALID_OBJ),
        st.binary(max_size=200),
    )
    return st.builds(lambda d: Case("case.obj", d), data)


IMAGE_FORMATS = {
    ".png": ["uint8", "uint16"],
    ".exr": ["half", "float"],
    ".tif": ["uint8", "uint16", "float"],
    ".jpg": ["uint8"],
}


def write_test_image(
    path: Path, pixels: np.ndarray, pixel_type: str, attributes: dict[str, Any] | None = None
) -> bytes:
    """Write ``pixels`` (H, W, C) with OpenImageIO as ``pixel_type`` and return the file's
    bytes (an empty result when OIIO refuses, e.g. JPEG with 2 channels)."""
    import OpenImageIO as oiio

    height, width, channels = pixels.shape
    spec = oiio.ImageSpec(width, height, channels, pixel_type)
    for name, value in (attributes or {}).items():
        spec.attribute(name, value)
    output = oiio.ImageOutput.create(str(path))
    if output is None or not output.open(str(path), spec):
        oiio.geterror()
        return b""
    ok = output.write_image(np.ascontiguousarray(pixels, dtype=np.float32))
    output.close()
    if not ok:
        return b""
    data = path.read_bytes()
    path.unlink()
    return data


def _png_chunk(kind: bytes, payload: bytes) -> bytes:
    crc = zlib.crc32(kind + payload) & 0xFFFFFFFF
    return struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", crc)


def declared_size(data: bytes, width: int, height: int) -> bytes:
    """``data`` (a PNG or an EXR) with the image size its header declares set to
    ``width`` x ``height`` (the PNG's CRC fixed; the EXR's dataWindow and displayWindow)."""
    if data.startswith(b"\x89PNG") and len(data) >= 33:
        payload = struct.pack(">II", width, height) + data[24:29]
        return data[:8] + _png_chunk(b"IHDR", payload) + data[33:]
    out = bytearray(data)
    for name in (b"dataWindow\x00box2i\x00", b"displayWindow\x00box2i\x00"):
        at = data.find(name)
        if at >= 0:
            start = at + len(name) + 4
            corner = [min(side, 2**31) - 1 for side in (width, height)]
            out[start : start + 16] = struct.pack("<iiii", 0, 0, *corner)
    return bytes(out)


_scratch = Path(tempfile.mkdtemp(prefix="gabor-fuzz-images-"))
atexit.register(shutil.rmtree, _scratch, True)


@st.composite
def image_bytes(draw: st.DrawFn, attributes: dict[str, Any] | None = None) -> tuple[str, bytes]:
    """A small valid image (PNG, EXR, TIFF or JPEG; 1 to 4 channels; 8/16-bit, half or float;
    1x1 to 130x130; noise, constant, gradient, or with NaN and infinities) as ``(extension,
    bytes)``."""
    extension = draw(st.sampled_from(sorted(IMAGE_FORMATS)))
    pixel_type = draw(st.sampled_from(IMAGE_FORMATS[extension]))
    sides = st.sampled_from([1, 2, 3, 8, 63, 64, 65, 100, 130])
    height, width = draw(sides), draw(sides)
    channels = draw(st.sampled_from([1, 3] if extension == ".jpg" else [1, 2, 3, 4]))
    content = draw(st.sampled_from(["noise", "constant", "gradient", "special"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if content == "noise":
        pixels = rng.random((height, width, channels))
    elif content == "constant":
        pixels = np.full((height, width, channels), draw(st.sampled_from([0.0, 0.5, 1.0])))
    elif content == "gradient":
        pixels = np.broadcast_to(np.linspace(0, 1, width)[None, :, None], (height, width, channels))
    else:
        pixels = rng.random((height, width, channels)) * draw(st.sampled_from([1.0, 1e4, 1e38]))
        special = draw(st.sampled_from([np.nan, np.inf, -np.inf, -5.0, 70000.0]))
        pixels.flat[rng.integers(0, pixels.size, size=max(1, pixels.size // 50))] = special
    data = write_test_image(_scratch / f"image{extension}", pixels, pixel_type, attributes)
    return extension, data


@st.composite
def exemplar_case(draw: st.DrawFn) -> Case:
    """A valid image, mutated in one of these ways or not at all: truncated, bytes mutated,
    its header declaring a huge size, saved under another format's extension; or random
    bytes behind a PNG/EXR/TIFF/JPEG signature."""
    how = draw(st.sampled_from(["valid", "bytes", "truncate", "huge", "extension", "random"]))
    if how == "random":
        extension, magic = draw(
            st.sampled_from(
                [
                    (".png", b"\x89PNG\r\n\x1a\n"),
                    (".exr", b"v/1\x01"),
                    (".tif", b"II*\x00"),
                    (".jpg", b"\xff\xd8\xff"),
                    (".png", b""),
                ]
            )
        )
        return Case(f"case{extension}", magic + draw(st.binary(max_size=300)))
    extension, data = draw(image_bytes())
    if how == "bytes":
        data = draw(mutated_bytes(data))
    elif how == "truncate" and data:
        data = data[: draw(st.integers(0, len(data) - 1))]
    elif how == "huge":
        side = st.sampled_from([0, 1, 70000, 100000, 1 << 20, 2**31 - 1, 2**32 - 1])
        data = declared_size(data, draw(side), draw(side))
    elif how == "extension":
        extension = draw(st.sampled_from([".png", ".exr", ".tif", ".jpg", ".json", ""]))
    return Case(f"case{extension}", data)


def exemplar_cases() -> st.SearchStrategy[Case]:
    """Exemplar images (see :func:`exemplar_case`)."""
    return exemplar_case()


RENDER_INFO = {
    "width": 4,
    "height": 4,
    "window": [0.0, 0.0, 1.0, 1.0],
    "encoding": "colormap",
    "bits": 8,
    "backend": "numpy",
}


HUGE_ATTRIBUTE_SIZES = [(1 << 18) + 1, (1 << 20) + 1, 8 << 20]
"""Sizes of the one huge attribute of 1 metadata case in 100, characters: just over a spec's
bound, just over a header text attribute's, and far over (the readers refuse all three by the
size in the header, whatever it is; tests/test_fuzz.py keeps seed 1301's 69 MB one). A 70 MB
one, written by OpenImageIO inside the worker's 2 GiB, failed there (seed 1310: OpenEXR's
EXR_ERR_OUT_OF_MEMORY, a worker killed by SIGSEGV, Hypothesis's FlakyStrategyDefinition):
failures of the harness, not of a reader."""


def _valid_metadata_image() -> bytes:
    attributes = {
        "gabor:spec": (PRESETS / "default.json").read_text(encoding="utf-8"),
        "gabor:render": json.dumps(RENDER_INFO),
    }
    return write_test_image(_scratch / "valid.png", np.full((4, 4, 3), 0.5), "uint8", attributes)


@st.composite
def metadata_case(draw: st.DrawFn) -> Case:
    """A 4 x 4 PNG or EXR as this tool writes it (``gabor:spec``, ``gabor:render``,
    ``ImageDescription``), its metadata mutated: the render info and the spec as JSON trees
    (hostile width, height, window, channels, antialias), attributes dropped, of the wrong
    type (numbers, arrays) or not JSON; one case in 100 with one attribute huge
    (:data:`HUGE_ATTRIBUTE_SIZES`); sometimes the file's bytes mutated too."""
    spec = draw(st.sampled_from(_preset_documents()))
    info = dict(RENDER_INFO)
    if draw(st.booleans()):
        info["channels"] = draw(st.sampled_from([["value"], ["value", "phase", "intensity"]]))
    if draw(st.booleans()):
        info["antialias"] = True
    names = [*RENDER_INFO, "channels", "antialias"]
    if draw(st.integers(0, 3)):
        info = draw(mutated_tree(info, names))
    if draw(st.integers(0, 3)) == 0:
        spec = draw(mutated_tree(spec, _spec_field_names()))
    attributes: dict[str, Any] = {}
    for name, value in (("gabor:spec", spec), ("gabor:render", info), ("ImageDescription", spec)):
        form = draw(st.sampled_from(["json", "json", "json", "absent", "int", "floats", "text"]))
        if form == "json":
            attributes[name] = json.dumps(value, ensure_ascii=draw(st.booleans()))
        elif form == "int":
            attributes[name] = draw(st.integers(-(2**31), 2**31 - 1))
        elif form == "floats":
            attributes[name] = tuple(draw(st.lists(st.floats(width=32), min_size=1, max_size=4)))
        elif form == "text":
            attributes[name] = draw(st.text(max_size=40))
    if draw(st.integers(0, 99)) == 0:  # one attribute huge (the readers bound the header)
        name = draw(st.sampled_from(["gabor:spec", "gabor:render", "ImageDescription"]))
        size = draw(st.sampled_from(HUGE_ATTRIBUTE_SIZES))
        piece = json.dumps(info if name == "gabor:render" else spec)
        attributes[name] = (piece * (size // max(1, len(piece)) + 1))[:size]
    extension = draw(st.sampled_from([".png", ".exr"]))
    pixel_type = "uint8" if extension == ".png" else "float"
    channels = draw(st.sampled_from([1, 3]))
    pixels = np.full((4, 4, channels), 0.5)
    try:
        data = write_test_image(_scratch / f"meta{extension}", pixels, pixel_type, attributes)
    except (TypeError, ValueError, UnicodeError, RuntimeError):  # one OIIO refuses (NUL, ...)
        data = write_test_image(_scratch / f"meta{extension}", pixels, pixel_type, {})
    if draw(st.integers(0, 9)) == 0:
        data = draw(mutated_bytes(data))
    return Case(f"case{extension}", data)


def metadata_cases() -> st.SearchStrategy[Case]:
    """``render --from`` images (see :func:`metadata_case`)."""
    return metadata_case()


@st.composite
def state_case(draw: st.DrawFn) -> Case:
    """One of the GUI's state files (recovery, recent, browser): a valid one mutated as a JSON
    tree or as bytes, random JSON, or random bytes."""
    from designer.gui import browser, files, recent

    variant = draw(st.sampled_from(["recovery", "recent", "browser"]))
    preset = json.loads((PRESETS / "default.json").read_text(encoding="utf-8"))
    valid: dict[str, Any] = {
        "recovery": {
            "format": files.RECOVERY_FORMAT,
            "version": 1,
            "source": str(PRESETS / "default.json"),
            "written_at": 1.7e9,
            "spec": preset,
        },
        "recent": {"format": recent.RECENT_FORMAT, "version": 1, "paths": ["/tmp/a.json", "b"]},
        "browser": {
            "format": browser.BROWSER_FORMAT,
            "version": 1,
            "folders": {"open": "/tmp", "save": "/nonexistent"},
        },
    }[variant]
    names = ["format", "version", "source", "written_at", "spec", "paths", "folders", "open"]
    how = draw(st.sampled_from(["tree", "tree", "tree", "bytes", "json", "random"]))
    if how == "tree":
        data = _dump(draw(mutated_tree(valid, names)), draw)
    elif how == "bytes":
        data = draw(mutated_bytes(json.dumps(valid).encode()))
    elif how == "json":
        data = json.dumps(draw(hostile_json())).encode("utf-8", "surrogatepass")
    else:
        data = draw(st.binary(max_size=200))
    return Case(f"{variant}.json", data, variant)


def state_cases() -> st.SearchStrategy[Case]:
    """GUI state files (see :func:`state_case`)."""
    return state_case()


STRATEGIES: dict[str, Callable[[], st.SearchStrategy[Case]]] = {
    "spec": spec_cases,
    "obj": obj_cases,
    "exemplar": exemplar_cases,
    "metadata": metadata_cases,
    "state": state_cases,
}


# --------------------------------------------------------------------------------------------
# Running and minimising


@dataclass
class Report:
    """What one run of one kind found.

    Attributes
    ----------
    kind : str
    cases : int
        Cases run.
    failures : dict of str to (Failure, Case)
        The first failure of each signature and its (minimised) input.
    counts : dict of str to int
        Cases that failed, per category.
    """

    kind: str
    cases: int = 0
    failures: dict[str, tuple[Failure, Case]] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)


def run_cases(
    kind: str,
    cases: int,
    seed: int,
    workdir: Path,
    time_bound: float = DEFAULT_TIME_BOUND,
    on_case: Callable[[int, Case], None] | None = None,
    on_failure: Callable[[Failure, Case], None] | None = None,
) -> Report:
    """Run ``cases`` generated cases of ``kind`` in this process (Hypothesis, generation
    only, seeded by ``seed``), recording every failure.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.
    cases : int
        How many cases to run.
    seed : int
        Hypothesis seed: the same seed generates the same cases.
    workdir : Path
        Scratch folder for the case files.
    time_bound : float
        Seconds a case may take.
    on_case, on_failure : callable, optional
        Called before each case (with its number) and on each failure.

    Returns
    -------
    Report
    """
    targets = Targets(workdir)
    targets.warm_up(kind)
    report = Report(kind)

    @hypothesis_seed(seed)
    @settings(
        max_examples=cases,
        phases=[Phase.generate],
        database=None,
        deadline=None,
        derandomize=False,
        suppress_health_check=list(HealthCheck),
        report_multiple_bugs=False,
    )
    @given(STRATEGIES[kind]())
    def explore(case: Case) -> None:
        if report.cases >= cases:
            return
        if kind == "spec" and report.cases % 10 == 0:
            case = Case(case.name, case.data, "cli")  # every 10th through the CLI's validate
        if on_case is not None:
            on_case(report.cases, case)
        report.cases += 1
        failure = check_case(targets, kind, case, time_bound)
        if failure is None:
            return
        report.counts[failure.category] = report.counts.get(failure.category, 0) + 1
        if failure.signature not in report.failures:
            report.failures[failure.signature] = (failure, case)
            if on_failure is not None:
                on_failure(failure, case)

    explore()
    return report


def minimise(
    targets: Targets, kind: str, case: Case, signature: str, time_bound: float, budget: float
) -> Case:
    """The smallest input found (delta debugging on the bytes, for at most ``budget`` seconds)
    that still fails with ``signature``."""
    deadline = time.monotonic() + budget

    def still_fails(data: bytes) -> bool:
        failure = check_case(targets, kind, Case(case.name, data, case.variant), time_bound)
        return failure is not None and failure.signature == signature

    data = case.data
    chunk = max(1, len(data) // 2)
    while chunk >= 1 and time.monotonic() < deadline:
        at, shrunk = 0, False
        while at < len(data) and time.monotonic() < deadline:
            candidate = data[:at] + data[at + chunk :]
            if candidate != data and still_fails(candidate):
                data, shrunk = candidate, True
            else:
                at += chunk
        if not shrunk:
            chunk //= 2
    return Case(case.name, data, case.variant)


def write_reproducer(out: Path, kind: str, number: int, failure: Failure, case: Case) -> Path:
    """Write ``case``'s file and a ``.txt`` with the failure beside it; return the file."""
    out.mkdir(parents=True, exist_ok=True)
    stem = f"{kind}-{number:02d}"
    path = out / f"{stem}{Path(case.name).suffix or '.bin'}"
    path.write_bytes(case.data)
    note = (
        f"{failure.signature}\nvariant: {case.variant or '-'}\nfile name: {case.name}\n"
        f"input: {case.data[:2000]!r}\n\n{failure.message}\n\n{failure.details}"
    )
    (out / f"{stem}.txt").write_text(note, encoding="utf-8")
    return path


# --------------------------------------------------------------------------------------------
# The worker (bounded subprocess) and the parent


def _worker(args: argparse.Namespace) -> None:
    """Run in a subprocess: bounded memory, events as JSON lines on stdout."""
    resource.setrlimit(resource.RLIMIT_AS, (args.memory_bound, args.memory_bound))
    workdir = Path(args.workdir)
    events = sys.stdout

    def emit(event: dict[str, Any]) -> None:
        events.write(json.dumps(event) + "\n")
        events.flush()

    def on_case(number: int, case: Case) -> None:
        if number % 100 == 0:
            emit({"event": "progress", "cases": number})

    found: list[tuple[Failure, Case]] = []

    def on_failure(failure: Failure, case: Case) -> None:
        found.append((failure, case))
        emit({"event": "failure", "signature": failure.signature, "message": failure.message})

    report = run_cases(
        args.worker, args.cases, args.seed, workdir, args.time_bound, on_case, on_failure
    )
    targets = Targets(workdir)
    for failure, case in found:
        if failure.category not in ("hang", "memory"):
            case = minimise(targets, args.worker, case, failure.signature, args.time_bound, 20.0)
        emit(
            {
                "event": "failure-final",
                "signature": failure.signature,
                "category": failure.category,
                "message": failure.message,
                "details": failure.details,
                "name": case.name,
                "variant": case.variant,
                "data": case.data.hex(),
            }
        )
    emit({"event": "done", "cases": report.cases, "counts": report.counts})


@dataclass
class KindResult:
    kind: str
    cases: int = 0
    counts: dict[str, int] = field(default_factory=dict)
    failures: dict[str, tuple[Failure, Case]] = field(default_factory=dict)
    seconds: float = 0.0


def run_kind(kind: str, args: argparse.Namespace, out: Path) -> KindResult:
    """Run ``args.cases`` cases of ``kind`` in workers; a worker that dies or hangs is
    recorded (its current case kept) and replaced, with the next seed, for the rest."""
    result = KindResult(kind)
    start = time.monotonic()
    seed = args.seed
    restarts = 0
    while result.cases < args.cases and restarts <= 20:
        workdir = Path(tempfile.mkdtemp(prefix=f"gabor-fuzz-{kind}-"))
        command = [sys.executable, __file__, "--worker", kind, "--cases"]
        command += [str(args.cases - result.cases), "--seed", str(seed), "--workdir", str(workdir)]
        command += ["--time-bound", str(args.time_bound), "--memory-bound", str(args.memory_bound)]
        worker = subprocess.Popen(command, stdout=subprocess.PIPE, text=True, bufsize=1)
        assert worker.stdout is not None
        progressed = 0
        finished = False
        lines: queue.Queue[str | None] = queue.Queue()
        reader = threading.Thread(target=_read_lines, args=(worker.stdout, lines), daemon=True)
        reader.start()
        last_event = time.monotonic()
        ended = False
        reported: dict[str, str] = {}  # signature -> message, of the worker's "failure" events
        while True:
            try:
                line = lines.get(timeout=0.2)
            except queue.Empty:
                line = ""
            if line is None:
                ended = True
            elif line:
                last_event = time.monotonic()
                event = json.loads(line)
                if event["event"] == "progress":
                    progressed = event["cases"]
                    if args.verbose:
                        print(f"  {kind}: {result.cases + progressed} cases", flush=True)
                elif event["event"] == "failure":
                    print(f"  {kind}: new failure {event['signature']}", flush=True)
                    reported[event["signature"]] = event["message"]
                elif event["event"] == "failure-final":
                    failure = Failure(
                        event["category"], event["signature"], event["message"], event["details"]
                    )
                    case = Case(event["name"], bytes.fromhex(event["data"]), event["variant"])
                    result.failures.setdefault(failure.signature, (failure, case))
                elif event["event"] == "done":
                    progressed = event["cases"]
                    for name, count in event["counts"].items():
                        result.counts[name] = result.counts.get(name, 0) + count
                    finished = True
            if ended:
                worker.wait()
                break
            newest = _newest_case_time(workdir)
            if time.monotonic() - max(last_event, newest) > 10 * args.time_bound + 30:
                worker.kill()
                worker.wait()
                _record_dead(result, workdir, "hang", "worker stopped reporting")
                break
        result.cases += progressed
        if not finished:
            record_unfinished(result, reported)
        if not finished and worker.returncode not in (None, 0, -signal.SIGKILL):
            reason = (
                f"signal {signal.Signals(-worker.returncode).name}"
                if worker.returncode < 0
                else f"exit {worker.returncode}"
            )
            _record_dead(result, workdir, "crash", f"worker died ({reason})")
        if not finished:
            restarts += 1
            seed += 1
        shutil.rmtree(workdir, ignore_errors=True)
    result.seconds = time.monotonic() - start
    return result


def _read_lines(stream: Any, lines: queue.Queue[str | None]) -> None:
    """Put each line of ``stream`` on ``lines``, then None at its end (a reader thread)."""
    for line in stream:
        lines.put(line.strip())
    lines.put(None)


def _newest_case_time(workdir: Path) -> float:
    newest = 0.0
    for path in [*workdir.glob("case*"), *workdir.glob("state/*.json")]:
        with contextlib.suppress(OSError):
            age = time.time() - path.stat().st_mtime
            newest = max(newest, time.monotonic() - age)
    return newest


def record_unfinished(result: KindResult, reported: dict[str, str]) -> None:
    """Keep the failures a worker reported as found but did not live to send in full (it
    sends each failure's input at its end): seed 1301 lost a MemoryError so, its worker
    killed later; counted once each, their input unknown."""
    for signature, message in reported.items():
        if signature in result.failures:
            continue
        category = signature.split(":", 1)[0]
        details = "the worker ended before it sent this failure's input and traceback"
        result.failures[signature] = (
            Failure(category, signature, message, details),
            Case("unknown", b""),
        )
        result.counts[category] = result.counts.get(category, 0) + 1


def _record_dead(result: KindResult, workdir: Path, category: str, message: str) -> None:
    candidates = sorted(
        [*workdir.glob("case*"), *workdir.glob("state/*.json")],
        key=lambda p: p.stat().st_mtime,
    )
    if candidates:
        path = candidates[-1]
        variant = path.stem if path.parent.name == "state" else ""
        case = Case(path.name, path.read_bytes(), variant)
    else:
        case = Case("unknown", b"")
    failure = Failure(category, f"{category}: {message}", message)
    result.counts[category] = result.counts.get(category, 0) + 1
    result.failures.setdefault(failure.signature, (failure, case))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--kind", choices=[*KINDS, "all"], default="all")
    parser.add_argument("--cases", type=int, default=100_000, help="cases per kind")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=str(ROOT / "out" / "fuzz"), help="reproducer folder")
    parser.add_argument("--time-bound", type=float, default=DEFAULT_TIME_BOUND)
    parser.add_argument("--memory-bound", type=int, default=DEFAULT_MEMORY_BOUND)
    parser.add_argument("--verbose", action="store_true", help="print progress")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--workdir", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        _worker(args)
        return
    kinds = list(KINDS) if args.kind == "all" else [args.kind]
    out = Path(args.out)
    print(
        f"fuzz: {args.cases} cases per kind, seed {args.seed}, bounds {args.time_bound:g} s and "
        f"{args.memory_bound / 2**30:g} GiB per case; reproducers in {out}",
        flush=True,
    )
    results = []
    for kind in kinds:
        result = run_kind(kind, args, out)
        results.append(result)
        print(_summary(result, out), flush=True)
    print(
        f"{'kind':<10}{'cases':>9}{'crash':>7}{'contract':>10}{'hang':>6}{'memory':>8}"
        f"{'distinct':>10}{'seconds':>9}"
    )
    for r in results:
        c = r.counts
        print(
            f"{r.kind:<10}{r.cases:>9}{c.get('crash', 0):>7}{c.get('contract', 0):>10}"
            f"{c.get('hang', 0):>6}{c.get('memory', 0):>8}{len(r.failures):>10}{r.seconds:>9.0f}"
        )
    summary = out / "summary.json"
    out.mkdir(parents=True, exist_ok=True)
    summary.write_text(
        json.dumps(
            [
                {
                    "kind": r.kind,
                    "cases": r.cases,
                    "counts": r.counts,
                    "distinct": sorted(r.failures),
                    "seconds": round(r.seconds, 1),
                    "seed": args.seed,
                }
                for r in results
            ],
            indent=2,
        )
        + "\n",
        encoding="utf-8",
    )
    if any(r.failures for r in results):
        sys.exit(1)


def _summary(result: KindResult, out: Path) -> str:
    lines = [
        f"{result.kind}: {result.cases} cases in {result.seconds:.0f} s, "
        f"{len(result.failures)} distinct failures {result.counts or ''}"
    ]
    for number, (failure, case) in enumerate(result.failures.values(), start=1):
        path = write_reproducer(out, result.kind, number, failure, case)
        lines.append(f"  {failure.signature}: {failure.message[:200]}")
        lines.append(f"    reproducer ({len(case.data)} bytes): {path}")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
