"""An installed copy starts: the wheel and the sdist, each in a fresh virtual environment.

Both artifacts are built with ``python -m build`` from this checkout, installed with pip into
a new venv each (dependencies from pip's cache or the index, never from the checkout), and
the installed ``gabor-designer`` is run from a folder outside the checkout: ``render`` of a
spec, ``gallery`` of the bundled presets (no PRESETS argument), ``render`` of a bundled
varied preset whose image maps live beside it in the installed package, ``export`` and
``bake``. The venv's ``designer`` must import from its own site-packages, and every output is
read back.
This is what broke before: ``designer.fit`` and ``designer.spectrum`` were missing from an
explicit package list and the presets were not in the wheel at all.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tarfile
import zipfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import designer
from designer.imageio import read_image

ROOT = Path(__file__).resolve().parents[1]
PRESETS = sorted((ROOT / "presets").glob("*.json"))
PRESET_MAPS = sorted(path for path in (ROOT / "presets").glob("*_maps/*") if path.is_file())
VARIED_PRESET = "wood-around-a-knot"  # reads two image maps from presets/wood-around-a-knot_maps/

pytestmark = pytest.mark.install


def _run(command: list[str], cwd: Path, timeout: float = 900) -> subprocess.CompletedProcess[str]:
    """Run outside the checkout, with no PYTHONPATH (so nothing of the checkout leaks in)."""
    environment = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    environment.pop("VIRTUAL_ENV", None)
    result = subprocess.run(
        command, cwd=cwd, env=environment, capture_output=True, text=True, timeout=timeout
    )
    assert result.returncode == 0, (
        f"{' '.join(command)} exited {result.returncode}\n{result.stdout}\n{result.stderr}"
    )
    return result


@pytest.fixture(scope="module")
def artifacts(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The sdist and the wheel, built from the checkout by ``python -m build``."""
    out = tmp_path_factory.mktemp("dist")
    _run([sys.executable, "-m", "build", "--outdir", str(out), str(ROOT)], cwd=out)
    (wheel,) = out.glob("*.whl")
    (sdist,) = out.glob("*.tar.gz")
    return {"wheel": wheel, "sdist": sdist}


def test_wheel_lists_every_package_and_the_data(artifacts: dict[str, Path]) -> None:
    """Every package of the checkout, the shaders and the bundled presets are in the wheel."""
    with zipfile.ZipFile(artifacts["wheel"]) as wheel:
        names = set(wheel.namelist())
    packages = {
        str(path.parent.relative_to(ROOT)).replace(os.sep, "/")
        for path in (ROOT / "designer").rglob("__init__.py")
    }
    for package in packages:
        assert f"{package}/__init__.py" in names, f"package {package} missing from the wheel"
    for preset in PRESETS:
        assert f"designer/presets/{preset.name}" in names
    assert PRESET_MAPS, "no preset maps in the checkout"
    for image in PRESET_MAPS:
        relative = image.relative_to(ROOT / "presets").as_posix()
        assert f"designer/presets/{relative}" in names, f"{relative} missing from the wheel"
    shader_files = [
        path
        for path in (ROOT / "shaders").rglob("*")
        if path.is_file() and path.suffix in {".glsl", ".j2", ".html"}
    ]
    assert any(path.suffix == ".j2" for path in shader_files)  # the export's header templates
    for shader in shader_files:
        relative = shader.relative_to(ROOT / "shaders").as_posix()
        assert f"designer/shaders/{relative}" in names
    assert not any(name.startswith(("tests/", "presets/", "shaders/")) for name in names)


def test_sdist_carries_what_the_wheel_is_built_from(artifacts: dict[str, Path]) -> None:
    with tarfile.open(artifacts["sdist"]) as sdist:
        names = {name.split("/", 1)[1] for name in sdist.getnames() if "/" in name}
    assert {"pyproject.toml", "setup.py", "README.md", "presets/default.json"} <= names
    assert "designer/fit/__init__.py" in names and "shaders/lib/hash.glsl" in names
    for image in PRESET_MAPS:
        assert image.relative_to(ROOT).as_posix() in names, f"{image.name} missing from the sdist"


