"""Recovery file, autosave throttling and preset listing (no window)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from designer.gui import files
from designer.spec import NoiseSpec, load_spec, parse_spec, replace, save_spec

DEFAULT = Path(__file__).resolve().parents[2] / "presets" / "default.json"


@pytest.fixture
def state_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "state"
    monkeypatch.setenv(files.STATE_DIR_ENV, str(folder))
    return folder


@pytest.fixture
def spec() -> NoiseSpec:
    return load_spec(DEFAULT)


def test_state_dir_override(state_dir: Path) -> None:
    assert files.state_dir() == state_dir
    assert files.recovery_path() == state_dir / "recovery.json"


def test_state_dir_default(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.delenv(files.STATE_DIR_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert files.state_dir() == tmp_path / "gabor-designer"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert files.state_dir() == Path.home() / ".cache" / "gabor-designer"


def test_recovery_round_trip(state_dir: Path, spec: NoiseSpec) -> None:
    assert files.read_recovery() is None
    path = files.write_recovery(spec, "some/file.json", now=123.0)
    assert path.is_file()
    envelope = json.loads(path.read_text())
    assert envelope["format"] == files.RECOVERY_FORMAT
    parse_spec(envelope["spec"])
    recovery = files.read_recovery()
    assert recovery is not None
    assert recovery.spec == spec
    assert recovery.source == "some/file.json"
    assert recovery.written_at == 123.0
    files.clear_recovery()
    assert files.read_recovery() is None
    files.clear_recovery()  # removing twice is fine


def test_damaged_recovery_is_ignored(state_dir: Path) -> None:
    state_dir.mkdir()
    files.recovery_path().write_text("{not json")
    assert files.read_recovery() is None
    files.recovery_path().write_text(json.dumps({"format": "other"}))
    assert files.read_recovery() is None
    files.recovery_path().write_text(
        json.dumps({"format": files.RECOVERY_FORMAT, "spec": {"name": "x"}})
    )
    assert files.read_recovery() is None


def test_find_recovery_newer_than_source(state_dir: Path, spec: NoiseSpec, tmp_path: Path) -> None:
    source = tmp_path / "design.json"
    save_spec(spec, source)
    changed = replace(spec, seed=7)
    mtime = os.stat(source).st_mtime
    files.write_recovery(changed, str(source), now=mtime + 10)
    offer = files.find_recovery(str(source))
    assert offer is not None and offer.spec == changed
    # Stale: older than the file.
    files.write_recovery(changed, str(source), now=mtime - 10)
    assert files.find_recovery(str(source)) is None
    # Same design as on disk: nothing to recover.
    files.write_recovery(spec, str(source), now=mtime + 10)
    assert files.find_recovery(str(source)) is None
    # No file given, or the file is gone: offered.
    files.write_recovery(changed, None, now=1.0)
    assert files.find_recovery(None) is not None
    assert files.find_recovery(str(tmp_path / "gone.json")) is not None


def test_autosaver_throttles_and_clears(state_dir: Path, spec: NoiseSpec) -> None:
    now = [0.0]
    saver = files.Autosaver(interval=3.0, clock=lambda: now[0])
    assert not saver.update(spec, None, dirty=False)
    assert files.read_recovery() is None
    assert saver.update(spec, None, dirty=True)
    changed = replace(spec, seed=1)
    now[0] = 1.0
    assert not saver.update(changed, None, dirty=True)  # too soon
    now[0] = 3.5
    assert saver.update(changed, None, dirty=True)
    now[0] = 10.0
    assert not saver.update(changed, None, dirty=True)  # unchanged
    recovery = files.read_recovery()
    assert recovery is not None and recovery.spec == changed
    assert not saver.update(changed, None, dirty=False)  # saved: recovery removed
    assert files.read_recovery() is None
    assert saver.writes == 2


def test_list_presets(tmp_path: Path, spec: NoiseSpec) -> None:
    save_spec(replace(spec, name="beta"), tmp_path / "b.json")
    save_spec(replace(spec, name="alpha"), tmp_path / "a.json")
    (tmp_path / "broken.json").write_text('{"format": "gabor-noise-spec"}')
    (tmp_path / "notes.txt").write_text("ignored")
    presets = files.list_presets(tmp_path)
    assert [p.path.name for p in presets] == ["a.json", "b.json", "broken.json"]
    assert [p.name for p in presets] == ["alpha", "beta", "broken"]
    assert presets[2].spec is None and presets[2].error is not None
    assert "broken.json" in presets[2].error
    assert files.list_presets(tmp_path / "missing") == []


def test_default_presets_dir_has_default() -> None:
    assert (files.default_presets_dir() / "default.json").is_file()
