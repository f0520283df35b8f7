"""Scale-out figures: a gallery on the local pool vs a local 2-worker Dask cluster, and a huge
tiled render (seconds, peak memory per process).

Run: ``.venv/bin/python bench/bench_cluster.py [--size 256] [--side 16384] [--tile 1024]``.
Everything runs on this machine (the cluster is ``LocalCluster(host="127.0.0.1")``), so the
cluster cannot be faster than the pool here: the figures show its overhead. Peak memory is
each process's ``ru_maxrss`` (Linux: KiB), the client's and every worker's.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from record import append_record, headless_gl_renderer

ROOT = Path(__file__).resolve().parent.parent


def _peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _children_peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024


def _timed_tiled(spec: Any, path: Path, args: Any, **where: Any) -> tuple[Any, float]:
    """``render_tiled`` of ``spec`` at ``args.side``^2 into ``path`` (``where``: ``client=`` or
    ``jobs=``); its result and the seconds it took."""
    from designer.scaleout import render_tiled

    start = time.perf_counter()
    result = render_tiled(
        spec,
        args.side,
        args.side,
        spec.view.window,
        [path],
        tile=args.tile,
        backend=args.backend,
        **where,
    )
    return result, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--size", type=int, default=256, help="gallery render size, pixels")
    parser.add_argument("--side", type=int, default=16384, help="tiled render side, pixels")
    parser.add_argument("--tile", type=int, default=1024, help="tile side, pixels")
    parser.add_argument("--backend", default="auto", help="auto, gpu or cpu")
    parser.add_argument("--skip-gallery", action="store_true")
    args = parser.parse_args()

    from distributed import Client, LocalCluster

    import designer
    from designer.gallery import build_gallery

    figures: list[tuple[str, float, str]] = []
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores", flush=True)
    presets = sorted((ROOT / "presets").glob("*.json"))
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch)
        with (
            LocalCluster(
                n_workers=2,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
            ) as cluster,
            Client(cluster) as client,
        ):
            if not args.skip_gallery:
                start = time.perf_counter()
                build_gallery(
                    presets,
                    out / "pool",
                    args.size,
                    jobs=2,
                    force=True,
                    backend=args.backend,
                    progress=False,
                )
                pool = time.perf_counter() - start
                start = time.perf_counter()
                build_gallery(
                    presets,
                    out / "cluster",
                    args.size,
                    force=True,
                    backend=args.backend,
                    progress=False,
                    scheduler=cluster.scheduler_address,
                )
                remote = time.perf_counter() - start
                case = f"gallery of {len(presets)} presets at {args.size} px"
                figures += [
                    (f"{case}, local pool (2 jobs)", pool, "s"),
                    (f"{case}, local 2-worker cluster", remote, "s"),
                    ("cluster / pool", remote / pool, "x"),
                ]
                print(
                    f"gallery of {len(presets)} presets at {args.size} px: local pool (2 jobs) "
                    f"{pool:.1f} s, local 2-worker cluster {remote:.1f} s "
                    f"({remote / pool:.2f}x)",
                    flush=True,
                )

            spec = designer.load_spec(ROOT / "presets" / "default.json")
            path = out / "huge.exr"
            result, seconds = _timed_tiled(spec, path, args, client=client)
            workers = client.run(_peak_mib)
            size = path.stat().st_size / 2**20
            whole = args.side * args.side * 4 / 2**20
            tiled = f"{args.side}² in {result.tiles} tiles of {args.tile}²"
            figures += [
                (f"{tiled}, 2-worker cluster", seconds, "s"),
                (f"{tiled}, cluster throughput", args.side**2 / seconds / 1e6, "Msamples/s"),
                ("tiled EXR size", size, "MiB"),
                ("peak RSS, client (cluster run)", _peak_mib(), "MiB"),
                ("peak RSS, largest worker", max(workers.values()), "MiB"),
            ]
            print(
                f"tiled render {args.side}x{args.side} ({result.tiles} tiles of {args.tile}, "
                f"backend {'+'.join(result.backends)}) on the 2-worker cluster: {seconds:.1f} s "
                f"({args.side**2 / seconds / 1e6:.2f} Msamples/s), EXR {size:.0f} MiB; "
                f"the whole image would be {whole:.0f} MiB of float32",
                flush=True,
            )
            print(
                f"  peak RSS: client {_peak_mib():.0f} MiB, workers "
                + ", ".join(f"{mib:.0f} MiB" for mib in workers.values()),
                flush=True,
            )
            path.unlink()
        client_before = _peak_mib()
        result, seconds = _timed_tiled(spec, path, args, jobs=2)
        figures += [
            (f"{tiled}, local pool (2 jobs)", seconds, "s"),
            ("peak RSS, largest pool process", _children_peak_mib(), "MiB"),
        ]
        print(
            f"tiled render {args.side}x{args.side} on the local pool (2 jobs): {seconds:.1f} s; "
            f"peak RSS: client {max(client_before, _peak_mib()):.0f} MiB, largest pool process "
            f"{_children_peak_mib():.0f} MiB",
            flush=True,
        )
    sys.stdout.flush()
    backends = "+".join(result.backends)
    append_record(
        __file__,
        figures,
        gl_renderer=headless_gl_renderer() if "gpu" in backends else None,
        notes=f"everything on this machine (LocalCluster); tiled render backend {backends}",
    )


if __name__ == "__main__":
    main()
