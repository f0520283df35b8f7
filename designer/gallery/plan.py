"""Planning a gallery build: inputs, output names, cache keys and the cached-output check."""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from .. import jsontext
from ..spec.errors import one_line
from ..version import RENDERER_VERSION, __version__

if TYPE_CHECKING:
    from ..spec import NoiseSpec


RENDER_VERSION = RENDERER_VERSION
"""The renderer version in the cache key: :data:`designer.version.RENDERER_VERSION` (the one
documented constant; bump it there when what a preset renders to changes: the noise, the
images, the spectrum plot, the key file), so that caches are invalidated."""

RENDERER_ID = f"gabor-designer {__version__} / gallery render {RENDER_VERSION}"
"""The renderer part of every cache key."""

KEY_FILE = ".key"
"""Name of the cache key file in each preset's directory."""

CONTACT_SHEET = "contact-sheet.png"
"""File name of the contact sheet in the output directory."""

INDEX_HTML = "index.html"
"""File name of the web page in the output directory."""

EXIT_OK = 0
"""Exit status when every preset rendered (or was up to date)."""

EXIT_RENDER_FAILED = 1
"""Exit status when a preset failed to render (and none was invalid input)."""

EXIT_BAD_INPUT = 2
"""Exit status when a preset is invalid input (or no presets were given)."""

SPECTRUM_DPI = 150
"""Resolution of the spectrum plots (a 5 x 2.4 inch figure: 750 x 360 pixels)."""

RELIABLE_SIZE = 256
"""Smallest render size at which the fidelity verdict is reliable (see
:mod:`designer.spectrum`); the page says so for smaller galleries."""

MIN_SIZE = 16
"""Smallest allowed ``size``, pixels."""

MAX_SIZE = 8192
"""Largest allowed ``size``, pixels."""

Status = Literal["rendered", "cached", "failed"]
Failure = Literal["invalid", "render"]
BackendName = Literal["auto", "gpu", "cpu"]
_SAFE_NAME = re.compile(r"[^A-Za-z0-9._-]+")


# --------------------------------------------------------------------------------------------
# Inputs and keys


def preset_files(inputs: Sequence[str | os.PathLike[str]]) -> list[Path]:
    """The preset files named by ``inputs``, in order, without duplicates.

    Parameters
    ----------
    inputs : sequence of path-like
        Files, or directories whose ``*.json`` files (not recursive) are taken in sorted
        order. A path that does not exist is kept (it is reported as invalid input later).

    Returns
    -------
    list of Path
    """
    files: list[Path] = []
    seen: set[str] = set()
    for item in inputs:
        path = Path(item)
        found = sorted(path.glob("*.json")) if path.is_dir() else [path]
        for candidate in found:
            key = os.path.normcase(os.path.abspath(candidate))
            if key not in seen:
                seen.add(key)
                files.append(candidate)
    return files


def _safe_name(text: str) -> str:
    name = _SAFE_NAME.sub("-", text.strip()).strip("-.")
    return name or "preset"


def canonical_json(spec: NoiseSpec) -> str:
    """The spec as canonical JSON: sorted keys, no whitespace (the cache key's spec part).

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    str
        The JSON text, equal for equal specs.
    """
    from ..spec import spec_to_dict

    return json.dumps(
        spec_to_dict(spec),
        sort_keys=True,
        separators=(",", ":"),
        ensure_ascii=False,
        allow_nan=False,
    )


