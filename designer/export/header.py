"""What the targets' header templates share: the spec as JSON and the template context."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

from .templates import software
from .uniforms import cell_sides

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["header_context", "spec_json"]


def spec_json(spec: NoiseSpec, indent: int | None = 2) -> str:
    """The spec as gabor-noise-spec JSON (UTF-8 text, no NaN).

    Parameters
    ----------
    spec : NoiseSpec
    indent : int or None
        JSON indentation; None: one line.

    Returns
    -------
    str
    """
    from ..spec import spec_to_dict

    return json.dumps(spec_to_dict(spec), indent=indent, ensure_ascii=False, allow_nan=False)


def header_context(spec: NoiseSpec, params: NoiseParams) -> dict[str, object]:
    """What every header template reads: the spec, its parameters, the software, the
    description's lines and the cell sides (``parameters.j2``).

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams

    Returns
    -------
    dict
    """
    return {
        "spec": spec,
        "params": params,
        "software": software(),
        "description": spec.description.splitlines() if spec.description else [],
        "cell_sides": cell_sides(params),
    }
