"""Faults: the real command killed with ``kill -9`` mid-write, a full disk, a read-only folder.

Each scenario starts ``python -m designer ...`` as a process of its own (its own session, so
that the kill reaches every process it started) and:

- **kill -9**: the test hook ``GABOR_DESIGNER_TEST_PAUSE_AT=commit`` (:mod:`designer.atomic`)
  stops the process right before a rename, with a finished temporary file beside its
  destination; the test lets it pass a few commits (``SIGCONT``) and then ``SIGKILL``s it
  there. Every file in the output folder is then either absent or whole (images read back,
  JSON parses) and the killed run's temporary file is left; a rerun of the same command
  completes and removes it (its pid is dead).
- **full disk**: the output folder is on a 1 MiB tmpfs nearly filled first; **read-only**:
  a tmpfs remounted ``ro`` (root ignores permission bits). Each gives one ``error:`` line,
  exit 2, and leaves no temporary or partial file. Mounting needs root (CI runs as root on
  this kind of machine); elsewhere the tests skip, which the CI guard turns into a failure.
"""

from __future__ import annotations

import contextlib
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from designer.atomic import PAUSE_VARIABLE
from designer.imageio import read_image

ROOT = Path(__file__).resolve().parent.parent
PRESETS = ROOT / "presets"
PAUSED = "paused at commit: "
TIMEOUT = 120.0  # seconds for one command on a busy 2-core machine


def _environment(**changes: str) -> dict[str, str]:
    env = {key: value for key, value in os.environ.items() if key != PAUSE_VARIABLE}
    env.update({"PYTHONWARNINGS": "ignore", "COLUMNS": "200"}, **changes)
    return env


def _command(*arguments: str) -> list[str]:
    return [sys.executable, "-m", "designer", *arguments]


def _exemplar(path: Path) -> Path:
    """A small 8-bit exemplar (stripes and a little noise) for ``fit``."""
    import OpenImageIO as oiio

    rows, columns = np.mgrid[0:96, 0:128]
    values = 0.5 + 0.4 * np.sin(2 * np.pi * (columns * 0.11 + rows * 0.05))
    values += np.random.default_rng(3).normal(0, 0.05, values.shape)
    pixels = np.round(np.clip(values, 0, 1) * 255).astype(np.uint8)
    output = oiio.ImageOutput.create(str(path))
    assert output.open(str(path), oiio.ImageSpec(128, 96, 1, oiio.UINT8))
    assert output.write_image(pixels)
    output.close()
    return path


def _arguments(command: str, work: Path, out: Path) -> list[str]:
    """The command line of ``command`` writing into ``out``."""
    if command == "gallery":
        presets = [str(PRESETS / name) for name in ("default.json", "stripes.json")]
        return ["gallery", *presets, "-o", str(out), "--size", "32", "--backend", "cpu"]
    if command == "bake":
        spec = str(PRESETS / "tileable-fabric.json")
        return ["bake", spec, "-o", str(out), "--size", "32", "--backend", "cpu"]
    if command == "render-tile":
        spec = str(PRESETS / "default.json")
        target = str(out / "tiled.exr")
        tiles = ["--size", "160x96", "--tile", "64", "--backend", "cpu"]
        return ["render", spec, "-o", target, *tiles]
    if command == "fit":
        exemplar = work / "exemplar.png"
        if not exemplar.exists():
            _exemplar(exemplar)
        return ["fit", str(exemplar), "-o", str(out / "fitted.json"), "--regions", "2"]
    raise AssertionError(command)


def _temporaries(folder: Path) -> list[Path]:
    return sorted(path for path in folder.rglob("*") if ".tmp" in path.name)


def _check_whole(folder: Path) -> int:
    """Every non-temporary file under ``folder`` is whole; returns how many were checked."""
    checked = 0
    for path in sorted(folder.rglob("*")):
        if not path.is_file() or ".tmp" in path.name:
            continue
        if path.suffix in (".exr", ".png"):
            pixels, _ = read_image(path)
            assert pixels.size > 0, path
        elif path.suffix == ".json" or path.name == ".key":
            json.loads(path.read_text(encoding="utf-8"))
        elif path.suffix in (".html", ".gltf"):
            text = path.read_text(encoding="utf-8")
            if path.suffix == ".gltf":
                json.loads(text)
            else:
                assert text.rstrip().endswith("</html>"), path
        checked += 1
    return checked