def cache_key(spec: NoiseSpec, size: int, antialias: bool = False) -> str:
    """The cache key of a preset's outputs.

    Parameters
    ----------
    spec : NoiseSpec
    size : int
        Render size (longer side), pixels.
    antialias : bool
        Anti-aliased renders (``--antialias``) are other images: part of the key (absent
        from the payload when False, so the keys of plain galleries are unchanged).

    Returns
    -------
    str
        Hex SHA-256 of the canonical spec JSON, :data:`RENDERER_ID` and ``size``.
    """
    fields: dict[str, object] = {
        "spec": canonical_json(spec),
        "renderer": RENDERER_ID,
        "size": int(size),
    }
    if antialias:
        fields["antialias"] = True
    payload = json.dumps(fields, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()


def image_size(spec: NoiseSpec, size: int) -> tuple[int, int]:
    """Pixel size ``(width, height)`` of a preset's render: longer side ``size``.

    Parameters
    ----------
    spec : NoiseSpec
    size : int

    Returns
    -------
    (int, int)
        The shorter side follows the aspect of ``spec.view.window`` (square pixels), >= 1.
    """
    x0, y0, x1, y1 = spec.view.window
    aspect = (x1 - x0) / (y1 - y0)
    if aspect >= 1.0:
        return size, max(1, round(size / aspect))
    return max(1, round(size * aspect)), size


def find_preset_files(
    directory: Path,
    name: str,
    material: bool = False,
    periodic: bool = False,
    animated: bool = False,
) -> dict[str, Path]:
    files = {
        "exr": directory / f"{name}.exr",
        "png": directory / f"{name}.png",
        "spectrum": directory / f"{name}-spectrum.png",
        "json": directory / f"{name}.json",
        "key": directory / KEY_FILE,
    }
    if material:
        files["material"] = directory / f"{name}-material.png"
    if periodic:
        files.update(_periodic_files(directory, name))
    if animated:
        files["loop"] = directory / f"{name}-loop.mp4"
    return files


MAPS_FOLDER = "maps"
"""Folder beside a preset's gallery files holding copies of its image maps (version 4)."""


def gallery_maps(spec: Any) -> list[tuple[str, str]]:
    """``(field path, file name in MAPS_FOLDER)`` of every image field of a spec.

    The name is the field's (``rotation``, ``frequency_scale``, ``mask<j>`` for region ``j``)
    with the map's own extension, so the copies of one preset never collide.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    list of (str, str)
    """
    names = []
    for where, found in spec.fields:
        if found.image is None:
            continue
        stem = where.removeprefix("variation.")
        if where.startswith("regions["):
            stem = "mask" + where.split("[", 1)[1].split("]", 1)[0]
        names.append((where, stem + Path(found.image).suffix.lower()))
    return names


LOOP_SIZE = 192
"""Largest side of an animated preset's short loop on the gallery page, pixels."""
LOOP_FPS = 12.0
"""Frames per second of that loop."""
LOOP_SECONDS = 8.0
"""Its length: the spec's ``animation.loop`` up to this (so the page's video closes exactly
at the end of a loop), else this many seconds."""


def is_animated(raw: object) -> bool:
    """True when a spec (a NoiseSpec or its JSON dict) moves in time (version 4 ``animation``
    with a phase speed or a drift): its gallery card shows a short loop beside the still."""
    animation = raw.get("animation") if isinstance(raw, dict) else getattr(raw, "animation", None)
    if isinstance(animation, dict):
        drift = animation.get("drift") or [0, 0]
        return bool(animation.get("phase_speed")) or any(bool(v) for v in drift)
    return bool(getattr(animation, "moves", False))


def _periodic_files(directory: Path, name: str) -> dict[str, Path]:
    """Extra outputs of a periodic preset: the tiled PNG and the bake's glTF (in bake/)."""
    from ..baking import bake_file_names, file_stem

    return {
        "tiled": directory / f"{name}-tiled.png",
        "bake": directory / "bake" / bake_file_names(file_stem(name))["gltf"],
    }


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[str]:
    """A temporary path beside ``path`` renamed over it on success, removed on failure."""
    from ..imageio import atomic_output

    with atomic_output(path) as temp:
        yield temp


def read_key(path: Path) -> dict[str, Any] | None:
    try:
        data = jsontext.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


# --------------------------------------------------------------------------------------------
# The build


@dataclass
class _Entry:
    """A preset file on its way through the build."""

    index: int
    source: Path
    name: str
    spec: NoiseSpec | None = None
    error: str | None = None


def load_entries(files: Sequence[Path]) -> list[_Entry]:
    from ..spec import SpecError, load_spec

    entries: list[_Entry] = []
    used: set[str] = set()
    for index, path in enumerate(files):
        spec: NoiseSpec | None = None
        error: str | None = None
        try:
            if not path.is_file():
                raise FileNotFoundError(errno.ENOENT, "no such file", str(path))
            spec = load_spec(path)
        except SpecError as problem:
            error = one_line(str(problem))
        except OSError as problem:
            error = one_line(f"{path}: {problem.strerror or problem}")
        base = _safe_name(spec.name if spec is not None else path.stem)
        name, counter = base, 2
        while name.lower() in used:
            name, counter = f"{base}-{counter}", counter + 1
        used.add(name.lower())
        entries.append(_Entry(index, path, name, spec, error))
    return entries
