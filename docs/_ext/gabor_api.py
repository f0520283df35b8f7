"""Sphinx extension: the constants that a public package re-exports, in the API pages.

A package such as :mod:`designer.spec` re-exports constants from its submodules
(``designer.spec.FORMAT`` is defined, with its doc comment, in ``designer.spec.models``).
``automodule`` leaves them out: the package itself has no doc comment for them, and autodoc
documents module-level data only where it has one. The directive
``reexported-data PACKAGE`` writes an ``autodata`` entry for every name of the package's
``__all__`` that is neither a class nor a routine nor a module, and the
``autodoc-process-docstring`` hook gives each the doc comment of the submodule that defines
it. A constant without a doc comment anywhere is a build warning (an error with ``-W``).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from typing import Any

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.pycode import ModuleAnalyzer
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)


def defining_comment(package_name: str, name: str) -> list[str] | None:
    """The doc comment of ``package_name.name``: the package's own, or its defining submodule's.

    Parameters
    ----------
    package_name : str
        A package, e.g. ``"designer.spec"``.
    name : str
        A name of its namespace, e.g. ``"FORMAT"``.

    Returns
    -------
    list of str or None
        The comment's lines, or None when no module has one for the same object.
    """
    own = ModuleAnalyzer.for_module(package_name).find_attr_docs().get(("", name))
    if own:
        return list(own)
    package = importlib.import_module(package_name)
    value = getattr(package, name, None)
    for info in pkgutil.iter_modules(getattr(package, "__path__", [])):
        if info.name == "__main__":  # running it is not importing it
            continue
        module_name = f"{package_name}.{info.name}"
        module = importlib.import_module(module_name)
        if getattr(module, name, None) is not value:
            continue
        comment = ModuleAnalyzer.for_module(module_name).find_attr_docs().get(("", name))
        if comment:
            return list(comment)
    return None


def reexported_data(package_name: str) -> list[str]:
    """The names of ``package_name.__all__`` that are data (constants), in ``__all__`` order."""
    package = importlib.import_module(package_name)
    names = []
    for name in getattr(package, "__all__", ()):
        value = getattr(package, name)
        if inspect.isclass(value) or inspect.isroutine(value) or inspect.ismodule(value):
            continue
        if ("", name) in ModuleAnalyzer.for_module(package_name).find_attr_docs():
            continue  # documented by the package itself: automodule shows it
        names.append(name)
    return names


class ReexportedData(SphinxDirective):
    """``.. reexported-data:: PACKAGE``: ``autodata`` of the package's re-exported constants."""

    required_arguments = 1
    has_content = False

    def run(self) -> list[nodes.Node]:
        package_name = self.arguments[0]
        lines = StringList()
        for name in reexported_data(package_name):
            if defining_comment(package_name, name) is None:
                logger.warning(
                    "%s.%s is public (in __all__) but has no doc comment",
                    package_name,
                    name,
                    location=(self.env.docname, self.lineno),
                )
            lines.append(f".. autodata:: {package_name}.{name}", self.env.docname)
            lines.append("   :no-value:", self.env.docname)
            lines.append("", self.env.docname)
        container = nodes.container()
        self.state.nested_parse(lines, self.content_offset, container)
        return list(container.children)


def _data_docstring(
    app: Sphinx, what: str, name: str, obj: object, options: object, lines: list[str]
) -> None:
    """A re-exported constant gets the doc comment of its definition (before numpydoc)."""
    if what != "data" or "." not in name:
        return
    package_name, _, attr = name.rpartition(".")
    try:
        package = importlib.import_module(package_name)
    except ImportError:
        return
    if not hasattr(package, "__path__"):
        return
    comment = defining_comment(package_name, attr)
    if comment is not None:
        lines[:] = comment


def setup(app: Sphinx) -> dict[str, Any]:
    """Register ``reexported-data`` and the docstring hook."""
    app.add_directive("reexported-data", ReexportedData)
    app.connect("autodoc-process-docstring", _data_docstring, priority=400)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
