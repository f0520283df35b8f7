"""Throughput of the numpy reference at the contract's Lagae demo parameters.

Prints Msamples/s for 256^2 and 512^2 renders, isotropic and anisotropic (best of several
runs, after one warm-up). For scale: the paper authors' single-threaded C++ demo does about
0.29 Msamples/s isotropic and 0.39 anisotropic on this kind of machine.

Usage: ``python bench/bench_reference.py [--repeats N]``
"""

from __future__ import annotations

import argparse
import time

from record import append_record
from rich.console import Console
from rich.table import Table

from designer.params import noise_params, pixel_centers
from designer.reference import render_slice
from designer.spec import NoiseSpec, parse_spec

PAPER_CPP = {"isotropic": 0.29, "anisotropic": 0.39}


def lagae_spec(orientation: tuple[float, float]) -> NoiseSpec:
    """The 2009 demo in noise units (pixels): a = 0.05, F0 = 0.0625, 64 impulses/kernel."""
    return parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 1,
            "name": "lagae-demo",
            "kernel": {"bandwidth": 0.05, "truncation": 0.05, "impulses_per_kernel": 64},
            "regions": [{"frequency": [0.0625, 0.0625], "orientation": list(orientation)}],
        }
    )


def measure(spec: NoiseSpec, size: int, repeats: int) -> float:
    """Best Msamples/s of ``repeats`` renders of the window [0, 0, size, size]."""
    params = noise_params(spec)
    x_centers, y_centers = pixel_centers((0.0, 0.0, float(size), float(size)), size, size)
    render_slice(params, x_centers, y_centers)  # warm-up
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        render_slice(params, x_centers, y_centers)
        best = min(best, time.perf_counter() - start)
    return size * size / best / 1e6


def main() -> None:
    """Print the benchmark table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    table = Table(title="numpy reference, Lagae demo parameters (Msamples/s, best of runs)")
    for column in ("kind", "size", "reference", "paper C++", "ratio"):
        table.add_column(column, justify="right")
    cases = {"isotropic": (0.0, 360.0), "anisotropic": (45.0, 45.0)}
    figures = []
    for kind, orientation in cases.items():
        spec = lagae_spec(orientation)
        for size in (256, 512):
            rate = measure(spec, size, args.repeats)
            figures.append((f"{kind} {size}², numpy reference", rate, "Msamples/s"))
            table.add_row(
                kind, f"{size}²", f"{rate:.2f}", f"{PAPER_CPP[kind]:.2f}",
                f"{rate / PAPER_CPP[kind]:.1f}x",
            )
    Console().print(table)
    append_record(__file__, figures, notes=f"Lagae demo parameters, best of {args.repeats}")


if __name__ == "__main__":
    main()
