"""Atomic writes (designer.atomic): old file or new file, never half; no temporary files left."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from designer.atomic import atomic_output, commit, staged, write_bytes, write_text


def test_write_replaces_and_leaves_no_temp_files(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    write_bytes(target, b"one")
    write_text(target, "two\n")
    assert target.read_bytes() == b"two\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_failure_keeps_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "plot.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_output(target) as temp:
        assert temp.endswith(".png") and os.path.dirname(temp) == str(tmp_path)
        Path(temp).write_bytes(b"half")
        raise RuntimeError("boom")
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["plot.png"]


def test_existing_permissions_are_kept(tmp_path: Path) -> None:
    target = tmp_path / "spec.json"
    target.write_text("{}")
    target.chmod(0o640)
    write_text(target, "[]")
    assert stat.S_IMODE(target.stat().st_mode) == 0o640


def test_new_file_gets_the_umask_mode(tmp_path: Path) -> None:
    umask = os.umask(0o022)
    try:
        write_text(tmp_path / "new.json", "{}")
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "new.json").stat().st_mode) == 0o644  # not mkstemp's 0o600


def test_staged_files_commit_together_or_not_at_all(tmp_path: Path) -> None:
    first, second = tmp_path / "a.txt", tmp_path / "b.txt"
    with pytest.raises(OSError), staged(first) as temp_a:
        Path(temp_a).write_text("a")
        with staged(second) as temp_b:
            Path(temp_b).write_text("b")
            raise OSError("disk full")
    assert os.listdir(tmp_path) == []
    with staged(first) as temp_a, staged(second) as temp_b:
        Path(temp_a).write_text("a")
        Path(temp_b).write_text("b")
        commit(temp_a, first)
        commit(temp_b, second)
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "b.txt"]


def test_missing_directory_is_an_os_error(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        write_text(tmp_path / "missing" / "x.json", "{}")


def test_stale_temporaries_of_dead_writers_only_are_removed(tmp_path: Path) -> None:
    """A temporary file whose writer (pid@host in its name) is dead goes; one of a live
    process, of another host, or not of this naming stays."""
    import socket
    import subprocess
    import sys

    from designer.atomic import remove_stale_temporaries

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    host = "".join(c if c.isalnum() or c == "-" else "-" for c in socket.gethostname())[:48]
    names = {
        "dead": f".a.abc123_x.{dead.pid}@{host}.tmp.png",
        "live": f".b.abc123_x.{os.getppid()}@{host}.tmp.json",
        "mine": f".c.abc123_x.{os.getpid()}@{host}.tmp",
        "elsewhere": f".d.abc123_x.{dead.pid}@another-host.tmp.exr",
        "old style": ".e.abc123_x.tmp.png",
    }
    for name in names.values():
        (tmp_path / name).write_text("x")
    removed = remove_stale_temporaries(tmp_path)
    assert removed == [str(tmp_path / names["dead"])]
    assert sorted(os.listdir(tmp_path)) == sorted(v for k, v in names.items() if k != "dead")
    # the name staged() makes is of this form, and a new staging sweeps the directory
    with staged(tmp_path / "f.png") as temp:
        assert Path(temp).name.endswith(f".{os.getpid()}@{host}.tmp.png")
