"""Time the displaced material previews against the bump-only preview, in the same run: the
frame time of ``MaterialPreviewRenderer.render`` with ``method="bump"`` (no footprint
filtering, as the displaced methods), ``"tessellated"`` and ``"per-pixel"``, on the sphere and
the plane, the median of a few frames after one warm-up frame (which compiles the programs)::

    python bench/bench_displace_preview.py                 # 128 px, sphere and plane
    python bench/bench_displace_preview.py --size 256 --frames 5 --amplitude 0.03
    python bench/bench_displace_preview.py --preset presets/surface-plaster.json --mapping uv
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

from record import append_record

import designer
from designer.material.meshes import builtin_mesh
from designer.material.preview import DISPLACEMENT_METHODS, MaterialPreviewRenderer
from designer.spec import replace

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--preset", default=str(ROOT / "presets" / "solid-isotropic.json"))
    parser.add_argument("--mapping", default="solid")
    parser.add_argument("--meshes", nargs="+", default=["sphere", "plane"])
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--frames", type=int, default=3)
    parser.add_argument("--amplitude", type=float, default=0.03)
    args = parser.parse_args()
    import moderngl

    ctx = moderngl.create_standalone_context(backend="egl", require=430)
    renderer = MaterialPreviewRenderer(ctx)
    base = designer.load_spec(args.preset)
    material = base.material.model_dump(mode="json")
    material["displacement"] = {"amplitude": args.amplitude, "midlevel": 0.0}
    spec = replace(base, material=material)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"displaced preview of {spec.name!r} ({args.mapping}), {args.size} px, A = "
        f"{args.amplitude}, {platform.processor() or platform.machine()}, {os.cpu_count()} "
        f"cpus, {ctx.info['GL_RENDERER']}, load {load:.1f}"
    )
    figures: list[tuple[str, float, str]] = []
    for mesh_name in args.meshes:
        mesh = builtin_mesh(mesh_name)
        times: dict[str, float] = {}
        for method in DISPLACEMENT_METHODS:
            renderer.render(spec, mesh, args.mapping, args.size, antialias=False, method=method)
            frames = []
            for _ in range(args.frames):
                start = time.perf_counter()
                renderer.render(spec, mesh, args.mapping, args.size, antialias=False, method=method)
                frames.append(time.perf_counter() - start)
            times[method] = statistics.median(frames)
        primitives = renderer.tessellated_primitives(spec, mesh, args.mapping, args.size)
        print(
            f"  {mesh_name} ({mesh.triangle_count} triangles, {primitives} tessellated): "
            + ", ".join(f"{m} {1e3 * t:.0f} ms" for m, t in times.items())
        )
        for method, seconds in times.items():
            figures.append(
                (f"{mesh_name} {args.size} px, {method} frame time", 1e3 * seconds, "ms")
            )
        for method in ("tessellated", "per-pixel"):
            ratio = times[method] / times["bump"]
            figures.append((f"{mesh_name}, {method} / bump", ratio, "x"))
        figures.append((f"{mesh_name}, tessellated triangles", float(primitives), "triangles"))
    renderer.release()
    append_record(
        __file__,
        figures,
        gl_renderer=str(ctx.info["GL_RENDERER"]),
        notes=f"displaced preview of {spec.name} ({args.mapping}), A {args.amplitude}, "
        f"{args.size} px, median of {args.frames} frames; load {load:.1f}",
    )


if __name__ == "__main__":
    main()