def _read_line(process: subprocess.Popen[bytes], deadline: float) -> str:
    """The next stderr line of ``process`` ('' at its end or the deadline)."""
    assert process.stderr is not None
    line = b""
    while not line.endswith(b"\n"):
        left = deadline - time.monotonic()
        if left <= 0:
            return ""
        ready, _, _ = select.select([process.stderr], [], [], min(left, 1.0))
        if not ready:
            if process.poll() is not None and not select.select([process.stderr], [], [], 0)[0]:
                return line.decode(errors="replace")
            continue
        byte = os.read(process.stderr.fileno(), 1)
        if not byte:
            return line.decode(errors="replace")
        line += byte
    return line.decode(errors="replace")


def _kill_at_commit(arguments: list[str], cwd: Path, skip: int) -> tuple[Path, Path]:
    """Run ``arguments`` with the pause hook, let ``skip`` commits through, SIGKILL the
    process group at the next; returns (temporary, destination) of the commit it died at."""
    process = subprocess.Popen(
        _command(*arguments),
        cwd=cwd,
        env=_environment(**{PAUSE_VARIABLE: "commit"}),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    seen: list[str] = []
    try:
        deadline = time.monotonic() + TIMEOUT
        passed = 0
        while True:
            line = _read_line(process, deadline)
            assert line, f"no pause seen ({passed} passed); stderr: {''.join(seen)}"
            seen.append(line)
            if not line.startswith(PAUSED):
                continue
            _wait_stopped(process.pid)
            if passed == skip:
                temp, target = line[len(PAUSED) :].rstrip("\n").split(" -> ")
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=30)
                return Path(temp), Path(target)
            passed += 1
            os.kill(process.pid, signal.SIGCONT)
    finally:
        if process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=30)
        assert process.stderr is not None
        process.stderr.close()


def _wait_stopped(pid: int) -> None:
    """Until ``pid`` is stopped (the hook stops itself right after its line)."""
    for _ in range(500):
        with open(f"/proc/{pid}/stat", encoding="ascii") as handle:
            if handle.read().rsplit(")", 1)[1].split()[0] == "T":
                return
        time.sleep(0.01)
    raise AssertionError(f"process {pid} did not stop at the commit")


def _run(arguments: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        _command(*arguments),
        cwd=cwd,
        env=_environment(),
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )


# -- kill -9 ---------------------------------------------------------------------------------

KILLS = {
    # command: commits let through before the kill (gallery: mid-way through the first
    # preset's files; bake: after its first map)
    "gallery": 3,
    "bake": 1,
    "render-tile": 0,
    "fit": 0,
}


