"""The suite renders as the command line does: MuJoCo's offscreen backend chosen before any
test imports MuJoCo (``hexagait.glbackend``)."""

from hexagait.glbackend import choose_gl_backend

choose_gl_backend()
