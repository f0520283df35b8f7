"""Time ``displace``: seconds per million vertices of the noise evaluation, the normals and the
file, on a subdivided sphere for each mapping, on both backends (numpy reference; GPU: the
compute pass of ``designer.material.gpu_values``, its program compiled by a first warm-up
call, not timed)::

    python bench/bench_displace.py                      # sphere, levels 2 and 3, all mappings
    python bench/bench_displace.py --levels 4 --mapping surface --backend gpu
    python bench/bench_displace.py --preset presets/surface-plaster.json
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

from record import append_record

import designer
from designer.material.displace import displace_mesh, subdivided_mesh
from designer.material.mesh_files import write_mesh
from designer.spec import replace

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--preset", default=str(ROOT / "presets" / "surface-plaster.json"))
    parser.add_argument("--mesh", default="sphere")
    parser.add_argument("--levels", type=int, nargs="+", default=[2, 3])
    parser.add_argument("--mapping", nargs="+", default=["surface", "solid", "uv"])
    parser.add_argument("--backend", nargs="+", default=["cpu", "gpu"], choices=["cpu", "gpu"])
    args = parser.parse_args()
    ctx = None
    if "gpu" in args.backend:
        from designer.api import shared_gpu_renderer

        ctx = shared_gpu_renderer().ctx
        ctx.__enter__()  # current, as designer.gpu.context.in_own_context makes it
    base = designer.load_spec(args.preset)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"displace {base.name!r} on {args.mesh}, {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cpus, load {load:.1f}"
    )
    figures: list[tuple[str, float, str]] = []
    for levels in args.levels:
        source = subdivided_mesh(args.mesh, levels)
        millions = source.vertex_count / 1e6
        for mapping in args.mapping:
            material = {**base.material.model_dump(mode="json"), "mapping": mapping}
            spec = replace(base, material=material)
            for backend in args.backend:
                context = ctx if backend == "gpu" else None
                if context is not None:  # compile the program outside the timing
                    displace_mesh(spec, subdivided_mesh(args.mesh, 0), 0.05, ctx=context)
                start = time.perf_counter()
                displaced = displace_mesh(spec, source, amplitude=0.05, ctx=context)
                middle = time.perf_counter()
                with tempfile.TemporaryDirectory(prefix="bench-displace-") as temp:
                    write_mesh(
                        Path(temp) / "mesh.glb", spec, displaced.mesh, displaced.values, 1024, "cpu"
                    )
                end = time.perf_counter()
                per_million = (middle - start) / millions
                print(
                    f"  level {levels} ({source.vertex_count:,} vertices), {mapping}, {backend}: "
                    f"displace {middle - start:6.2f} s ({per_million:.1f} s per million "
                    f"vertices), GLB {end - middle:.2f} s"
                )
                case = f"{args.mesh} level {levels}, {mapping}, {backend}"
                figures += [
                    (f"{case}, displace per million vertices", per_million, "s"),
                    (f"{case}, GLB with material", end - middle, "s"),
                ]
    append_record(
        __file__, figures, notes=f"displace {base.name} on {args.mesh} ({', '.join(args.backend)})"
    )


if __name__ == "__main__":
    main()
