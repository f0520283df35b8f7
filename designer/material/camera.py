"""Orbit camera for the material preview: yaw, pitch, distance -> view and projection matrices.

Pure numpy, OpenGL conventions: right-handed world, y up, the camera looks down its -z axis,
clip space z in [-w, w]. Matrices are row-major numpy arrays acting on column vectors
(``clip = projection @ view @ [x, y, z, 1]``); upload ``matrix.T`` to GLSL (column-major).

At yaw 0 and pitch 0 the camera sits on the +z axis looking at the target; positive yaw
turns it towards +x (counter-clockwise seen from above), positive pitch raises it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "MAX_DISTANCE",
    "MAX_PITCH",
    "MIN_DISTANCE",
    "OrbitCamera",
    "look_at",
    "orbit_drag",
    "perspective",
    "zoom",
]

MAX_PITCH = 89.0
"""Largest |pitch| in degrees (the view stays defined: never straight up or down)."""

MIN_DISTANCE = 1.5
"""Closest orbit distance, object units (the preview object fits the unit sphere)."""

MAX_DISTANCE = 20.0
"""Farthest orbit distance, object units."""


def look_at(
    eye: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 1.0, 0.0)
) -> NDArray[np.float64]:
    """World-to-camera matrix of a camera at ``eye`` looking at ``target``.

    Parameters
    ----------
    eye, target : array_like of float, shape (3,)
        World positions; they must differ.
    up : array_like of float, shape (3,)
        Approximate up direction; must not be parallel to ``target - eye``.

    Returns
    -------
    view : ndarray of float64, shape (4, 4)
        Maps ``eye`` to the origin and ``target`` onto the negative z axis.
    """
    eye_v = np.asarray(eye, dtype=np.float64)
    forward = np.asarray(target, dtype=np.float64) - eye_v
    norm = np.linalg.norm(forward)
    if not norm > 0:
        raise ValueError("look_at: eye and target must differ")
    forward /= norm
    right = np.cross(forward, np.asarray(up, dtype=np.float64))
    right_norm = np.linalg.norm(right)
    if not right_norm > 1e-12:
        raise ValueError("look_at: up must not be parallel to the view direction")
    right /= right_norm
    true_up = np.cross(right, forward)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = right, true_up, -forward
    view[:3, 3] = -view[:3, :3] @ eye_v
    return view


def perspective(fov_y: float, aspect: float, near: float, far: float) -> NDArray[np.float64]:
    """OpenGL perspective projection (``gluPerspective``).

    Parameters
    ----------
    fov_y : float
        Vertical field of view, degrees, in (0, 180).
    aspect : float
        Width / height, > 0.
    near, far : float
        Clip distances, ``0 < near < far``.

    Returns
    -------
    projection : ndarray of float64, shape (4, 4)
        Camera space to clip space; depth ``-near`` maps to NDC z = -1 and ``-far`` to +1.
    """
    if not (0 < fov_y < 180 and aspect > 0 and 0 < near < far):
        raise ValueError(
            f"perspective: fov_y {fov_y}, aspect {aspect}, near {near}, far {far}; need "
            "0 < fov_y < 180, aspect > 0, 0 < near < far"
        )
    f = 1.0 / math.tan(math.radians(fov_y) / 2.0)
    projection = np.zeros((4, 4))
    projection[0, 0] = f / aspect
    projection[1, 1] = f
    projection[2, 2] = (far + near) / (near - far)
    projection[2, 3] = 2.0 * far * near / (near - far)
    projection[3, 2] = -1.0
    return projection


@dataclass(frozen=True)
class OrbitCamera:
    """A camera orbiting a target point.

    Attributes
    ----------
    yaw : float
        Degrees about the world y axis; 0 looks from +z, 90 from +x.
    pitch : float
        Degrees of elevation, clamped to [-MAX_PITCH, MAX_PITCH]; positive looks from above.
    distance : float
        From the target, object units, in [MIN_DISTANCE, MAX_DISTANCE].
    fov_y : float
        Vertical field of view, degrees.
    target : (float, float, float)
        The point looked at (the object's centre).
    """

    yaw: float = 25.0
    pitch: float = 20.0
    distance: float = 4.2
    fov_y: float = 30.0
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "pitch", float(np.clip(self.pitch, -MAX_PITCH, MAX_PITCH)))
        object.__setattr__(
            self, "distance", float(np.clip(self.distance, MIN_DISTANCE, MAX_DISTANCE))
        )

    @property
    def eye(self) -> NDArray[np.float64]:
        """Camera position, shape (3,): ``target + distance (cos p sin y, sin p, cos p cos y)``."""
        yaw, pitch = math.radians(self.yaw), math.radians(self.pitch)
        offset = np.array(
            [math.cos(pitch) * math.sin(yaw), math.sin(pitch), math.cos(pitch) * math.cos(yaw)]
        )
        return np.asarray(self.target, dtype=np.float64) + self.distance * offset

    def view_matrix(self) -> NDArray[np.float64]:
        """World-to-camera matrix, shape (4, 4) (see :func:`look_at`).

        Returns
        -------
        ndarray of float64, shape (4, 4)
        """
        return look_at(self.eye, self.target)

    def projection_matrix(self, aspect: float = 1.0) -> NDArray[np.float64]:
        """Perspective projection, shape (4, 4), near/far bracketing the unit sphere.

        Parameters
        ----------
        aspect : float
            Width / height of the viewport.

        Returns
        -------
        ndarray of float64, shape (4, 4)
        """
        near = max(0.05, self.distance - 2.0)
        return perspective(self.fov_y, aspect, near, self.distance + 2.0)

    def view_projection(self, aspect: float = 1.0) -> NDArray[np.float64]:
        """``projection @ view``, shape (4, 4).

        Parameters
        ----------
        aspect : float
            Width / height of the viewport.

        Returns
        -------
        ndarray of float64, shape (4, 4)
        """
        return self.projection_matrix(aspect) @ self.view_matrix()


def orbit_drag(
    camera: OrbitCamera, dx: float, dy: float, degrees_per_pixel: float = 0.4
) -> OrbitCamera:
    """The camera after a mouse drag of ``(dx, dy)`` pixels (screen y down).

    Dragging right turns the object to the right (the camera moves left: yaw decreases);
    dragging down tilts its top towards the viewer (the camera rises: pitch increases).
    Pitch is clamped; yaw is wrapped to [-180, 180).

    Parameters
    ----------
    camera : OrbitCamera
    dx, dy : float
        Mouse movement in pixels.
    degrees_per_pixel : float
        Rotation per pixel of drag.

    Returns
    -------
    OrbitCamera
    """
    yaw = (camera.yaw - dx * degrees_per_pixel + 180.0) % 360.0 - 180.0
    return replace(camera, yaw=yaw, pitch=camera.pitch + dy * degrees_per_pixel)


def zoom(camera: OrbitCamera, steps: float, factor: float = 0.9) -> OrbitCamera:
    """The camera after ``steps`` mouse-wheel notches (positive: closer).

    Parameters
    ----------
    camera : OrbitCamera
    steps : float
        Wheel notches; the distance is multiplied by ``factor ** steps`` and clamped.
    factor : float
        Distance ratio per notch, in (0, 1).

    Returns
    -------
    OrbitCamera
    """
    return replace(camera, distance=camera.distance * factor**steps)
