"""Which GL backend MuJoCo renders offscreen with, chosen by the application that renders.

MuJoCo reads ``MUJOCO_GL`` once, when it is first imported, so a backend can
only be chosen before that. Importing hexagait chooses nothing: the command
line calls :func:`choose_gl_backend` as it starts, and a Python user without a
display sets ``MUJOCO_GL=egl`` (or calls it first), as MuJoCo's own offscreen
examples do. Where MuJoCo cannot render, ``hexagait.sim.render`` says what to
install or set.
"""

from __future__ import annotations

import ctypes.util
import os
import sys


def offscreen_gl_backend() -> str | None:
    """The backend to render offscreen with where none is chosen: EGL on Linux without a
    display where libEGL is installed; None where the user chose one, or there is a
    display (GLFW's default serves), or no EGL."""
    if "MUJOCO_GL" in os.environ or not sys.platform.startswith("linux"):
        return None
    if os.environ.get("DISPLAY") or not ctypes.util.find_library("EGL"):
        return None
    return "egl"


def choose_gl_backend() -> bool:
    """Set ``MUJOCO_GL`` to :func:`offscreen_gl_backend`'s choice, if any (call it before
    MuJoCo is first imported); whether it was set."""
    if "mujoco" in sys.modules:
        return False  # too late to choose: MuJoCo keeps the backend it imported with
    backend = offscreen_gl_backend()
    if backend is not None:
        os.environ["MUJOCO_GL"] = backend
    return backend is not None
