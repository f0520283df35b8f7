"""Upgrades of older spec files: :data:`MIGRATIONS` and :func:`migrate`."""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

from .errors import MigrationProblem, SpecError, SpecProblem, whole_number
from .models import CURRENT_VERSION, DEFAULT_MATERIAL

MIGRATIONS: dict[int, Callable[[dict[str, Any]], dict[str, Any]]] = {}
"""Upgrades of raw spec dicts: ``MIGRATIONS[v]`` turns a version ``v`` dict into version
``v + 1``. It receives a private deep copy it may modify and return; :func:`migrate` sets
``"version"`` of the result to ``v + 1`` itself. A step may raise :class:`MigrationProblem`.
Registered: ``1 -> 2`` (adds the default ``material``), ``2 -> 3`` (``view.periodic``
appears, false; ``output`` appears, mode "gabor")."""


def migrate(raw: dict[str, Any], source: str = "<spec>") -> dict[str, Any]:
    """Upgrade a raw spec dict to :data:`CURRENT_VERSION`.

    Parameters
    ----------
    raw : dict
        The decoded JSON object; not modified.
    source : str
        File path or ``"<spec>"``, for error messages.

    Returns
    -------
    dict
        ``raw`` itself when its version is current, or missing or not an integer (validation
        then reports it); otherwise an upgraded copy.

    Raises
    ------
    SpecError
        When the version is newer than :data:`CURRENT_VERSION`, or older with no chain of
        :data:`MIGRATIONS` leading to it.
    """
    version = raw.get("version")
    whole = whole_number(version)
    if whole is None:
        return raw
    current = whole
    if current == CURRENT_VERSION:
        return raw
    if current > CURRENT_VERSION:
        message = f"{version} is newer than this tool supports ({CURRENT_VERSION})"
        raise SpecError(source, [SpecProblem("version", version, message)])
    oldest = CURRENT_VERSION
    while oldest - 1 in MIGRATIONS:
        oldest -= 1
    if current < oldest:
        if oldest == CURRENT_VERSION:
            message = f"{version} is not supported; expected {CURRENT_VERSION}"
        else:
            message = f"{version} is not supported; allowed: {oldest} to {CURRENT_VERSION}"
        raise SpecError(source, [SpecProblem("version", version, message)])
    data = copy.deepcopy(raw)
    while current < CURRENT_VERSION:
        try:
            data = MIGRATIONS[current](data)
        except MigrationProblem as problem:
            raise SpecError(
                source, [SpecProblem(problem.field, problem.value, str(problem))]
            ) from None
        current += 1
        data["version"] = current
    return data


def _v1_to_v2(raw: dict[str, Any]) -> dict[str, Any]:
    """Version 1 -> 2: add the default ``material`` section."""
    if "material" in raw:
        raise MigrationProblem(
            "material", raw["material"], "unknown field in version 1; material needs version 2"
        )
    raw["material"] = DEFAULT_MATERIAL.model_dump(mode="json", exclude={"displacement"})
    return raw  # the version 2 material: displacement is a version 4 field


MIGRATIONS[1] = _v1_to_v2


def _v2_to_v3(raw: dict[str, Any]) -> dict[str, Any]:
    """Version 2 -> 3: nothing changes (``view.periodic`` is new and defaults to false,
    ``output`` is new and defaults to mode "gabor")."""
    view = raw.get("view")
    if isinstance(view, dict) and "periodic" in view:
        raise MigrationProblem(
            "view.periodic",
            view["periodic"],
            "unknown field in version 2; periodic needs version 3",
        )
    if "output" in raw:
        raise MigrationProblem(
            "output", raw["output"], "unknown field in version 2; output needs version 3"
        )
    return raw


MIGRATIONS[2] = _v2_to_v3


def _v3_to_v4(raw: dict[str, Any]) -> dict[str, Any]:
    """Version 3 -> 4: nothing changes (``variation``, ``animation``, ``regions[j].mask`` and
    ``material.displacement`` are new and optional; without them a spec renders as before)."""
    for name in ("variation", "animation"):
        if name in raw:
            raise MigrationProblem(
                name, raw[name], f"unknown field in version 3; {name} needs version 4"
            )
    regions = raw.get("regions")
    if isinstance(regions, list):
        for index, region in enumerate(regions):
            if isinstance(region, dict) and "mask" in region:
                raise MigrationProblem(
                    f"regions[{index}].mask",
                    region["mask"],
                    "unknown field in version 3; mask needs version 4",
                )
    material = raw.get("material")
    if isinstance(material, dict) and "displacement" in material:
        raise MigrationProblem(
            "material.displacement",
            material["displacement"],
            "unknown field in version 3; displacement needs version 4",
        )
    return raw


MIGRATIONS[3] = _v3_to_v4
