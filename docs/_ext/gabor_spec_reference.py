"""Sphinx extension: the spec reference, generated from the JSON Schemas.

The directive ``spec-reference`` (no arguments) reads every
``designer/schema/noise-spec-v<N>.schema.json`` (config value ``gabor_schema_dir``) and writes,
for the newest version, one table per object of the format (the top level, ``kernel``,
``regions[]``, ``colormap``, ``view``, ``material``, ...) with a row per field:

- the field's path (``kernel.bandwidth``, ``regions[].frequency``), with an anchor
  ``field-kernel-bandwidth`` to link to;
- its JSON type (and the item types of fixed-length arrays);
- its unit, taken from its description (``cycles per noise unit``, ``degrees``, ...);
- its default, or *required*;
- its allowed range (``minimum`` / ``exclusiveMinimum`` / ... , ``enum``, ``const``,
  ``pattern``, item counts, the range of each item);
- the spec version that added it, computed by finding the oldest schema that has the path;
- its description.

A field without a description is a build warning (so, with ``-W``, an error): a new field
cannot reach the site undocumented.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)

SCHEMA_NAME = re.compile(r"noise-spec-v(\d+)\.schema\.json$")

UNITS = (
    ("cycles per noise unit", "cycles / noise unit"),
    ("per noise unit", "1 / noise unit"),
    ("cycles per second", "cycles / s"),
    ("noise units per second", "noise units / s"),
    ("noise units", "noise units"),
    ("in seconds", "s"),
    ("object units", "object units"),
    ("degrees", "degrees"),
    ("pixels", "pixels"),
)
"""Phrases of a description that name a unit, and how the table writes the unit."""


@dataclass(frozen=True)
class Field:
    """One field of the format, flattened out of the schema.

    Attributes
    ----------
    path : str
        ``kernel.bandwidth``; array items are ``[]`` (``regions[].frequency``).
    parent : str
        Path of the object holding it (``""`` for the top level).
    schema : dict
        The field's schema, ``$ref`` resolved.
    required : bool
        Whether the holding object requires it.
    """

    path: str
    parent: str
    schema: dict[str, Any]
    required: bool


def load_schemas(directory: Path) -> dict[int, dict[str, Any]]:
    """Every ``noise-spec-v<N>.schema.json`` in ``directory``, by version N."""
    schemas = {}
    for path in sorted(directory.glob("noise-spec-v*.schema.json")):
        match = SCHEMA_NAME.search(path.name)
        if match:
            schemas[int(match.group(1))] = json.loads(path.read_text(encoding="utf-8"))
    if not schemas:
        raise FileNotFoundError(f"{directory}: no noise-spec-v<N>.schema.json")
    return schemas


def _resolve(schema: dict[str, Any], root: dict[str, Any]) -> dict[str, Any]:
    """``schema`` with a local ``$ref`` replaced by its target (sibling keys kept)."""
    ref = schema.get("$ref")
    if ref is None:
        return schema
    if not ref.startswith("#/"):
        raise ValueError(f"unsupported $ref {ref!r}")
    target: Any = root
    for part in ref[2:].split("/"):
        target = target[part]
    merged = dict(_resolve(target, root))
    merged.update({key: value for key, value in schema.items() if key != "$ref"})
    return merged


def _object_items(schema: dict[str, Any], root: dict[str, Any]) -> dict[str, Any] | None:
    """The object schema of an array's items, or None when they are not objects."""
    items = schema.get("items")
    if isinstance(items, dict):
        resolved = _resolve(items, root)
        if "properties" in resolved:
            return resolved
    return None


def walk(root: dict[str, Any]) -> list[Field]:
    """Every field of a schema, depth first in the schema's order.

    Objects (``kernel``) and arrays of objects (``regions``) are fields themselves and their
    properties follow them (``kernel.bandwidth``, ``regions[].frequency``).
    """
    fields: list[Field] = []

    def visit(obj: dict[str, Any], prefix: str) -> None:
        required = set(obj.get("required", ()))
        for name, sub in obj.get("properties", {}).items():
            path = f"{prefix}.{name}" if prefix else name
            resolved = _resolve(sub, root)
            fields.append(Field(path, prefix, resolved, name in required))
            if "properties" in resolved:
                visit(resolved, path)
            items = _object_items(resolved, root)
            if items is not None:
                visit(items, f"{path}[]")

    visit(root, "")
    return fields


