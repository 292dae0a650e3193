"""Off-screen rendering: which OpenGL backend MuJoCo uses, and a renderer that says why it fails.

MuJoCo picks its backend from ``MUJOCO_GL`` (``egl``, ``osmesa`` or ``glfw``) when ``mujoco`` is
first imported; set it before importing cara.envs. On the development machine ``egl`` works
and ``osmesa`` / ``glfw`` do not (see docs/envs.md).
"""

from __future__ import annotations

import os

from cara.errors import ConfigError

__all__ = ["gl_backend", "make_renderer"]


def gl_backend() -> str:
    """The backend MuJoCo was asked for (``MUJOCO_GL``, lower case; ``''`` for its default)."""
    return os.environ.get("MUJOCO_GL", "").lower()


def make_renderer(model, width: int, height: int):
    """A ``mujoco.Renderer``; raises ConfigError naming the backend if no GL context opens."""
    import mujoco

    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:  # mujoco raises FatalError, AttributeError or RuntimeError here
        raise ConfigError(
            "cannot open an OpenGL context for rendering",
            key_path="MUJOCO_GL",
            found=f"{gl_backend() or '(unset)'}: {exc}",
            expected="MUJOCO_GL=egl (or osmesa) with that library installed",
        ) from exc
