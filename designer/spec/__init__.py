"""The noise spec: a validated, immutable description of one Gabor noise (format version 3).

A spec is a JSON document (see ``docs`` and the contract) that :func:`load_spec` reads into a
frozen :class:`NoiseSpec`. Specs are values: they compare by content, hash, and are never
changed in place; use :func:`replace` to get a re-validated copy with some fields changed.

Units
-----
- Positions, windows and ``view.z`` are in **noise units**.
- ``kernel.bandwidth`` (``a``) is per noise unit; region frequencies are in **cycles per noise
  unit**.
- Orientations (``theta``, counter-clockwise from +x) and elevations (``phi``) are in
  **degrees**.

Validation is strict: unknown fields, wrong types (the string ``"16"`` is not a number, nor is
``true``; an integer is accepted wherever a number is expected), NaN/infinity and out-of-range
values are all rejected. Integers such as ``seed`` also accept a float with no fractional part
(``1.0``), as JSON Schema's ``"integer"`` does.

Errors
------
Every problem with a spec raises :class:`SpecError` (a :class:`ValueError`). It carries
``source`` (the file path as given, or ``"<spec>"``) and ``problems``, a list of
:class:`SpecProblem` with

- ``field``: the path of the offending field, dotted names and ``[i]`` indices, e.g.
  ``kernel.bandwidth``, ``regions[1].frequency``, ``colormap.stops[0]``; ``""`` for a problem
  with the whole document (bad JSON, a top level that is not an object);
- ``value``: the offending value (``None`` where there is none, e.g. a missing field);
- ``message``: what is wrong, naming the value and what is allowed.

``str(error)`` is a single line: the first problem as ``{source}: {field}: {message}`` (or
``{source}: {message}`` when ``field`` is empty), followed by ``(and N more problems)`` when
there are more. :meth:`SpecError.lines` gives one such line per problem. Examples::

    presets/wood.json: regions[1].frequency: F_min 40 > F_max 20
    x.json: kernel.bandwidth: -1.0 is out of range; allowed: > 0
    x.json: regions: 17 regions; allowed: 1 to 16
    x.json: kernel.bandwdith: unknown field; allowed fields: bandwidth, truncation, ...
    x.json: name: missing required field
    x.json: kernel.bandwidth: wrong type str ('16'); expected a number
    x.json: invalid JSON at line 3 column 5: Expecting ',' delimiter
    x.json: version: 3 is newer than this tool supports (2)
    x.json: material.roughness: r_max 1.5 is out of range; allowed: 0 to 1
    x.json: output.mode: 'phasr' is not allowed; expected 'gabor' or 'phasor'

Versions
--------
``version`` is required. Older files are upgraded before validation by :func:`migrate`, which
applies ``MIGRATIONS[v]`` (raw dict of version ``v`` -> raw dict of version ``v + 1``) until
:data:`CURRENT_VERSION` is reached; a newer version, or an older one with no migration path, is
an error.

Version history:

- **1**: the contract's format (``CONTRACT.md``).
- **2**: adds the optional ``material`` section (:class:`Material`: how the noise drives a
  physically based material on a 3D object, for the material preview). A version 1 file is
  migrated by giving it the default material; version 1 files load unchanged otherwise.
- **3**: adds ``view.periodic`` (tileable noise, periodic over ``view.window``; default false)
  and the optional ``output`` section (:class:`Output`: mode ``"gabor"`` or ``"phasor"`` with
  a profile; default ``{"mode": "gabor"}``). Version 1 and 2 files are migrated unchanged
  (they are not periodic and output the Gabor noise); saving writes version 3.
- **4** (variation across the plane): adds the optional ``variation`` section
  (:class:`Variation`: ``rotation`` and ``frequency_scale`` fields) and ``regions[j].mask``,
  each a :class:`FieldSpec` read at every impulse's position (``docs/variation.md``; 2D only).

The JSON Schema of the format is :func:`json_schema`; the committed copy lives at
``designer/schema/noise-spec-v4.schema.json`` (the older versions' schemas are kept beside
it) and is regenerated with
``python -m designer.spec --write-schema``.
"""

from .document import (
    dumps_spec,
    load_spec,
    parse_spec,
    relocate_maps,
    replace,
    save_spec,
    spec_to_dict,
)
from .errors import MigrationProblem, SpecError, SpecProblem
from .fields import FieldSpec, Variation
from .migrations import MIGRATIONS, migrate
from .models import (
    ALBEDO_COLORMAP,
    CURRENT_VERSION,
    DEFAULT_ANIMATION,
    DEFAULT_COLORMAP,
    DEFAULT_DISPLACEMENT,
    DEFAULT_MATERIAL,
    DEFAULT_OUTPUT,
    FORMAT,
    GABOR_DISPLAY_SPAN,
    MAPPINGS,
    MAX_DISPLACEMENT,
    MAX_MIDLEVEL,
    MAX_REGIONS,
    NAMED_COLORMAPS,
    OUTPUT_MODES,
    PHASOR_DISPLAY_SPAN,
    PHASOR_PROFILES,
    UINT32_MAX,
    Animation,
    Colormap,
    Displacement,
    Kernel,
    Material,
    NoiseSpec,
    Output,
    Region,
    View,
)
from .schema import SCHEMA_ID, SCHEMA_PATH, json_schema, write_schema

__all__ = [
    "ALBEDO_COLORMAP",
    "CURRENT_VERSION",
    "DEFAULT_ANIMATION",
    "DEFAULT_COLORMAP",
    "DEFAULT_DISPLACEMENT",
    "DEFAULT_MATERIAL",
    "DEFAULT_OUTPUT",
    "FORMAT",
    "GABOR_DISPLAY_SPAN",
    "MAPPINGS",
    "MAX_DISPLACEMENT",
    "MAX_MIDLEVEL",
    "MAX_REGIONS",
    "MIGRATIONS",
    "NAMED_COLORMAPS",
    "OUTPUT_MODES",
    "PHASOR_DISPLAY_SPAN",
    "PHASOR_PROFILES",
    "SCHEMA_ID",
    "SCHEMA_PATH",
    "UINT32_MAX",
    "Animation",
    "Colormap",
    "Displacement",
    "FieldSpec",
    "Kernel",
    "Material",
    "MigrationProblem",
    "NoiseSpec",
    "Output",
    "Region",
    "SpecError",
    "SpecProblem",
    "Variation",
    "View",
    "dumps_spec",
    "json_schema",
    "load_spec",
    "migrate",
    "parse_spec",
    "relocate_maps",
    "replace",
    "save_spec",
    "spec_to_dict",
    "write_schema",
]