def added_in(schemas: dict[int, dict[str, Any]]) -> dict[str, int]:
    """The oldest version whose schema has each field path of the newest schema."""
    newest = max(schemas)
    present = {version: {f.path for f in walk(schema)} for version, schema in schemas.items()}
    return {
        f.path: min(v for v, paths in present.items() if f.path in paths)
        for f in walk(schemas[newest])
    }


# --------------------------------------------------------------------------------------------
# What a row shows


def _number(value: Any) -> str:
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return json.dumps(value)


def _scalar_type(schema: dict[str, Any]) -> str:
    kind = schema.get("type")
    if isinstance(kind, list):
        return " or ".join(kind)
    if kind is None and "$ref" not in schema and "properties" in schema:
        return "object"
    return str(kind) if kind is not None else "any"


def type_text(schema: dict[str, Any], root: dict[str, Any]) -> str:
    """The JSON type, e.g. ``number``, ``array [number, number]``, ``array of Region``."""
    kind = _scalar_type(schema)
    if "properties" in schema:
        return f"object ({schema['title']})" if "title" in schema else "object"
    if kind != "array":
        return kind
    prefix = schema.get("prefixItems")
    if prefix:
        return "array [" + ", ".join(_scalar_type(item) for item in prefix) + "]"
    items = schema.get("items")
    if isinstance(items, dict):
        resolved = _resolve(items, root)
        if "properties" in resolved:
            return f"array of {resolved.get('title', 'object')}"
        return f"array of {type_text(resolved, root)}"
    return "array"


def _bounds(schema: dict[str, Any]) -> str:
    parts = []
    if "minimum" in schema:
        parts.append(f">= {_number(schema['minimum'])}")
    if "exclusiveMinimum" in schema:
        parts.append(f"> {_number(schema['exclusiveMinimum'])}")
    if "maximum" in schema:
        parts.append(f"<= {_number(schema['maximum'])}")
    if "exclusiveMaximum" in schema:
        parts.append(f"< {_number(schema['exclusiveMaximum'])}")
    if "enum" in schema:
        parts.append("one of " + ", ".join(json.dumps(v) for v in schema["enum"]))
    if "const" in schema:
        parts.append(f"exactly {json.dumps(schema['const'])}")
    if "minLength" in schema:
        parts.append(f"at least {schema['minLength']} character(s)")
    if "pattern" in schema:
        parts.append(f"matches {schema['pattern']}")
    return ", ".join(parts)


def range_text(schema: dict[str, Any], root: dict[str, Any]) -> str:
    """The allowed values, from the schema's keywords (empty when unconstrained)."""
    parts = []
    own = _bounds(schema)
    if own:
        parts.append(own)
    if schema.get("type") == "array":
        low, high = schema.get("minItems"), schema.get("maxItems")
        if low is not None and low == high:
            parts.append(f"{low} items")
        elif low is not None and high is not None:
            parts.append(f"{low} to {high} items")
        elif low is not None:
            parts.append(f"at least {low} items")
        elif high is not None:
            parts.append(f"at most {high} items")
        prefix = schema.get("prefixItems")
        if prefix:
            item_bounds = [_bounds(_resolve(item, root)) for item in prefix]
            if len(set(item_bounds)) == 1 and item_bounds[0]:
                parts.append(f"each {item_bounds[0]}")
            else:
                parts.extend(f"item {i}: {text}" for i, text in enumerate(item_bounds) if text)
        items = schema.get("items")
        if isinstance(items, dict) and "properties" not in _resolve(items, root):
            inner = range_text(_resolve(items, root), root)
            if inner:
                parts.append(f"items: {inner}")
    return "; ".join(parts)


def unit_text(description: str) -> str:
    """The unit named in a description, or ``""``."""
    lowered = description.lower()
    for phrase, unit in UNITS:
        if phrase in lowered:
            return unit
    return ""


