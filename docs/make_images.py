"""Regenerate the README's and the documentation's figures from the code (``make docs-images``).

- ``docs/images/contact-sheet.png``: the contact sheet of a gallery of every preset in
  ``presets/`` (``gabor-designer gallery``), so a new preset shows up in it;
- ``docs/images/gui.png``: the designer on ``presets/default.json`` once its full preview is on
  screen (``python -m designer.gui --frames N --screenshot``; under ``xvfb-run`` without a
  display);
- ``docs/images/mappings.png``: the stripes preset as a material on a sphere, uv | surface |
  solid mappings (``gabor-designer preview --mapping all``);
- ``docs/images/phasor.png``: each ``presets/phasor-*.json`` as its Gabor noise (``Re Z``,
  the same spec in mode "gabor") beside its phasor output;
- ``docs/images/displacement.png``: coarse solid noise displacing a sphere (top) and the
  plane (bottom), bump only | tessellated | per-pixel (``MaterialPreviewRenderer.render``
  with each method);
- ``docs/images/gui-material.png``: the Material panel on the plane, displacement "side by
  side" (tessellated | per-pixel, captioned), through the imgui test engine scenario
  ``tests/material/gui_material_app.py ... displacement SHOT.png`` (under ``xvfb-run``).

Each image is written atomically (to a temporary name, then renamed); a failing step stops
the script with its output and leaves the old image in place.

Usage: ``python docs/make_images.py [--only NAME ...] [--size PX]``
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
IMAGES = ROOT / "docs" / "images"
NAMES = ("contact-sheet", "gui", "mappings", "phasor", "displacement", "gui-material")
DISPLACEMENT_PANEL = 256  # pixels per side of each panel of displacement.png
PHASOR_PANEL = 224  # pixels per side of each panel of phasor.png
PHASOR_GAP = 8


def _run(command: list[str], display: bool = False) -> None:
    if display and not os.environ.get("DISPLAY"):
        if shutil.which("xvfb-run") is None:
            raise SystemExit("docs images: the GUI screenshot needs a display or xvfb-run")
        command = ["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", *command]
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    proc = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise SystemExit(f"failed: {' '.join(command)}\n{proc.stdout}\n{proc.stderr}")


def _install(made: Path, name: str) -> None:
    target = IMAGES / f"{name}.png"
    staged = target.with_name(f".{name}.tmp.png")
    shutil.copyfile(made, staged)
    os.replace(staged, target)
    print(f"wrote {target.relative_to(ROOT)}")


def contact_sheet(work: Path, size: int) -> None:
    """The gallery's contact sheet of every shipped preset."""
    out = work / "gallery"
    _run(
        [
            sys.executable,
            "-m",
            "designer",
            "gallery",
            "presets",
            "-o",
            str(out),
            "--size",
            str(size),
            "--force",
        ]
    )
    _install(out / "contact-sheet.png", "contact-sheet")


def gui(work: Path) -> None:
    """The designer window on the default preset (enough frames for the full preview)."""
    shot = work / "gui.png"
    env_state = work / "state"
    env_state.mkdir()
    os.environ["GABOR_DESIGNER_STATE_DIR"] = str(env_state)  # no recovery offer in the shot
    _run(
        [
            sys.executable,
            "-m",
            "designer.gui",
            "presets/default.json",
            "--frames",
            "240",
            "--screenshot",
            str(shot),
        ],
        display=True,
    )
    _install(shot, "gui")


def displacement(work: Path) -> None:
    """Bump-only, tessellated and per-pixel displacement side by side, sphere and plane."""
    import moderngl
    import numpy as np

    from designer.imageio import write_display_image
    from designer.material.camera import OrbitCamera
    from designer.material.meshes import builtin_mesh
    from designer.material.preview import DISPLACEMENT_METHODS, MaterialPreviewRenderer
    from designer.spec import load_spec, replace, spec_to_dict

    spec = load_spec(ROOT / "presets" / "solid-isotropic.json")
    material = {**spec_to_dict(spec)["material"], "mapping": "solid"}
    material["displacement"] = {"amplitude": 0.04, "midlevel": 0.0}
    regions = [{"frequency": [3.0, 4.5], "orientation": [0, 360], "elevation": [-90, 90]}]
    spec = replace(spec, material=material, regions=regions, seed=5)
    ctx = moderngl.create_standalone_context(backend="egl", require=430)
    renderer = MaterialPreviewRenderer(ctx)
    rows = []
    for mesh_name, camera in (
        ("sphere", OrbitCamera()),
        ("plane", OrbitCamera(pitch=40.0, distance=3.2)),
    ):
        mesh = builtin_mesh(mesh_name)
        size = DISPLACEMENT_PANEL
        rows.append(
            np.concatenate(
                [
                    renderer.render(spec, mesh, None, size, camera, False, m)
                    for m in DISPLACEMENT_METHODS
                ],
                axis=1,
            )
        )
    renderer.release()
    ctx.release()
    shot = work / "displacement.png"
    write_display_image(shot, np.concatenate(rows, axis=0), spec)
    _install(shot, "displacement")


def gui_material(work: Path) -> None:
    """The Material panel showing the plane tessellated and per-pixel side by side."""
    shot = work / "gui-material.png"
    script = ROOT / "tests" / "material" / "gui_material_app.py"
    result = work / "gui-material.json"
    _run([sys.executable, str(script), str(result), "displacement", str(shot)], display=True)
    if not shot.exists():
        raise SystemExit(f"docs images: {script.name} wrote no screenshot")
    _install(shot, "gui-material")


def mappings(work: Path) -> None:
    """The stripes preset on a sphere with the three mappings side by side."""
    shot = work / "mappings.png"
    _run(
        [
            sys.executable,
            "-m",
            "designer",
            "preview",
            "presets/stripes.json",
            "-o",
            str(shot),
            "--mesh",
            "sphere",
            "--mapping",
            "all",
        ]
    )
    _install(shot, "mappings")


def phasor(work: Path) -> None:
    """The phasor presets: Gabor noise (Re Z) | phasor output, one pair per preset."""
    import numpy as np

    import designer
    from designer.colormap import apply_colormap
    from designer.imageio import write_display_image
    from designer.spec import replace

    panels = []
    spec = None
    for path in sorted((ROOT / "presets").glob("phasor-*.json")):
        spec = designer.load_spec(path)
        stops = spec.colormap.resolved_stops()
        gabor = replace(spec, output={"mode": "gabor"})
        for shown in (gabor, spec):
            values = designer.render(shown, PHASOR_PANEL, PHASOR_PANEL)
            panels.append(apply_colormap(values, stops, shown.output.display_span))
    if spec is None:
        raise SystemExit("docs images: no presets/phasor-*.json")
    gap = np.ones((PHASOR_PANEL, PHASOR_GAP, 3), dtype=np.float32)
    row = [part for panel in panels for part in (panel, gap)][:-1]
    shot = work / "phasor.png"
    write_display_image(shot, np.concatenate(row, axis=1), spec)
    _install(shot, "phasor")


def main() -> int:
    """Regenerate the images named by ``--only`` (default all)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", choices=NAMES, default=list(NAMES))
    parser.add_argument("--size", type=int, default=256, help="gallery render size, pixels")
    args = parser.parse_args()
    IMAGES.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        if "contact-sheet" in args.only:
            contact_sheet(work, args.size)
        if "gui" in args.only:
            gui(work)
        if "mappings" in args.only:
            mappings(work)
        if "phasor" in args.only:
            phasor(work)
        if "displacement" in args.only:
            displacement(work)
        if "gui-material" in args.only:
            gui_material(work)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