@pytest.fixture(scope="module", params=["wheel", "sdist"])
def installed(
    request: pytest.FixtureRequest,
    artifacts: dict[str, Path],
    tmp_path_factory: pytest.TempPathFactory,
) -> Iterator[tuple[Path, Path]]:
    """(the venv's bin folder, a work folder outside the checkout) with one artifact installed."""
    kind: str = request.param
    venv = tmp_path_factory.mktemp(f"venv-{kind}")
    work = tmp_path_factory.mktemp(f"work-{kind}")
    _run([sys.executable, "-m", "venv", str(venv)], cwd=work)
    bin_dir = venv / "bin"
    _run(
        [str(bin_dir / "python"), "-m", "pip", "install", "--quiet", str(artifacts[kind])],
        cwd=work,
    )
    yield bin_dir, work


def test_installed_copy_runs_outside_the_checkout(installed: tuple[Path, Path]) -> None:
    bin_dir, work = installed
    where = _run(
        [
            str(bin_dir / "python"),
            "-c",
            "import designer, designer.fit, designer.spectrum; "
            "from designer.resources import presets_folder, shaders_folder; "
            "print(designer.__file__); print(presets_folder()); print(shaders_folder())",
        ],
        cwd=work,
    ).stdout.split("\n")
    site = bin_dir.parent.resolve()
    installed_presets = Path(where[1])
    for line in where[:3]:
        assert Path(line).resolve().is_relative_to(site), f"{line} is not in the venv {site}"
    tool = str(bin_dir / "gabor-designer")

    spec = work / "wood.json"
    spec.write_text((ROOT / "presets" / "wood-grain.json").read_text(encoding="utf-8"))
    _run([tool, "render", str(spec), "-o", "wood.png", "--size", "64x48"], cwd=work)
    image, _ = read_image(work / "wood.png")
    assert image.shape[:2] == (48, 64)
    assert float(np.std(image)) > 0.02, "the render is flat"

    _run([tool, "gallery", "-o", "gallery", "--size", "32"], cwd=work)
    index = (work / "gallery" / "index.html").read_text(encoding="utf-8")
    for preset in PRESETS:
        name = json.loads(preset.read_text(encoding="utf-8")).get("name", preset.stem)
        assert name in index, f"bundled preset {preset.name} missing from the gallery page"
    assert len(list((work / "gallery").rglob("*.exr"))) >= len(PRESETS)

    # a varied preset of the package, its maps read beside it in site-packages: the same
    # pixels as the checkout's (CPU reference on both sides)
    varied = installed_presets / f"{VARIED_PRESET}.json"
    _run(
        [tool, "render", str(varied), "-o", "varied.exr", "--size", "48", "--backend", "cpu"],
        cwd=work,
    )
    image, _ = read_image(work / "varied.exr")
    spec_here = designer.load_spec(ROOT / "presets" / f"{VARIED_PRESET}.json")
    assert spec_here.uses_images
    expected = designer.render(spec_here, 48, 48, backend="cpu")
    np.testing.assert_array_equal(image[:, :, 0], expected)

    _run([tool, "export", str(spec), "-o", "wood.glsl"], cwd=work)
    shader = (work / "wood.glsl").read_text(encoding="utf-8")
    assert not re.search(r"^\s*#\s*include", shader, re.MULTILINE), "an #include is left"
    assert "gn_noise" in shader

    tileable = work / "tile.json"
    tileable.write_text(
        (ROOT / "presets" / "tileable-stone-floor.json").read_text(encoding="utf-8")
    )
    _run([tool, "bake", str(tileable), "-o", "bake", "--size", "32"], cwd=work)
    baked = sorted(path.suffix for path in (work / "bake").rglob("*") if path.is_file())
    assert ".gltf" in baked or ".glb" in baked
    assert ".png" in baked or ".exr" in baked
