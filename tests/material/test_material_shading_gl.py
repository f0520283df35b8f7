"""The material preview's shading against independent expectations (not just "images differ").

A sphere with a constant material (the noise then changes nothing: constant albedo, flat
roughness and metalness ranges, no bump), lit by one directional light and no ambient, is
rendered and compared, pixel by pixel, with what the textbook formulas give at the points
and normals that :meth:`MaterialPreviewRenderer.render_values` reports for the same camera:

- **Lambert's cosine law** on a white, fully rough (GGX alpha = 1) dielectric: linear
  radiance ``E max(n.l, 0) [(1 - F0) / pi + F0 D V]`` with ``F0 = 0.04``, and at alpha = 1
  ``D = 1 / pi`` and the height-correlated Smith ``V = 1 / (2 (n.l + n.v))`` (Heitz 2014).
  The light is 30 degrees from the camera's axis (the sphere spans another +-14 degrees of
  view directions), so ``v.h > 0.92``, Schlick's ``(1 - v.h)^5 < 1e-5`` and ``F = F0``.
  Points turned away from the light are black.
- **The GGX highlight position** on a white, glossy metal: the brightest pixel is where the
  normal is the half vector ``h = normalize(v + l)`` (the mirror direction of the light), not
  where ``n.l`` or ``n.v`` peak.

Colours are compared as 8-bit sRGB (IEC 61966-2-1 encoding of the expected radiance): within 1
level at 99 % of the pixels (the readback is RGBA8, and the GPU computes in float32 what is
expected in float64), within 2 everywhere. The 2 are pixels where the 4x MSAA resolve averages
fragments of two triangles of the tessellated sphere, each with its normal extrapolated to the
pixel centre, seen near the dark terminator where sRGB is steepest (measured: at most 1.5
levels, 12 of 10108 pixels above 1). Pixels next to the silhouette are left out.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.ndimage import binary_erosion

from designer.material.camera import OrbitCamera
from designer.material.meshes import builtin_mesh
from designer.material.preview import Lighting, MaterialPreviewRenderer
from designer.spec import NoiseSpec, load_spec, replace

pytestmark = pytest.mark.gl

ROOT = Path(__file__).resolve().parents[2]
SIZE = 128
CAMERA = OrbitCamera(yaw=0.0, pitch=0.0)  # on +z, looking at the sphere's centre
NO_LIGHT = (0.0, 0.0, 0.0)
F0 = 0.04  # dielectric reflectance at normal incidence (shaders/material.glsl)


def _direction(off_view_degrees: float, around_degrees: float) -> tuple[float, float, float]:
    """A unit vector ``off_view_degrees`` from +z (towards the camera), turned ``around``."""
    off, around = math.radians(off_view_degrees), math.radians(around_degrees)
    return (
        math.sin(off) * math.cos(around),
        math.sin(off) * math.sin(around),
        math.cos(off),
    )


def _material(**material: Any) -> NoiseSpec:
    spec = load_spec(ROOT / "presets" / "stripes.json")
    return replace(spec, material={"mapping": "surface", "height": 0.0, **material})


def _srgb8(linear: NDArray[np.float64]) -> NDArray[np.float64]:
    """8-bit sRGB code values of linear radiance (IEC 61966-2-1), before rounding."""
    c = np.clip(linear, 0.0, 1.0)
    encoded = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)
    return 255.0 * encoded


@pytest.fixture(scope="module")
def geometry(preview_renderer: MaterialPreviewRenderer) -> dict[str, NDArray[Any]]:
    """Per pixel: object-space point, unit normal, unit view vector, and the interior mask."""
    samples = preview_renderer.render_values(
        _material(), builtin_mesh("sphere"), "surface", SIZE, CAMERA
    )
    position = samples.position.astype(np.float64)
    view = CAMERA.eye - position
    view /= np.linalg.norm(view, axis=2, keepdims=True)
    interior = binary_erosion(samples.mask, iterations=2)
    return {
        "position": position,
        "normal": samples.normal.astype(np.float64),
        "view": view,
        "interior": interior,
    }


def _renderer(gl_context: Any, light: tuple[float, float, float], colour: Any) -> Any:
    lighting = Lighting(
        directions=(light, (0.0, 0.0, 1.0)),
        colours=(colour, NO_LIGHT),
        sky=NO_LIGHT,
        ground=NO_LIGHT,
    )
    return MaterialPreviewRenderer(gl_context, lighting)


@pytest.fixture
def lit(gl_context: Any) -> Iterator[Any]:
    made: list[MaterialPreviewRenderer] = []

    def make(light: tuple[float, float, float], colour: Any) -> MaterialPreviewRenderer:
        made.append(_renderer(gl_context, light, colour))
        return made[-1]

    yield make
    for renderer in made:
        renderer.release()
    assert gl_context.error == "GL_NO_ERROR"


def test_diffuse_sphere_follows_lamberts_cosine_law(
    lit: Any, geometry: dict[str, NDArray[Any]]
) -> None:
    light = np.array(_direction(30.0, 35.0))
    irradiance = np.array([2.4, 1.8, 1.2])  # per channel, so a channel mix-up shows
    renderer = lit(tuple(light), tuple(irradiance))
    spec = _material(albedo="#ffffff", roughness=[1.0, 1.0], metalness=[0.0, 0.0])
    image = renderer.render(spec, builtin_mesh("sphere"), "surface", SIZE, CAMERA)

    normal, view, interior = geometry["normal"], geometry["view"], geometry["interior"]
    n_dot_l = normal @ light
    n_dot_v = np.maximum(np.sum(normal * view, axis=2), 1e-4)
    half = view + light
    half /= np.linalg.norm(half, axis=2, keepdims=True)
    # F = F0: Schlick's term (1 - v.h)^5 is below 1e-5 everywhere on the sphere
    assert float(np.max((1.0 - np.sum(view * half, axis=2)[interior]) ** 5)) < 1e-5
    # Lambert, plus the GGX lobe at alpha = 1: D = 1/pi, V = 1/(2 (n.l + n.v)), F = F0
    lit_side = np.maximum(n_dot_l, 0.0)
    brdf = (1.0 - F0) / math.pi + F0 / math.pi / (2.0 * np.maximum(lit_side + n_dot_v, 1e-7))
    expected = _srgb8(irradiance * (brdf * lit_side)[..., None])

    difference = np.abs(image.astype(np.float64) - expected)[interior]
    assert interior.sum() > 0.4 * math.pi * (SIZE / 2.3) ** 2  # most of the disc
    assert np.percentile(difference, 99) <= 1.0, f"99 % within {np.percentile(difference, 99)}"
    assert difference.max() <= 2.0, f"max {difference.max():.2f} levels"
    # the test spans the whole cosine: bright near n = l, black where n.l < 0
    shadow = interior & (n_dot_l < -0.02)
    assert shadow.sum() >= 20 and np.all(image[shadow] == 0)
    assert float(expected[interior].max()) > 200.0 and float(expected[interior].min()) < 10.0


def test_glossy_highlight_sits_where_the_normal_is_the_half_vector(
    lit: Any, geometry: dict[str, NDArray[Any]]
) -> None:
    light = np.array(_direction(50.0, 30.0))
    renderer = lit(tuple(light), (0.06, 0.06, 0.06))  # peak below 1: no clipped plateau
    spec = _material(albedo="#ffffff", roughness=[0.3, 0.3], metalness=[1.0, 1.0])
    image = renderer.render(spec, builtin_mesh("sphere"), "surface", SIZE, CAMERA)

    normal, view, interior = geometry["normal"], geometry["view"], geometry["interior"]
    half = view + light
    half /= np.linalg.norm(half, axis=2, keepdims=True)

    def peak(score: NDArray[np.float64]) -> NDArray[np.float64]:
        masked = np.where(interior, score, -np.inf)
        return np.array(np.unravel_index(np.argmax(masked), masked.shape), dtype=float)

    brightness = image.astype(np.float64).sum(axis=2)
    measured = peak(brightness)
    mirror = peak(np.sum(normal * half, axis=2))  # n = h
    facing_light = peak(normal @ light)  # n = l
    facing_camera = peak(np.sum(normal * view, axis=2))  # n = v
    assert brightness.max() < 3 * 255  # not clipped to white
    assert np.linalg.norm(measured - mirror) <= 1.5, (measured, mirror)
    assert np.linalg.norm(mirror - facing_light) > 10.0
    assert np.linalg.norm(mirror - facing_camera) > 10.0
    # light from the upper right (x right, y up; row 0 at the top): highlight up and right
    centre = (SIZE - 1) / 2.0
    assert measured[1] > centre + 5 and measured[0] < centre - 5
    # a glossy lobe: dark a quarter of the sphere away from the highlight
    far = interior & (np.sum(normal * half, axis=2) < math.cos(math.radians(45.0)))
    assert float(brightness[far].max()) < 0.1 * float(brightness.max())
