"""Reading and writing specs: JSON text and files to :class:`NoiseSpec` and back."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from designer import jsontext
from designer.atomic import write_text

from .errors import SpecError, SpecProblem, field_path
from .migrations import migrate
from .models import NoiseSpec, validate_current

# --------------------------------------------------------------------------------------------
# Reading


class _DuplicateKey(ValueError):
    pass


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    data: dict[str, Any] = {}
    for key, value in pairs:
        if key in data:
            raise _DuplicateKey(key)
        data[key] = value
    return data


def _json_type(value: object) -> str:
    if isinstance(value, list):
        return "a JSON array"
    if isinstance(value, str):
        return "a JSON string"
    if isinstance(value, bool):
        return "a JSON boolean"
    if isinstance(value, int | float):
        return "a JSON number"
    if value is None:
        return "JSON null"
    return f"a {type(value).__name__}"


MAX_SPEC_SIZE = 1 << 18
"""Longest spec text read, characters (bytes for a file): 256 KiB. A spec is a few kilobytes
(16 regions, a colormap, a description); a hostile megabyte of nested lists took seconds to
check."""


def _check_size(size: int, source: str, unit: str) -> None:
    if size > MAX_SPEC_SIZE:
        message = f"spec is {size} {unit}; allowed: at most {MAX_SPEC_SIZE}"
        raise SpecError(source, [SpecProblem("", None, message)])


def _decode(text: str, source: str) -> Any:
    _check_size(len(text), source, "characters")
    try:
        return jsontext.loads(text, object_pairs_hook=_unique_keys)
    except (json.JSONDecodeError, jsontext.JSONLimitError) as exc:
        reason = exc.msg if isinstance(exc, json.JSONDecodeError) else exc.message
        problem = SpecProblem(
            "", None, f"invalid JSON at line {exc.lineno} column {exc.colno}: {reason}"
        )
        raise SpecError(source, [problem]) from exc
    except _DuplicateKey as exc:
        key = exc.args[0]
        problem = SpecProblem("", key, f"invalid JSON: duplicate key {key!r} in an object")
        raise SpecError(source, [problem]) from exc


def _nests_deeper(value: object, max_depth: int) -> bool:
    """Whether ``value`` holds containers nested more than ``max_depth`` deep (no recursion,
    no paths built: it runs on every :func:`replace`, so on every GUI edit)."""
    stack: list[tuple[object, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children: Any = item.values()
        elif isinstance(item, list | tuple):
            children = item
        else:
            continue
        if depth > max_depth:
            return True
        stack.extend((child, depth + 1) for child in children)
    return False


def _too_deep(raw: dict[Any, Any], max_depth: int) -> str | None:
    """The top-level field under which containers nest deeper than ``max_depth`` (the top
    level counting as 1), the last such field when several do; None if none."""
    for key, value in reversed(list(raw.items())):
        if _nests_deeper(value, max_depth - 1):
            return str(key)
    return None


def _not_unicode(value: object) -> tuple[str, str] | None:
    """The first field (path, text) whose string, or key, holds a lone UTF-16 surrogate.

    JSON's ``\\udc80`` escapes decode to such strings; they are not Unicode text, so no file
    format can hold them (OpenImageIO's writer fails on them). Nothing is built for an ASCII
    string; no recursion. The path is :func:`~designer.spec.errors.field_path`'s (odd names
    shown as their repr, so the problem stays one line)."""
    stack: list[tuple[object, tuple[int | str, ...]]] = [(value, ())]
    while stack:
        item, where = stack.pop()
        if isinstance(item, str):
            if _lone_surrogate(item):
                return field_path(where), item
        elif isinstance(item, dict):
            for key, child in reversed(list(item.items())):
                path = (*where, str(key))
                if isinstance(key, str) and _lone_surrogate(key):
                    return field_path(path), key
                stack.append((child, path))
        elif isinstance(item, list | tuple):
            stack.extend((child, (*where, i)) for i, child in reversed(list(enumerate(item))))
    return None


def _lone_surrogate(text: str) -> bool:
    if text.isascii():
        return False
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


def _validate(raw: object, source: str, decoded: bool = False) -> NoiseSpec:
    """Migrate and validate ``raw``; ``decoded``: it came from :func:`_decode`, whose text
    scan has bounded its nesting already (:mod:`designer.jsontext`)."""
    if not isinstance(raw, dict):
        message = f"top level is {_json_type(raw)}; expected a JSON object"
        raise SpecError(source, [SpecProblem("", raw, message)])
    field = None if decoded else _too_deep(raw, jsontext.MAX_DEPTH)
    if field is not None:
        message = (
            f"nested deeper than {jsontext.MAX_DEPTH} levels "
            f"(allowed: at most {jsontext.MAX_DEPTH})"
        )
        raise SpecError(source, [SpecProblem(field, None, message)])
    bad_text = _not_unicode(raw)
    if bad_text is not None:
        where, text = bad_text
        lone = next(c for c in text if 0xD800 <= ord(c) <= 0xDFFF)
        message = (
            f"text holds a lone UTF-16 surrogate (\\u{ord(lone):04x}), which is not Unicode; "
            "allowed: Unicode text (a surrogate pair escapes one character above U+FFFF)"
        )
        raise SpecError(source, [SpecProblem(where, None, message)])
    data = migrate(raw, source)
    return validate_current(data, source)


def parse_spec(data: Mapping[str, Any] | str, source: str = "<spec>") -> NoiseSpec:
    """Validate a spec given as a decoded JSON object or as JSON text.

    Parameters
    ----------
    data : dict or str
        The spec as a dict (not modified) or JSON text.
    source : str
        Name used in error messages (a file path, or ``"<spec>"``).

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        Invalid JSON, text longer than :data:`MAX_SPEC_SIZE` characters, a top level that is
        not an object, an unsupported version, or any validation problem (all of them, in
        ``problems``).
    """
    if isinstance(data, str):
        return _validate(_decode(data, source), source, decoded=True)
    raw: object = dict(data) if isinstance(data, Mapping) and not isinstance(data, dict) else data
    return _validate(raw, source)


def load_spec(path: str | os.PathLike[str]) -> NoiseSpec:
    """Read and validate a spec file (UTF-8 JSON; a byte-order mark is allowed).

    Parameters
    ----------
    path : str or path-like
        The file. Error messages name it as given.

    Returns
    -------
    NoiseSpec
        A spec whose fields read image maps (version 4) remembers the file's absolute path
        (:attr:`NoiseSpec.source`): the maps' relative paths resolve against its folder.

    Raises
    ------
    SpecError
        The file cannot be read, is larger than :data:`MAX_SPEC_SIZE` bytes, is not UTF-8,
        is not valid JSON, or is not a valid spec.
    """
    source = os.fspath(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise SpecError(source, [SpecProblem("", None, f"cannot read file: {reason}")]) from exc
    _check_size(len(data), source, "bytes")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        message = f"not UTF-8 text: byte 0x{data[exc.start]:02x} at offset {exc.start}"
        raise SpecError(source, [SpecProblem("", None, message)]) from exc
    spec = _validate(_decode(text, source), source, decoded=True)
    # absolute, so that image maps resolve the same from any working directory (a worker's)
    return spec.located(os.path.abspath(source))


# --------------------------------------------------------------------------------------------
# Writing


def spec_to_dict(spec: NoiseSpec) -> dict[str, Any]:
    """The spec as a JSON-ready dict.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    dict
        Every field present (defaults filled in), tuples as lists, keys in contract order:
        format, version, name, description, seed, dimension, kernel, regions, colormap, view,
        material.
        The colormap holds only the one of ``stops`` / ``name`` that is set.
    """
    data: dict[str, Any] = spec.model_dump(mode="json")
    return data


def dumps_spec(spec: NoiseSpec) -> str:
    """The spec as JSON text: 2-space indent, non-ASCII kept, trailing newline.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    str
    """
    return json.dumps(spec_to_dict(spec), indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def relocate_maps(spec: NoiseSpec, destination: str | os.PathLike[str]) -> NoiseSpec:
    """The spec as a file written at ``destination`` must say it: image maps still reachable.

    Every relative image path of its fields (version 4) is rewritten relative to the
    destination's folder, resolving it first against :attr:`NoiseSpec.source` (else the
    working directory); an absolute path stays absolute.

    Parameters
    ----------
    spec : NoiseSpec
    destination : str or path-like
        Where the spec file will be written.

    Returns
    -------
    NoiseSpec
        ``spec`` itself when no field reads an image; else a copy located at ``destination``
        (absolute).
    """
    if not spec.uses_images:
        return spec
    target = Path(os.path.abspath(destination))
    base = Path(os.path.abspath(spec.source)).parent if spec.source else Path.cwd()

    def moved(field: dict[str, Any]) -> dict[str, Any]:
        image = field.get("image")
        if image is None or Path(image).is_absolute():
            return field
        absolute = Path(os.path.abspath(base / image))
        try:
            field["image"] = Path(os.path.relpath(absolute, target.parent)).as_posix()
        except ValueError:  # another drive (Windows): keep it absolute
            field["image"] = os.fspath(absolute)
        return field

    data = spec_to_dict(spec)
    for region in data["regions"]:
        if "mask" in region:
            region["mask"] = moved(region["mask"])
    for field in (data.get("variation") or {}).values():
        moved(field)
    return _validate(data, "<spec>").located(os.fspath(target))


def save_spec(spec: NoiseSpec, path: str | os.PathLike[str]) -> None:
    """Write a spec as JSON (see :func:`dumps_spec`), atomically.

    The text goes to a temporary file in the same directory, is flushed to disk and then
    renamed over ``path``: a reader, or a crash, sees the old file or the new one, never half a
    file. On failure the temporary file is removed and the original is untouched. A symbolic
    link is followed (its target is replaced); an existing file keeps its permissions.
    Relative image map paths of fields (version 4) are rewritten for the new folder
    (:func:`relocate_maps`), so the saved file still reads the same maps.

    Parameters
    ----------
    spec : NoiseSpec
    path : str or path-like
        Destination; its directory must exist.
    """
    write_text(path, dumps_spec(relocate_maps(spec, path)))


def replace(spec: NoiseSpec, **changes: Any) -> NoiseSpec:
    """A copy of ``spec`` with top-level fields replaced, validated again.

    Unlike ``model_copy(update=...)``, the result is checked like a loaded file.

    Parameters
    ----------
    spec : NoiseSpec
    **changes
        New values for top-level fields, as models or as JSON-like values (a nested field such
        as ``kernel`` is replaced as a whole: ``kernel={"bandwidth": 8}`` resets the others to
        their defaults).

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        When the result is not a valid spec (source ``"<spec>"``).
    """
    data = spec_to_dict(spec)
    data.update(changes)
    return _validate(data, "<spec>").located(spec.source)
