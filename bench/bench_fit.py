"""Time noise by example: fit a spec to scikit-image's brick, grass and gravel (512 x 512).

For each texture: the wall and CPU seconds of ``designer.fit`` (best of ``--repeats``), the
fitted spec's regions and bandwidth, and the TV distances of the spectra (0 = identical):

- *analytic*: exemplar's Welch spectrum vs the fitted spec's expected Welch spectrum (what
  ``gabor-designer fit`` prints), and the same for the best single isotropic band;
- *synthesized*: the exemplar's vs the measured spectrum of the spec's noise rendered at the
  exemplar's size (CPU reference, seed 0), for the fit and the band.

Target: under 5 s for a 512^2 exemplar on the 2-core development machine::

    python bench/bench_fit.py
    python bench/bench_fit.py --textures brick --repeats 3 --regions 16
"""

from __future__ import annotations

import argparse
import os
import platform
import time

from record import append_record
from skimage import data

import designer
from designer.fit import fit
from designer.spectrum import fidelity, measured_spectrum


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--textures", nargs="+", default=["brick", "grass", "gravel"])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--regions", type=int, default=8)
    args = parser.parse_args()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"fit to 512x512 exemplars, {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cpus, load {load:.1f} at start, at most {args.regions} regions"
    )
    fit(data.gravel()[:128, :128], regions=2)  # imports and caches out of the timing
    figures: list[tuple[str, float, str]] = []
    for name in args.textures:
        image = getattr(data, name)()
        walls, cpus = [], []
        result = None
        for _ in range(max(1, args.repeats)):
            wall, cpu = time.perf_counter(), time.process_time()
            result = fit(image, regions=args.regions)
            walls.append(time.perf_counter() - wall)
            cpus.append(time.process_time() - cpu)
        assert result is not None
        height, width = result.exemplar.shape
        synthesized = []
        for spec in (result.spec, result.baseline):
            noise = designer.render(spec, width, height, backend="cpu")
            _, _, spectrum = measured_spectrum(noise, result.exemplar.spacing, result.segment)
            synthesized.append(fidelity(result.exemplar_spectrum, spectrum))
        load_now = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
        print(
            f"{name:7s} fit {min(walls):5.2f} s wall (cpu {min(cpus):5.2f} s, load {load_now:.1f})"
            f"  {len(result.spec.regions)} regions, a = {result.spec.kernel.bandwidth:g}"
        )
        figures += [
            (f"{name}, wall", min(walls), "s"),
            (f"{name}, CPU time", min(cpus), "s"),
            (f"{name}, TV analytic: fit", result.fidelity, ""),
            (f"{name}, TV analytic: isotropic band", result.baseline_fidelity, ""),
            (f"{name}, TV synthesized: fit", synthesized[0], ""),
            (f"{name}, TV synthesized: isotropic band", synthesized[1], ""),
        ]
        print(
            f"        TV analytic: fit {result.fidelity:.3f} vs isotropic band "
            f"{result.baseline_fidelity:.3f}; synthesized: fit {synthesized[0]:.3f} vs band "
            f"{synthesized[1]:.3f}"
        )
    append_record(__file__, figures, notes=f"512² exemplars, at most {args.regions} regions")


if __name__ == "__main__":
    main()
