"""Small specs for the core tests, written as region tuples (not a test module)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from designer.spec import NoiseSpec, parse_spec


def make_spec(
    regions: Sequence[tuple[Any, ...]],
    bandwidth: float = 8.0,
    dimension: str = "2d",
    seed: int = 0,
    impulses: float = 64.0,
    truncation: float = 0.05,
    z: float | None = None,
    name: str = "test",
) -> NoiseSpec:
    """A validated spec from ``(frequency, orientation, weight[, elevation])`` tuples.

    Parameters
    ----------
    regions : sequence of tuple
        ``((F_min, F_max), (theta_min, theta_max), weight[, (elev_min, elev_max)])``, cycles
        per unit and degrees.
    bandwidth, impulses, truncation : float
        The kernel's ``a`` (per unit), impulses per kernel and truncation.
    dimension : {"2d", "solid", "surface"}
    seed : int
    z : float, optional
        ``view.z`` (the slice depth of 3D noise).
    name : str
    """
    raw_regions = []
    for region in regions:
        entry: dict[str, Any] = {
            "frequency": list(region[0]),
            "orientation": list(region[1]),
            "weight": region[2],
        }
        if len(region) > 3:
            entry["elevation"] = list(region[3])
        raw_regions.append(entry)
    data: dict[str, Any] = {
        "format": "gabor-noise-spec",
        "version": 1,
        "name": name,
        "seed": seed,
        "dimension": dimension,
        "kernel": {
            "bandwidth": bandwidth,
            "impulses_per_kernel": impulses,
            "truncation": truncation,
        },
        "regions": raw_regions,
    }
    if z is not None:
        data["view"] = {"z": z}
    return parse_spec(data)
