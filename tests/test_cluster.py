"""Scale-out on a real Dask cluster: a scheduler and two workers on 127.0.0.1, started here.

One module-scoped cluster (``python -m dask scheduler`` and two ``python -m dask worker
--no-nanny`` processes, so each worker is a process of its own that a test can SIGKILL) serves
every test; it reaches no other address. Galleries and tiled renders are tiny (two or three
presets, 48 to 96 pixels, the CPU backend) to keep the module's time low. The worker-kill test
runs last (it leaves one worker).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

distributed = pytest.importorskip("distributed")

import designer  # noqa: E402
from designer.cli import app  # noqa: E402
from designer.gallery import GalleryResult, build_gallery  # noqa: E402
from designer.imageio import read_image, read_render_info  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PRESETS = ROOT / "presets"
SMALL = ["default.json", "stripes.json", "two-bands.json"]
HOST = "127.0.0.1"


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind((HOST, 0))
        return int(probe.getsockname()[1])


class Cluster:
    """A scheduler and named workers, each a subprocess of this test run."""

    def __init__(self) -> None:
        self.port = _free_port()
        self.address = f"tcp://{HOST}:{self.port}"
        self.workers: dict[str, subprocess.Popen[bytes]] = {}
        env = {**os.environ, "PYTHONWARNINGS": "ignore"}
        command = [sys.executable, "-m", "dask", "scheduler", "--host", HOST]
        command += ["--port", str(self.port), "--no-dashboard"]
        self.scheduler = subprocess.Popen(command, env=env, stderr=subprocess.DEVNULL)
        self.env = env

    def start_worker(self, name: str) -> None:
        command = [sys.executable, "-m", "dask", "worker", self.address, "--name", name]
        command += ["--nthreads", "1", "--no-nanny", "--no-dashboard", "--host", HOST]
        self.workers[name] = subprocess.Popen(command, env=self.env, stderr=subprocess.DEVNULL)

    def client(self) -> Any:
        return distributed.Client(self.address, set_as_default=False, timeout="30s")

    def stop(self) -> None:
        for process in [*self.workers.values(), self.scheduler]:
            if process.poll() is None:
                process.terminate()
        for process in [*self.workers.values(), self.scheduler]:
            try:
                process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


@pytest.fixture(scope="module")
def cluster() -> Iterator[Cluster]:
    running = Cluster()
    try:
        for name in ("w0", "w1"):
            running.start_worker(name)
        with running.client() as client:
            client.wait_for_workers(2, timeout=90)
        yield running
    finally:
        running.stop()


def _presets(directory: Path, names: list[str]) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    return [Path(shutil.copy(PRESETS / name, directory / name)) for name in names]


def _build(presets: list[Path], out: Path, size: int, **options: Any) -> GalleryResult:
    return build_gallery(presets, out, size=size, backend="cpu", progress=False, **options)


def _key(path: Path) -> dict[str, Any]:
    record = json.loads(path.read_text())
    record.pop("render_seconds")  # wall time: differs run to run
    return dict(record)


def _pixels(path: Path) -> np.ndarray[Any, Any]:
    return read_image(path)[0]


# -- gallery ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def galleries(cluster: Cluster, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    base = tmp_path_factory.mktemp("galleries")
    presets = _presets(base / "presets", SMALL[:2])
    local = _build(presets, base / "local", 48)
    remote = _build(presets, base / "cluster", 48, scheduler=cluster.address)
    return {"presets": presets, "local": local, "cluster": remote, "base": base}


def test_gallery_on_cluster_is_bit_identical_to_local(galleries: dict[str, Any]) -> None:
    local, remote = galleries["local"], galleries["cluster"]
    assert [p.status for p in local.presets] == ["rendered", "rendered"]
    assert [p.status for p in remote.presets] == ["rendered", "rendered"]
    assert remote.exit_status == 0
    for mine, theirs in zip(local.presets, remote.presets, strict=True):
        here, there = mine.files(local.out_dir), theirs.files(remote.out_dir)
        # EXR pixel data bit for bit, and the cache entries (key, fidelity, size, backend)
        assert np.array_equal(_pixels(here["exr"]), _pixels(there["exr"]))
        assert _key(here["key"]) == _key(there["key"])
        assert here["png"].read_bytes() == there["png"].read_bytes()


def test_cache_works_across_local_and_cluster(cluster: Cluster, galleries: dict[str, Any]) -> None:
    presets, base = galleries["presets"], galleries["base"]
    # the cluster finds the local run's outputs up to date, and the local run the cluster's
    again_remote = _build(presets, base / "local", 48, scheduler=cluster.address)
    again_local = _build(presets, base / "cluster", 48)
    assert [p.status for p in again_remote.presets] == ["cached", "cached"]
    assert [p.status for p in again_local.presets] == ["cached", "cached"]


def test_failing_preset_on_a_worker_is_reported_like_a_local_failure(
    cluster: Cluster, tmp_path: Path
) -> None:
    presets = _presets(tmp_path / "presets", SMALL[:1])
    raw = json.loads(presets[0].read_text())
    raw["name"] = "too-far"  # valid, but beyond the renderer's int32 cell range: fails to render
    raw["view"]["window"] = [1e12, 1e12, 1e12 + 256, 1e12 + 256]
    far = tmp_path / "presets" / "too-far.json"
    far.write_text(json.dumps(raw))
    local = _build([presets[0], far], tmp_path / "local", 48)
    remote = _build([presets[0], far], tmp_path / "cluster", 48, scheduler=cluster.address)
    for result in (local, remote):
        assert [p.status for p in result.presets] == ["rendered", "failed"]
        assert result.presets[1].failure == "render"
        assert result.exit_status == 1
    assert remote.presets[1].error == local.presets[1].error
    assert not (tmp_path / "cluster" / "too-far" / ".key").exists()


# -- tiled render ----------------------------------------------------------------------------


def test_tiled_render_on_cluster_matches_local_and_whole(cluster: Cluster, tmp_path: Path) -> None:
    spec_path = str(PRESETS / SMALL[0])
    common = ["render", spec_path, "--size", "160x96", "--tile", "64", "--backend", "cpu"]
    runner = CliRunner()
    local = runner.invoke(app, [*common, "-o", str(tmp_path / "local.exr")])
    remote = runner.invoke(
        app, [*common, "-o", str(tmp_path / "cluster.exr"), "--scheduler", cluster.address]
    )
    assert local.exit_code == 0, local.output
    assert remote.exit_code == 0, remote.output
    assert "6 tiles of 64x64" in remote.output
    here, there = _pixels(tmp_path / "local.exr"), _pixels(tmp_path / "cluster.exr")
    assert np.array_equal(here, there)
    # tiles sample the whole image's pixel centres: the CPU reference's own render, bit for bit
    whole = designer.render(designer.load_spec(spec_path), 160, 96, backend="cpu")
    assert np.array_equal(there[:, :, 0], whole)
    import OpenImageIO as oiio

    image = oiio.ImageInput.open(str(tmp_path / "cluster.exr"))
    try:
        spec = image.spec()
        assert (spec.tile_width, spec.tile_height) == (64, 64)
        assert spec.get_string_attribute("compression") == "zip"
    finally:
        image.close()
    assert read_render_info(tmp_path / "cluster.exr")["backend"] == "cpu"
    assert designer.load_spec(spec_path) == designer.imageio.read_spec_from_image(
        tmp_path / "cluster.exr"
    )


def test_bake_of_many_specs_on_cluster_matches_local(cluster: Cluster, tmp_path: Path) -> None:
    specs = [str(PRESETS / "tileable-fabric.json"), str(PRESETS / "tileable-stone-floor.json")]
    common = ["bake", *specs, "--size", "32", "--backend", "cpu"]
    runner = CliRunner()
    local = runner.invoke(app, [*common, "-o", str(tmp_path / "local")])
    remote = runner.invoke(
        app, [*common, "-o", str(tmp_path / "cluster"), "--scheduler", cluster.address]
    )
    assert local.exit_code == 0, local.output
    assert remote.exit_code == 0, remote.output
    heights = sorted(path.name for path in (tmp_path / "cluster").glob("*_height.exr"))
    assert len(heights) == 2
    for name in heights:
        here = _pixels(tmp_path / "local" / name)
        assert np.array_equal(here, _pixels(tmp_path / "cluster" / name))
    pngs = sorted(path.name for path in (tmp_path / "local").glob("*.png"))
    assert pngs == sorted(path.name for path in (tmp_path / "cluster").glob("*.png"))
    for name in pngs:
        here_png = _pixels(tmp_path / "local" / name)
        assert np.array_equal(here_png, _pixels(tmp_path / "cluster" / name))


# -- faults ----------------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["gallery", "render", "bake"])
def test_unreachable_scheduler_is_one_line_exit_2_nothing_written(
    command: str, tmp_path: Path
) -> None:
    import dask

    nobody = f"tcp://{HOST}:{_free_port()}"  # nothing listens there
    out = tmp_path / "out"
    arguments = {
        "gallery": ["gallery", str(PRESETS / SMALL[0]), "-o", str(out), "--size", "32"],
        "render": ["render", str(PRESETS / SMALL[0]), "-o", str(out / "a.exr"), "-s", "64"],
        "bake": ["bake", str(PRESETS / "tileable-fabric.json"), "-o", str(out), "-s", "32"],
    }[command]
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        result = CliRunner().invoke(app, [*arguments, "--scheduler", nobody])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"error: --scheduler {nobody}: cannot reach the Dask scheduler")
    assert not out.exists()


def test_ctrl_c_cancels_the_cluster_run_cleanly(cluster: Cluster, tmp_path: Path) -> None:
    """SIGINT to ``gallery --scheduler`` while a preset renders on a worker: one line, exit
    130, the cluster's queue emptied, and every file in the output whole (no temporary left;
    a preset with its cache key has all of its files)."""
    presets = _presets(tmp_path / "presets", SMALL)
    out = tmp_path / "out"
    command = [sys.executable, "-c", "from designer.cli import main; main()", "gallery"]
    command += [*map(str, presets), "-o", str(out), "--size", "256", "--backend", "cpu"]
    command += ["--scheduler", cluster.address]
    with cluster.client() as watcher:
        run = subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path
        )
        try:
            deadline = time.monotonic() + 60
            seen = False
            while not seen and time.monotonic() < deadline and run.poll() is None:
                keys = [str(k) for ks in watcher.processing().values() for k in ks]
                seen = any(key.startswith("gallery-") for key in keys)
                time.sleep(0.02)
            assert seen, "no preset was seen running on a worker"
            run.send_signal(signal.SIGINT)
            _, stderr = run.communicate(timeout=30)
        finally:
            if run.poll() is None:
                run.kill()
                run.wait()
        assert run.returncode == 130, stderr
        lines = [line for line in stderr.splitlines() if line.startswith("error:")]
        assert lines == [
            "error: interrupted: queued work cancelled; the files written so far are complete"
        ], stderr
        assert "Traceback" not in stderr
        for _ in range(100):  # the client's futures were released: nothing left queued
            if not any(watcher.processing().values()):
                break
            time.sleep(0.1)
        assert not any(watcher.processing().values()), watcher.processing()

        async def drained(dask_worker: Any) -> bool:
            """Resolves when the task already running on this worker has returned (its files
            committed): a no-op queued behind it on the worker's one thread has run. Local,
            so that it is pickled by value (workers cannot import this module)."""
            import asyncio

            await asyncio.wrap_future(dask_worker.executors["default"].submit(bool))
            return True

        # a task that was already running finishes on its worker, atomically: wait for that
        assert all(watcher.run(drained).values())
        idle = watcher.run(lambda dask_worker: dask_worker.state.executing_count)
        assert not any(idle.values()), idle
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]
    for key in out.rglob(".key"):
        stem = key.parent.name
        for suffix in (".exr", ".png", ".json"):
            assert (key.parent / f"{stem}{suffix}").is_file(), (stem, suffix)


def test_killed_worker_has_its_tasks_retried(cluster: Cluster, tmp_path: Path) -> None:
    """SIGKILL the worker running a preset mid-run: the run completes, same pixels as local."""
    presets = _presets(tmp_path / "presets", SMALL)
    outcome: dict[str, GalleryResult] = {}

    def run() -> None:
        outcome["result"] = _build(presets, tmp_path / "cluster", 96, scheduler=cluster.address)

    thread = threading.Thread(target=run)
    killed = None
    with cluster.client() as watcher:
        names = {
            address: info["name"] for address, info in watcher.scheduler_info()["workers"].items()
        }
        thread.start()
        deadline = time.monotonic() + 60
        while killed is None and time.monotonic() < deadline and thread.is_alive():
            for address, keys in watcher.processing().items():
                if keys and any(str(key).startswith("gallery-") for key in keys):
                    killed = names[address]
                    break
            else:
                time.sleep(0.02)
        assert killed is not None, "no preset was seen running on a worker"
        cluster.workers[killed].send_signal(signal.SIGKILL)
        cluster.workers[killed].wait(timeout=10)
        thread.join(timeout=180)
        assert not thread.is_alive()
        assert len(watcher.scheduler_info()["workers"]) == 1
    result = outcome["result"]
    assert [p.status for p in result.presets] == ["rendered"] * 3, [p.error for p in result.presets]
    assert result.exit_status == 0
    local = _build(presets, tmp_path / "local", 96)
    for mine, theirs in zip(local.presets, result.presets, strict=True):
        here, there = mine.files(local.out_dir), theirs.files(result.out_dir)
        assert np.array_equal(_pixels(here["exr"]), _pixels(there["exr"]))
    with contextlib.suppress(OSError):
        assert not list((tmp_path / "cluster").rglob("*.tmp*"))  # nothing half-written


def test_killed_scheduler_is_one_line_exit_2_and_the_cache_stays_whole(tmp_path: Path) -> None:
    """SIGKILL the scheduler while ``gallery --scheduler`` has a preset running: the command
    ends with one line and exit 2 (not a hang, not every preset failed, not Dask's
    tracebacks), and what it left in the output is a whole cache: every key file is valid
    JSON and its preset has all its files, and a local rerun takes those as cached and leaves
    no temporary file. A cluster of its own (this one dies)."""
    own = Cluster()
    try:
        own.start_worker("solo")
        with own.client() as client:
            client.wait_for_workers(1, timeout=90)
        presets = _presets(tmp_path / "presets", SMALL)
        out = tmp_path / "out"
        command = [sys.executable, "-c", "from designer.cli import main; main()", "gallery"]
        command += [*map(str, presets), "-o", str(out), "--size", "256", "--backend", "cpu"]
        command += ["--scheduler", own.address]
        env = {**own.env, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "3s"}
        with own.client() as watcher:
            run = subprocess.Popen(
                command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
            )
            try:
                deadline = time.monotonic() + 60
                seen = False
                while not seen and time.monotonic() < deadline and run.poll() is None:
                    keys = [str(k) for ks in watcher.processing().values() for k in ks]
                    seen = any(key.startswith("gallery-") for key in keys)
                    time.sleep(0.02)
                assert seen, "no preset was seen running on the worker"
                own.scheduler.send_signal(signal.SIGKILL)
                own.scheduler.wait(timeout=10)
                _, stderr = run.communicate(timeout=120)
            finally:
                if run.poll() is None:
                    run.kill()
                    run.wait()
    finally:
        own.stop()
    assert run.returncode == 2, stderr
    lines = [line for line in stderr.splitlines() if line.startswith("error:")]
    assert len(lines) == 1, stderr
    assert "scheduler" in lines[0] and own.address in lines[0], lines
    assert "Traceback" not in stderr
    keys = sorted(out.rglob(".key"))
    for key in keys:
        json.loads(key.read_text())
        stem = key.parent.name
        for suffix in (".exr", ".png", ".json"):
            assert (key.parent / f"{stem}{suffix}").is_file(), (stem, suffix)
    # the local run takes up the cache as it is, finishes the rest, and leaves no temporary
    # file (one the worker left when it was stopped mid-write is a dead writer's: swept)
    again = _build(presets, out, 256)
    assert again.exit_status == 0
    assert len(again.by_status("cached")) == len(keys)
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]
