"""The JSON Schema of the spec format, and ``python -m designer.spec``."""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from designer.atomic import write_text

from .models import CURRENT_VERSION, NoiseSpec

SCHEMA_ID = "urn:gabor-designer:schema:noise-spec-v4"
"""``$id`` of the JSON Schema written by :func:`write_schema`."""

SCHEMA_PATH = Path(__file__).resolve().parent.parent / "schema" / "noise-spec-v4.schema.json"
"""Where the committed JSON Schema lives."""


# --------------------------------------------------------------------------------------------
# JSON Schema


def json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of the current spec format version (4).

    Returns
    -------
    dict
        ``NoiseSpec.model_json_schema()`` with ``$schema``, ``$id`` and ``title`` set. Some
        rules are not expressible in it and are checked only by this module (``F_min <=
        F_max``, orientation span, at least one positive weight, window order, colour order).
    """
    schema = NoiseSpec.model_json_schema()
    schema.pop("title", None)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": f"Gabor noise spec, version {CURRENT_VERSION}",
        **schema,
    }


def _schema_text() -> str:
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


def write_schema(path: str | os.PathLike[str] = SCHEMA_PATH) -> None:
    """Write :func:`json_schema` as JSON (2-space indent, trailing newline), atomically.

    Parameters
    ----------
    path : str or path-like
        Destination; default the committed copy, :data:`SCHEMA_PATH`.
    """
    write_text(path, _schema_text())


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m designer.spec``: print the JSON Schema, or write it with --write-schema.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status.
    """
    parser = argparse.ArgumentParser(prog="python -m designer.spec", description=main.__doc__)
    parser.add_argument(
        "--write-schema",
        nargs="?",
        const=str(SCHEMA_PATH),
        metavar="PATH",
        help=f"write the JSON Schema to PATH (default {SCHEMA_PATH})",
    )
    args = parser.parse_args(argv)
    if args.write_schema is None:
        sys.stdout.write(_schema_text())
    else:
        write_schema(args.write_schema)
        print(f"wrote {args.write_schema}")
    return 0
