"""Underscore names stay inside their module (tests/private_names.py has the rule).

A shared service has a public name in the module that owns it; the rule is checked on the
package's source, and the checker itself on small packages written here, one per kind of
crossing it must catch (and two it must let through).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from private_names import crossings


def test_no_private_name_crosses_a_module_boundary() -> None:
    found = [str(crossing) for crossing in crossings()]
    assert not found, (
        "give these a public name in the module that owns them:\n" + "\n".join(found)
    )


def _package(root: Path, modules: dict[str, str]) -> list[Path]:
    paths = []
    for name, text in modules.items():
        path = root / "designer" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        paths.append(path)
    (root / "designer" / "__init__.py").touch()
    return [*paths, root / "designer" / "__init__.py"]


OWNER = """
_LIMIT = 3

def _helper() -> int:
    return 1

class Renderer:
    def _params_of(self) -> int:
        return 2
"""


@pytest.mark.parametrize(
    ("user", "name"),
    [
        ("from .owner import _helper\n", "_helper"),
        ("from designer.owner import _LIMIT\n", "_LIMIT"),
        ("from . import owner\nvalue = owner._helper()\n", "_helper"),
        ("import designer.owner as owner\nvalue = owner._LIMIT\n", "_LIMIT"),
        ("def use(renderer):\n    return renderer._params_of()\n", "_params_of"),
    ],
)
def test_checker_catches_each_kind_of_crossing(tmp_path: Path, user: str, name: str) -> None:
    files = _package(tmp_path, {"owner.py": OWNER, "user.py": user})
    found = list(crossings(files, tmp_path))
    assert [(c.path, c.name, c.owner) for c in found] == [
        ("designer/user.py", name, "designer.owner")
    ]


@pytest.mark.parametrize(
    "user",
    [
        # its own private name, and one it defines with the same spelling as another module's
        "def _helper() -> int:\n    return 3\n\nvalue = _helper()\n",
        "class Local:\n    def _params_of(self) -> int:\n        return self._params_of()\n",
        # dunder names and private names of other packages are not the package's business
        "from .owner import Renderer\nname = Renderer.__name__\nimport os\nos._exit\n",
    ],
)
def test_checker_lets_local_and_dunder_names_through(tmp_path: Path, user: str) -> None:
    files = _package(tmp_path, {"owner.py": OWNER, "user.py": user})
    assert list(crossings(files, tmp_path)) == []
