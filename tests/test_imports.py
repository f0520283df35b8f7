"""The package's import graph: no cycles, and every import points down the layers.

Imports are read from the source (``ast``), including those inside functions and under
``if TYPE_CHECKING:``, so a cycle cannot hide behind a deferred import. The layers, top to
bottom (a module may import its own layer's modules and any below, never one above):

====  ===============================================================================
4     the facade ``designer``, ``__main__``, ``cli``, ``gui``, ``gallery``
3     ``material``, ``spectrum``, ``api``, ``export``, ``baking``, ``fit``, ``scaleout``
2     ``gpu``, ``reference``
1     ``params``, ``phasor``, ``normalization``, ``imageio``
0     ``spec``, ``prng``, ``colormap``, ``atomic``, ``tiling``, ``schema``, ``version``,
      ``templates`` (data)
====  ===============================================================================

A new module gets a row in :data:`LAYERS` (the test fails until it has one).
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "designer"

LAYERS: dict[str, int] = {
    "designer": 4,  # the facade: designer/__init__.py
    "__main__": 4,
    "cli": 4,
    "gui": 4,
    "gallery": 4,
    "material": 3,
    "spectrum": 3,
    "api": 3,
    "export": 3,
    "baking": 3,
    "fit": 3,
    "scaleout": 3,
    "gpu": 2,
    "reference": 2,
    "params": 1,
    "phasor": 1,
    "normalization": 1,
    "imageio": 1,
    "video": 1,
    "fields": 1,
    "jsontext": 0,
    "imageheader": 0,
    "spec": 0,
    "prng": 0,
    "animation": 0,
    "progress": 0,
    "resources": 0,
    "colormap": 0,
    "atomic": 0,
    "tiling": 0,
    "schema": 0,
    "version": 0,
    "templates": 0,
}
"""Layer of each top-level module or subpackage of ``designer`` (higher imports lower)."""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def _imported(module: str, path: Path, known: dict[str, Path]) -> Iterator[str]:
    """Modules of the package that ``module`` imports, anywhere in its source."""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names if alias.name in known)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join([*base, *([node.module] if node.module else [])])
            else:
                target = node.module or ""
            if not (target == "designer" or target.startswith("designer.")):
                continue
            for alias in node.names:
                submodule = f"{target}.{alias.name}"
                yield submodule if submodule in known else target


def import_graph() -> dict[str, set[str]]:
    """``module -> modules it imports`` over every module of ``designer``."""
    known = _modules()
    graph: dict[str, set[str]] = {}
    for module, path in known.items():
        graph[module] = {name for name in _imported(module, path, known) if name != module}
    return graph


def _layer_key(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as ``[a, b, ..., a]``, or None.

    A package's ``__init__`` importing its submodules is an edge like any other, so a
    submodule importing the package back (instead of its sibling module) is a cycle.
    """
    edges = graph
    state: dict[str, int] = {}  # 1 = on the stack, 2 = done
    stack: list[str] = []

    def visit(module: str) -> list[str] | None:
        state[module] = 1
        stack.append(module)
        for target in sorted(edges.get(module, ())):
            if state.get(target) == 1:
                return [*stack[stack.index(target) :], target]
            if target not in state and (cycle := visit(target)) is not None:
                return cycle
        stack.pop()
        state[module] = 2
        return None

    for module in sorted(edges):
        if module not in state and (cycle := visit(module)) is not None:
            return cycle
    return None


def test_every_module_has_a_layer() -> None:
    missing = sorted({_layer_key(m) for m in _modules()} - set(LAYERS))
    assert not missing, f"give these modules a layer in tests/test_imports.py LAYERS: {missing}"


def test_no_import_cycles() -> None:
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_imports_point_down_the_layers() -> None:
    upward = [
        f"{module} (layer {LAYERS[_layer_key(module)]}) imports {target} "
        f"(layer {LAYERS[_layer_key(target)]})"
        for module, targets in import_graph().items()
        for target in sorted(targets)
        if LAYERS.get(_layer_key(target), 0) > LAYERS.get(_layer_key(module), 0)
        and _layer_key(module) != "designer"
    ]
    assert not upward, "imports against the layers:\n" + "\n".join(upward)


@pytest.mark.parametrize(
    ("graph", "expected"),
    [
        ({"a": {"b"}, "b": {"c"}, "c": set()}, None),
        ({"a": {"b"}, "b": {"c"}, "c": {"a"}}, ["a", "b", "c", "a"]),
        ({"p": {"p.x"}, "p.x": set()}, None),  # a package re-exporting its submodule
        ({"p": {"p.x"}, "p.x": {"p"}}, ["p", "p.x", "p"]),  # ... importing the package back
    ],
)
def test_find_cycle_on_small_graphs(graph: dict[str, set[str]], expected: list[str] | None) -> None:
    cycle = find_cycle(graph)
    if expected is None:
        assert cycle is None
    else:
        assert cycle is not None
        assert set(cycle) == set(expected)
        assert cycle[0] == cycle[-1]


def test_the_graph_sees_deferred_imports(tmp_path: Path) -> None:
    """An import inside a function is an edge (the old params <-> normalization cycle hid
    behind two of them)."""
    source = "def f():\n    from .spec import NoiseSpec\n    return NoiseSpec\n"
    module = tmp_path / "mod.py"
    module.write_text(source)
    known = {"designer.mod": module, "designer.spec": PACKAGE / "spec.py"}
    assert set(_imported("designer.mod", module, known)) == {"designer.spec"}