@pytest.mark.parametrize("command", list(KILLS))
def test_kill_9_mid_write_leaves_whole_files_and_the_rerun_cleans_up(
    command: str, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    arguments = _arguments(command, tmp_path, out)
    temp, target = _kill_at_commit(arguments, tmp_path, KILLS[command])
    assert temp.is_file() and temp.parent == target.parent, (temp, target)
    assert not target.exists()  # the commit it was killed at never happened
    # the one it was killed at, and those staged with it not yet committed (bake commits its
    # maps together); every other file is whole
    assert temp in _temporaries(out)
    _check_whole(out)

    rerun = _run(arguments, tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert _temporaries(out) == [], "the rerun left the killed run's temporary file"
    assert target.is_file()
    assert _check_whole(out) >= 1


def test_gui_save_killed_mid_write_keeps_the_old_file(tmp_path: Path) -> None:
    """The GUI's File > Save (``designer.gui.actions.save_file``, no window) killed between
    writing the new design and renaming it: the old file is untouched, and the next save
    removes the killed one's temporary file."""
    target = tmp_path / "design.json"
    shutil.copy(PRESETS / "default.json", target)
    before = target.read_bytes()
    script = (
        "import sys\n"
        "from designer.gui.actions import save_file\n"
        "from designer.gui.session import Session\n"
        "from designer.gui.state import AppState\n"
        "from designer.spec import load_spec, replace\n"
        "spec = replace(load_spec(sys.argv[1]), name='saved')\n"
        "session = Session(state=AppState.new(spec, path=sys.argv[1]))\n"
        "assert save_file(session)\n"
    )
    state = tmp_path / "state"
    arguments = ["-c", script, str(target)]
    process_env = {"GABOR_DESIGNER_STATE_DIR": str(state)}
    process = subprocess.Popen(
        [sys.executable, *arguments],
        cwd=tmp_path,
        env=_environment(**{PAUSE_VARIABLE: "commit"}, **process_env),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        line = _read_line(process, time.monotonic() + TIMEOUT)
        assert line.startswith(PAUSED), line
        _wait_stopped(process.pid)
        temp = Path(line[len(PAUSED) :].split(" -> ")[0])
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=30)
        assert process.stderr is not None
        process.stderr.close()
    assert target.read_bytes() == before
    assert temp.is_file() and temp.parent == tmp_path
    saved = json.loads(temp.read_text(encoding="utf-8"))  # complete, just never renamed
    assert saved["name"] == "saved"
    again = subprocess.run(
        [sys.executable, *arguments],
        cwd=tmp_path,
        env=_environment(**process_env),
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert again.returncode == 0, again.stderr
    assert json.loads(target.read_text(encoding="utf-8"))["name"] == "saved"
    assert _temporaries(tmp_path) == []


# -- full disk, read-only folder -------------------------------------------------------------


@contextlib.contextmanager
def _tmpfs(folder: Path, size: str) -> Iterator[Path]:
    """A tmpfs of ``size`` mounted at ``folder`` (skips where mounting is not permitted)."""
    folder.mkdir(parents=True, exist_ok=True)
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
        capture_output=True,
        text=True,
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs (needs root): {mounted.stderr.strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=True)


def _fill(folder: Path, leave: int) -> None:
    """Fill the file system of ``folder`` but for about ``leave`` bytes."""
    filler = folder / "filler"
    with open(filler, "wb") as handle:
        with contextlib.suppress(OSError):
            while True:
                handle.write(b"\0" * 65536)
                handle.flush()
    with contextlib.suppress(OSError):
        with open(filler, "ab") as handle:
            while True:
                handle.write(b"\0" * 4096)
                handle.flush()
    os.truncate(filler, max(0, filler.stat().st_size - leave))


def _assert_one_line_exit_2(result: subprocess.CompletedProcess[str], words: str) -> None:
    """Exit 2 and stderr exactly one error line naming the cause (a progress bar stopped by
    the error clears itself: designer.progress)."""
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 2, result.stderr
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    assert words in lines[0].lower(), lines
    assert "Traceback" not in result.stderr


FULL_DISK_ROOM = {
    # command: bytes left free, so that some files fit and a later one does not
    "gallery": 40_000,
    "bake": 20_000,
    "render-tile": 8_000,
    "fit": 0,
}


@pytest.mark.parametrize("command", list(FULL_DISK_ROOM))
def test_full_disk_is_one_line_exit_2_and_nothing_partial(command: str, tmp_path: Path) -> None:
    with _tmpfs(tmp_path / "disk", "1m") as disk:
        _fill(disk, FULL_DISK_ROOM[command])
        out = disk / "out"
        result = _run(_arguments(command, tmp_path, out), tmp_path)
        _assert_one_line_exit_2(result, "no space left on device")
        if out.exists():
            assert _temporaries(out) == []
            _check_whole(out)


@pytest.mark.parametrize("command", list(FULL_DISK_ROOM))
def test_read_only_output_folder_is_one_line_exit_2(command: str, tmp_path: Path) -> None:
    with _tmpfs(tmp_path / "disk", "4m") as disk:
        out = disk / "out"
        out.mkdir()
        subprocess.run(["mount", "-o", "remount,ro", str(disk)], check=True)
        result = _run(_arguments(command, tmp_path, out), tmp_path)
        _assert_one_line_exit_2(result, "read-only file system")
        assert list(out.iterdir()) == []
