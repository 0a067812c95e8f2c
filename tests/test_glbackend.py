import os
import subprocess
import sys

from hexagait import glbackend


def test_importing_hexagait_chooses_no_gl_backend():
    environment = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MUJOCO_GL")}
    code = "import os, hexagait, hexagait.env; print(os.environ.get('MUJOCO_GL'))"
    shown = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=environment, check=True
    )
    assert shown.stdout.strip() == "None"


def test_offscreen_rendering_takes_egl_only_where_nothing_else_is_chosen(monkeypatch):
    monkeypatch.setattr(glbackend.sys, "platform", "linux")
    monkeypatch.setattr(glbackend.ctypes.util, "find_library", lambda name: f"lib{name}.so.1")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    assert glbackend.offscreen_gl_backend() == "egl"
    monkeypatch.setenv("DISPLAY", ":0")
    assert glbackend.offscreen_gl_backend() is None  # GLFW on the display
    monkeypatch.delenv("DISPLAY")
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    assert glbackend.offscreen_gl_backend() is None  # the user's choice
    monkeypatch.delenv("MUJOCO_GL")
    monkeypatch.setattr(glbackend.ctypes.util, "find_library", lambda name: None)
    assert glbackend.offscreen_gl_backend() is None  # no EGL to render with


def test_a_backend_is_not_chosen_once_mujoco_is_imported(monkeypatch):
    import mujoco  # noqa: F401

    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.setattr(glbackend, "offscreen_gl_backend", lambda: "egl")
    assert glbackend.choose_gl_backend() is False and "MUJOCO_GL" not in os.environ
