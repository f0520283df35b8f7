"""Folders of files that ship inside the package: the shaders and the bundled presets.

In an installed copy (a wheel, an sdist, an editable install) they are the packages
``designer.shaders`` and ``designer.presets`` (``setup.py`` maps the checkout's top-level
``shaders/`` and ``presets/`` folders to them); in a bare source checkout on ``sys.path`` that
was never installed they are those folders themselves.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

__all__ = ["bundled_folder", "presets_folder", "shaders_folder"]

_CHECKOUT = Path(__file__).resolve().parents[1]


def bundled_folder(package: str, checkout_folder: str, probe: str) -> Path:
    """The folder of a data package, installed or in the checkout.

    Parameters
    ----------
    package : str
        Dotted package name, e.g. ``"designer.presets"``.
    checkout_folder : str
        The same folder's name at the top of a source checkout, e.g. ``"presets"``.
    probe : str
        A file or folder name the folder must hold (tells an installed copy from a stray
        namespace package of the same name).

    Returns
    -------
    folder : pathlib.Path
        A folder on disk (the package is never zipped: it ships as plain files). An
        editable install maps no namespace package, so there it is the checkout's folder.
    """
    try:
        spec = importlib.util.find_spec(package)
    except ModuleNotFoundError:
        spec = None
    # A regular package or a namespace package (presets/ has no __init__.py): its folders.
    for location in (spec.submodule_search_locations or []) if spec is not None else []:
        folder = Path(location)
        if (folder / probe).exists():
            return folder
    return _CHECKOUT / checkout_folder


def shaders_folder() -> Path:
    """Folder of the GLSL files (``shaders/`` of the checkout, ``designer/shaders`` installed)."""
    return bundled_folder("designer.shaders", "shaders", "lib")


def presets_folder() -> Path:
    """Folder of the bundled presets (``presets/`` of the checkout, ``designer/presets``
    installed): the GUI's preset library and the gallery's default input."""
    return bundled_folder("designer.presets", "presets", "default.json")
