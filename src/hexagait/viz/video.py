"""A video of the learned gait: MuJoCo offscreen rendering, a tracking camera, leg states."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from hexagait.atomic import atomic_write
from hexagait.env import HexapodGaitEnv
from hexagait.learning.agent import greedy_policy
from hexagait.learning.rundir import RunDir
from hexagait.sim.render import FrameRenderer
from hexagait.states import state_string
from hexagait.walk import Policy, walk_policy


def render_policy(
    env: HexapodGaitEnv,
    policy: Policy,
    path: str | Path,
    seconds: float = 12.0,
    fps: int = 25,
    size: tuple[int, int] = (480, 640),
) -> int:
    """Walk ``policy`` from s0 and write ``seconds`` of video (.mp4 or .gif); return the frames."""
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in (".mp4", ".gif"):
        raise ValueError(f"the video must end in .mp4 or .gif, got {target.name}")
    if seconds <= 0 or fps < 1:
        raise ValueError("seconds must be positive and fps at least 1")
    simulator = env.simulator
    renderer = FrameRenderer(simulator.model, *size)
    frames_wanted = round(seconds * fps)
    substeps = simulator.substeps_per_transition
    every = min(substeps, max(1, round(substeps / (simulator.config.transition_s * fps))))
    frames: list[np.ndarray] = []

    def draw(sensed: int, action: int) -> None:
        for k in range(every - 1, substeps, every):
            if len(frames) == frames_wanted:
                return
            physics = simulator.last_trajectory[0, k]
            image = Image.fromarray(renderer.render(physics))
            label = (
                f"t = {physics[0]:5.1f} s   from {state_string(sensed)} to {state_string(action)}"
            )
            canvas = ImageDraw.Draw(image)
            canvas.rectangle((0, 0, size[1], 22), fill=(0, 0, 0))
            canvas.text((8, 5), label, fill=(255, 255, 255))
            frames.append(np.asarray(image))

    per_transition = len(range(every - 1, substeps, every))
    walk_policy(env, policy, -(-frames_wanted // per_transition), on_step=draw)
    renderer.close()
    _write_video(target, frames, fps)
    return len(frames)


def _write_video(path: Path, frames: list[np.ndarray], fps: int) -> None:
    import imageio.v3 as iio

    if path.suffix.lower() == ".gif":
        data = iio.imwrite(
            "<bytes>", np.stack(frames), extension=".gif", duration=1000 / fps, loop=0
        )
    else:
        data = iio.imwrite("<bytes>", np.stack(frames), extension=".mp4", fps=fps, codec="libx264")
    atomic_write(path, lambda handle: handle.write(data))


def render_run(
    run_dir: str | Path, path: str | Path | None = None, seconds: float = 12.0, fps: int = 25
) -> tuple[int, Path]:
    """Render a run's greedy gait from s0 on its own robot (to ``RUN/walk.mp4`` unless ``path``
    says otherwise); return the frames and the file."""
    run = RunDir(run_dir)
    agent, config = run.load_agent()
    target = Path(path) if path is not None else run.video_path
    env = HexapodGaitEnv(config.reward, config.sim, config.scenario)
    try:
        return render_policy(env, greedy_policy(agent, config.seed), target, seconds, fps), target
    finally:
        env.close()
