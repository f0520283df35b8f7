"""Orbit camera math: look-at, perspective, orbit position, drag and zoom."""

from __future__ import annotations

import math

import numpy as np
import pytest

from designer.material.camera import (
    MAX_DISTANCE,
    MAX_PITCH,
    MIN_DISTANCE,
    OrbitCamera,
    look_at,
    orbit_drag,
    perspective,
    zoom,
)


def transform(matrix: np.ndarray, point: tuple[float, float, float]) -> np.ndarray:
    result = matrix @ np.array([*point, 1.0])
    return result[:3] / result[3]


def test_look_at_moves_eye_to_origin_and_target_down_minus_z() -> None:
    eye, target = (3.0, 2.0, 5.0), (0.5, -1.0, 0.0)
    view = look_at(eye, target)
    assert transform(view, eye) == pytest.approx([0, 0, 0], abs=1e-12)
    distance = math.dist(eye, target)
    assert transform(view, target) == pytest.approx([0, 0, -distance], abs=1e-12)
    assert np.allclose(view[:3, :3] @ view[:3, :3].T, np.eye(3))  # a rotation
    assert np.linalg.det(view[:3, :3]) == pytest.approx(1.0)  # right-handed
    up_in_camera = view[:3, :3] @ np.array([0.0, 1.0, 0.0])
    assert up_in_camera[1] > 0  # world up stays up on screen
    with pytest.raises(ValueError, match="differ"):
        look_at(eye, eye)
    with pytest.raises(ValueError, match="parallel"):
        look_at((0, 5, 0), (0, 0, 0))


def test_perspective_maps_near_and_far_planes() -> None:
    projection = perspective(60.0, 2.0, 0.5, 10.0)
    assert transform(projection, (0, 0, -0.5))[2] == pytest.approx(-1.0)
    assert transform(projection, (0, 0, -10.0))[2] == pytest.approx(1.0)
    top = math.tan(math.radians(30.0)) * 4.0  # the top edge of the frustum at depth 4
    assert transform(projection, (0, top, -4.0))[1] == pytest.approx(1.0)
    assert transform(projection, (2 * top, 0, -4.0))[0] == pytest.approx(1.0)  # aspect 2
    with pytest.raises(ValueError, match="near"):
        perspective(60.0, 1.0, 1.0, 0.5)


@pytest.mark.parametrize(
    ("yaw", "pitch", "expected"),
    [(0, 0, (0, 0, 1)), (90, 0, (1, 0, 0)), (180, 0, (0, 0, -1)), (0, 45, (0, 0.7071, 0.7071))],
)
def test_orbit_eye_positions(yaw: float, pitch: float, expected: tuple[float, ...]) -> None:
    camera = OrbitCamera(yaw=yaw, pitch=pitch, distance=2.0)
    assert camera.eye == pytest.approx(2.0 * np.array(expected), abs=1e-4)
    # The target projects to the centre of the image, in front of the camera.
    clip = camera.view_projection() @ np.array([0.0, 0.0, 0.0, 1.0])
    assert clip[3] > 0
    assert clip[:2] / clip[3] == pytest.approx([0, 0], abs=1e-12)


def test_default_camera_frames_the_unit_sphere() -> None:
    camera = OrbitCamera()
    matrix = camera.view_projection()
    directions = np.random.default_rng(1).normal(size=(500, 3))
    points = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    ndc = np.array([transform(matrix, tuple(p)) for p in points])
    assert np.abs(ndc).max() < 1.0  # every point of the unit sphere inside the image
    assert np.abs(ndc[:, :2]).max() > 0.7  # and it fills most of it


def test_drag_turns_and_tilts() -> None:
    camera = OrbitCamera(yaw=0.0, pitch=0.0)
    right = orbit_drag(camera, 10.0, 0.0, degrees_per_pixel=1.0)
    assert right.yaw == pytest.approx(-10.0)  # camera moves left: object turns right
    assert right.pitch == 0.0
    down = orbit_drag(camera, 0.0, 10.0, degrees_per_pixel=1.0)
    assert down.pitch == pytest.approx(10.0)
    assert down.eye[1] > 0  # the camera rose
    assert orbit_drag(camera, 0.0, 500.0, 1.0).pitch == MAX_PITCH
    assert orbit_drag(camera, 0.0, -500.0, 1.0).pitch == -MAX_PITCH
    wrapped = orbit_drag(OrbitCamera(yaw=170.0), -20.0, 0.0, 1.0)
    assert wrapped.yaw == pytest.approx(-170.0)
    assert camera.yaw == 0.0  # frozen value: the original is unchanged


def test_zoom_is_multiplicative_and_clamped() -> None:
    camera = OrbitCamera(distance=4.0)
    assert zoom(camera, 1).distance == pytest.approx(3.6)
    assert zoom(zoom(camera, 2), -2).distance == pytest.approx(4.0)
    assert zoom(camera, 100).distance == MIN_DISTANCE
    assert zoom(camera, -100).distance == MAX_DISTANCE
    assert OrbitCamera(pitch=120.0).pitch == MAX_PITCH
