"""An orbit camera: a target point, a distance, yaw and pitch, and a vertical field of view.

Matrices are numpy (4, 4) float64 for column vectors (`p_clip = P @ V @ p`), converted to
float32 column-major only when they are uploaded. Yaw 0 / pitch 0 puts the camera on +Z looking
toward -Z: a FRONT view of the humanoid (who faces +Z), with the humanoid's left (+X) on the
image's right.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snhc.content.errors import ConfigError

# Presets: (yaw, pitch) in radians. Yaw turns the camera about +Y, from +Z toward +X.
PRESETS: dict[str, tuple[float, float]] = {
    "front": (0.0, 0.0),
    "side": (math.pi / 2, 0.0),  # on the humanoid's left (+X), looking toward -X
    "three-quarter": (math.radians(35.0), math.radians(15.0)),
}
MAX_PITCH = math.radians(89.0)


def check_camera(name: object) -> str:
    """`name` if it is a preset; a ConfigError (a ValueError) that lists them if not."""
    if not isinstance(name, str) or name not in PRESETS:
        raise ConfigError(f"camera {name!r} is not a preset: {', '.join(PRESETS)}")
    return name


@dataclass
class Camera:
    target: np.ndarray  # (3,) the point the camera looks at and orbits around
    distance: float  # from the eye to the target
    yaw: float = 0.0  # radians about +Y, 0 = on +Z
    pitch: float = 0.0  # radians, positive = above the target looking down
    fov_y: float = math.radians(35.0)
    aspect: float = 4.0 / 3.0  # width / height

    @classmethod
    def preset(
        cls, name: str, bounds: np.ndarray, aspect: float = 4.0 / 3.0, margin: float = 1.1,
        *, points: np.ndarray | None = None,
    ) -> Camera:
        """A camera from preset `name` that frames the box `bounds` ((2, 3) min, max); with
        `points` ((K, 3), inside `bounds`), close enough that just those stay in view."""
        yaw, pitch = PRESETS[check_camera(name)]
        lo, hi = np.asarray(bounds, dtype=np.float64)
        cam = cls(target=(lo + hi) / 2, distance=1.0, yaw=yaw, pitch=pitch, aspect=aspect)
        cam.frame(bounds, margin, points=points)
        return cam

    def frame(self, bounds: np.ndarray, margin: float = 1.1, *,
              points: np.ndarray | None = None) -> None:
        """Aim at the centre of `bounds` and pick the distance at which every corner of it (or
        every one of `points`, a tighter fit for a figure that is not a box) is in view.

        For a point at camera-space offset (x, y, z) from the target (z toward the eye), it is
        in view when |x| <= (d - z) tan(fov_x / 2) and |y| <= (d - z) tan(fov_y / 2).
        """
        lo, hi = np.asarray(bounds, dtype=np.float64)
        self.target = (lo + hi) / 2
        if points is None:
            points = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                               for z in (lo[2], hi[2])])
        offsets = np.asarray(points, dtype=np.float64).reshape(-1, 3) - self.target
        right, up, back = self.basis()
        x, y, z = offsets @ right, offsets @ up, offsets @ back
        ty = math.tan(self.fov_y / 2)
        tx = ty * self.aspect
        need = np.maximum(z + np.abs(x) * margin / tx, z + np.abs(y) * margin / ty)
        extent = float(np.linalg.norm(hi - lo))
        self.distance = max(float(need.max()), 1e-3 * extent, 1e-6)

    # -- the pose of the eye ---------------------------------------------------------------
    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit right, up and back (target → eye) vectors of the camera in world space."""
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        cp, sp = math.cos(self.pitch), math.sin(self.pitch)
        back = np.array([sy * cp, sp, cy * cp])
        right = np.array([cy, 0.0, -sy])
        up = np.cross(back, right)
        return right, up, back

    @property
    def eye(self) -> np.ndarray:
        return np.asarray(self.target, dtype=np.float64) + self.basis()[2] * self.distance

    @property
    def near_far(self) -> tuple[float, float]:
        # A ratio of 1e4 keeps 24-bit depth precise over the model and a far-away floor.
        return self.distance / 100.0, self.distance * 100.0

    def view(self) -> np.ndarray:
        """World → camera (eye at origin, looking down -Z, +Y up)."""
        right, up, back = self.basis()
        m = np.eye(4)
        m[0, :3], m[1, :3], m[2, :3] = right, up, back
        m[:3, 3] = -m[:3, :3] @ self.eye
        return m

    def projection(self) -> np.ndarray:
        """OpenGL perspective projection (camera → clip, depth -1..1)."""
        near, far = self.near_far
        f = 1.0 / math.tan(self.fov_y / 2)
        m = np.zeros((4, 4))
        m[0, 0], m[1, 1] = f / self.aspect, f
        m[2, 2] = (far + near) / (near - far)
        m[2, 3] = 2 * far * near / (near - far)
        m[3, 2] = -1.0
        return m

    def view_projection(self) -> np.ndarray:
        return self.projection() @ self.view()

    def project(self, points: np.ndarray, size: tuple[int, int]) -> np.ndarray:
        """World points (K, 3) → pixel (column, row) with row 0 at the TOP, as `read_rgb` gives."""
        w, h = size
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        clip = np.c_[p, np.ones(len(p))] @ self.view_projection().T
        ndc = clip[:, :3] / clip[:, 3:4]
        return np.c_[(ndc[:, 0] + 1) / 2 * w, (1 - ndc[:, 1]) / 2 * h]

    # -- what the mouse does -----------------------------------------------------------------
    def orbit(self, d_yaw: float, d_pitch: float) -> None:
        """Turn the eye about the target (radians); pitch stops short of the poles."""
        self.yaw = (self.yaw + d_yaw) % (2 * math.pi)
        self.pitch = min(max(self.pitch + d_pitch, -MAX_PITCH), MAX_PITCH)

    def zoom(self, factor: float) -> None:
        """Move toward the target (factor < 1) or away from it (factor > 1)."""
        if factor <= 0:
            raise ValueError("zoom factor must be positive")
        self.distance *= factor

    def pan(self, dx: float, dy: float) -> None:
        """Slide the scene on screen by dx (rightward) and dy (upward), in view heights.

        Target and eye move together in the view plane. A drag of the whole window height
        (dy = 1) moves the scene by what the window shows vertically at the target's depth,
        so the point under the mouse stays under it.
        """
        right, up, _ = self.basis()
        height = 2 * self.distance * math.tan(self.fov_y / 2)
        self.target = np.asarray(self.target, dtype=np.float64) + (-dx * right - dy * up) * height
