"""Private names (``_name``) that cross module boundaries inside the ``designer`` package.

A leading underscore says "this module's own": a shared service needs a public name in the
module that owns it (and an entry in its ``__all__`` where it has one). This module finds the
breaks of that rule without importing anything, from the source text:

- ``from designer.x import _name`` (absolute or relative) in another module;
- ``module._name`` where ``module`` is bound by an import of a ``designer`` module;
- ``anything._name`` where ``_name`` is defined by some other ``designer`` module (a function,
  class, constant, method or ``self._attribute``) and nowhere in the module that uses it, as
  ``renderer._params_of(spec)`` did.

Dunder names (``__init__``) are not private. Run as a script to list the breaks.
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "designer"


@dataclass(frozen=True)
class Crossing:
    """One use of another module's private name: where, which name and whose it is."""

    path: str
    line: int
    name: str
    owner: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: {self.name} (private to {self.owner})"


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def module_name(path: Path, root: Path = ROOT) -> str:
    """The dotted module name of a file under ``root`` (the folder that holds ``designer/``)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(module: str, is_package: bool, target: str | None, level: int) -> str:
    if level == 0:
        return target or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (level - 1)] if level > 1 else base
    return ".".join([*base, target] if target else base)


def _defined_private(tree: ast.AST) -> set[str]:
    """Private names a module defines: defs, classes, assignments and attributes it sets."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.arg):
            names.add(node.arg)
    return {name for name in names if _is_private(name)}


def package_files() -> list[Path]:
    """Every Python file of the package, sorted."""
    return sorted(PACKAGE.rglob("*.py"))


def crossings(files: list[Path] | None = None, root: Path = ROOT) -> Iterator[Crossing]:
    """Every use of a private name outside the module that defines it.

    Parameters
    ----------
    files : list of Path, optional
        The modules to read (default: the whole package); names are owned by these only.
    root : Path
        The folder that holds the ``designer`` package (module names are relative to it).
    """
    files = package_files() if files is None else files
    trees = {path: ast.parse(path.read_text(encoding="utf-8"), str(path)) for path in files}
    owners: dict[str, set[str]] = {}
    defined: dict[Path, set[str]] = {}
    for path, tree in trees.items():
        defined[path] = _defined_private(tree)
        for name in defined[path]:
            owners.setdefault(name, set()).add(module_name(path, root))
    for path, tree in trees.items():
        here = module_name(path, root)
        is_package = path.name == "__init__.py"
        relative = path.relative_to(root).as_posix()
        module_aliases: dict[str, str] = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                source = _resolve(here, is_package, node.module, node.level)
                if not (source == "designer" or source.startswith("designer.")):
                    continue
                for alias in node.names:
                    if _is_private(alias.name) and source != here:
                        yield Crossing(relative, node.lineno, alias.name, source)
                    module_aliases[alias.asname or alias.name] = f"{source}.{alias.name}"
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.startswith("designer"):
                        module_aliases[alias.asname or alias.name.split(".")[0]] = (
                            alias.name if alias.asname else alias.name.split(".")[0]
                        )
        for node in ast.walk(tree):
            if not isinstance(node, ast.Attribute) or not _is_private(node.attr):
                continue
            value = node.value
            if isinstance(value, ast.Name) and value.id in module_aliases:
                owner = module_aliases[value.id]
                if owner != here:
                    yield Crossing(relative, node.lineno, node.attr, owner)
                continue
            if node.attr in defined[path]:
                continue
            others = owners.get(node.attr, set()) - {here}
            if others:
                yield Crossing(relative, node.lineno, node.attr, ", ".join(sorted(others)))


if __name__ == "__main__":
    found = list(crossings())
    for crossing in found:
        print(crossing)
    print(f"{len(found)} private name(s) used outside their module", file=sys.stderr)
    sys.exit(1 if found else 0)
