"""Pictures of the simulated robot: MuJoCo's offscreen renderer with the tracking camera."""

from __future__ import annotations

import mujoco
import numpy as np

from hexagait.robot import names

NO_GL = (
    "MuJoCo cannot render offscreen here: install Debian's libegl1 and libegl-mesa0 "
    "(MUJOCO_GL=egl, the command line's default without a display) or libosmesa6 and set "
    "MUJOCO_GL=osmesa; from Python, set MUJOCO_GL before MuJoCo is imported"
)


def set_physics(model: mujoco.MjModel, data: mujoco.MjData, physics: np.ndarray) -> None:
    """Put a full physics state (``mjSTATE_FULLPHYSICS``) in ``data``, positions computed."""
    mujoco.mj_setState(model, data, physics, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    mujoco.mj_forward(model, data)


class FrameRenderer:
    """Frames (H, W, 3) of full physics states, seen by the camera that tracks the torso."""

    def __init__(self, model: mujoco.MjModel, height: int = 480, width: int = 640) -> None:
        self.model = model
        try:
            self._renderer = mujoco.Renderer(model, height, width)
        except Exception as exc:  # MuJoCo raises several kinds when no GL context can be made
            raise RuntimeError(NO_GL) from exc
        self.data = mujoco.MjData(model)
        self._camera = model.camera(names.TRACK_CAMERA).id

    def render(self, physics: np.ndarray) -> np.ndarray:
        """The frame of one physics state."""
        set_physics(self.model, self.data, physics)
        self._renderer.update_scene(self.data, camera=self._camera)
        return self._renderer.render()

    def close(self) -> None:
        """Free the GL context."""
        self._renderer.close()