def default_text(fld: Field) -> str:
    """The default as JSON (objects: ``see below``), *required*, or ``""``."""
    if fld.required:
        return "required"
    if "default" not in fld.schema:
        return ""
    value = fld.schema["default"]
    if isinstance(value, dict):
        return "(the defaults below)"
    return json.dumps(value)


def anchor(path: str) -> str:
    """The HTML id of a field's row, e.g. ``field-regions-frequency``."""
    return "field-" + re.sub(r"[^a-z0-9]+", "-", path.lower()).strip("-")


# --------------------------------------------------------------------------------------------
# The directive

COLUMNS = ("field", "type", "unit", "default", "allowed", "since", "description")
WIDTHS = (16, 12, 9, 10, 16, 5, 32)


def _cell(content: nodes.Node | str) -> nodes.entry:
    entry = nodes.entry()
    if isinstance(content, str):
        entry += nodes.paragraph(text=content) if content else nodes.paragraph()
    else:
        entry += content
    return entry


def _table(rows: list[list[nodes.Node | str]], ids: list[str]) -> nodes.table:
    table = nodes.table(classes=["gabor-spec-table"])
    group = nodes.tgroup(cols=len(COLUMNS))
    table += group
    for width in WIDTHS:
        group += nodes.colspec(colwidth=width)
    head = nodes.thead()
    group += head
    header = nodes.row()
    for name in COLUMNS:
        header += _cell(name)
    head += header
    body = nodes.tbody()
    group += body
    for cells, row_id in zip(rows, ids, strict=True):
        row = nodes.row(ids=[row_id])
        for content in cells:
            row += _cell(content)
        body += row
    return table


class SpecReference(SphinxDirective):
    """``.. spec-reference::``: the tables of every field of the newest spec version."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        self.env.note_dependency(__file__)  # a changed extension re-renders its page
        directory = Path(self.config.gabor_schema_dir)
        schemas = load_schemas(directory)
        newest = max(schemas)
        root = schemas[newest]
        for path in sorted(directory.glob("noise-spec-v*.schema.json")):
            self.env.note_dependency(str(path))
        since = added_in(schemas)
        fields = walk(root)

        result: list[nodes.Node] = []
        intro = nodes.paragraph()
        intro += nodes.Text(
            f"Version {newest} of the format ({len(fields)} fields), generated from "
        )
        intro += nodes.literal(text=f"designer/schema/noise-spec-v{newest}.schema.json")
        intro += nodes.Text(
            f"; the versions compared for 'since' are {', '.join(map(str, sorted(schemas)))}."
        )
        result.append(intro)

        parents = list(dict.fromkeys(f.parent for f in fields))  # "", "kernel", "regions[]", ...
        for parent in parents:
            members = [f for f in fields if f.parent == parent]
            title = "Top level" if not parent else parent
            section = nodes.section(ids=[f"spec-{anchor(parent or 'top')}"])
            section_title = nodes.title()
            section_title += nodes.literal(text=title) if parent else nodes.Text(title)
            section += section_title
            holder = next((f for f in fields if f.path == parent.removesuffix("[]")), None)
            if holder is not None and holder.schema.get("description"):
                section += nodes.paragraph(text=holder.schema["description"])
            rows = []
            for fld in members:
                description = fld.schema.get("description", "").strip()
                if not description:
                    logger.warning(
                        "spec reference: field %s of schema v%d has no description",
                        fld.path,
                        newest,
                        location=(self.env.docname, self.lineno),
                    )
                rows.append(
                    [
                        nodes.literal(text=fld.path, classes=["gabor-field"]),
                        type_text(fld.schema, root),
                        unit_text(description),
                        default_text(fld),
                        range_text(fld.schema, root),
                        f"v{since[fld.path]}",
                        description,
                    ]
                )
            section += _table(rows, [anchor(f.path) for f in members])
            result.append(section)
        return result


def setup(app: Sphinx) -> dict[str, Any]:
    """Register the ``spec-reference`` directive and its ``gabor_schema_dir`` setting."""
    app.add_config_value("gabor_schema_dir", "", "env")
    app.add_directive("spec-reference", SpecReference)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
