"""A video of the learned gait: MuJoCo offscreen rendering, a tracking camera, leg states."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from hexagait.atomic import atomic_write
from hexagait.env import HexapodGaitEnv
from hexagait.gaits import cycle_actions, scripted_policy
from hexagait.learning.agent import greedy_policy
from hexagait.learning.rundir import RunDir
from hexagait.sim.playback import Playback
from hexagait.sim.render import FrameRenderer
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import parse_state, state_string
from hexagait.walk import Policy, walk_policy


class Recorder:
    """Video frames of a simulator's robot 0, captured after each transition at ``fps``
    of simulated time, a label on top.

    Frames are taken at the substeps where simulated time passes each frame's
    time, so that a video runs at real speed whatever a transition lasts.
    """

    def __init__(
        self,
        simulator: TransitionSimulator,
        fps: int = 25,
        size: tuple[int, int] = (480, 640),
        max_frames: int | None = None,
    ) -> None:
        if fps < 1:
            raise ValueError(f"fps must be at least 1, got {fps}")
        self.simulator = simulator
        self.fps = fps
        self.size = size
        self.max_frames = max_frames
        self.frames: list[np.ndarray] = []
        self._renderer = FrameRenderer(simulator.model, *size)
        self._start_s: float | None = None

    @property
    def full(self) -> bool:
        """Whether ``max_frames`` are taken."""
        return self.max_frames is not None and len(self.frames) >= self.max_frames

    def capture(self, label: str) -> None:
        """The frames of the last transition, each labelled with its time and ``label``."""
        trajectory = self.simulator.last_trajectory[0]
        if self._start_s is None:
            self._start_s = float(trajectory[0, 0]) - self.simulator.config.timestep_s
        for physics in trajectory:
            due_s = self._start_s + (len(self.frames) + 1) / self.fps
            if self.full or physics[0] < due_s - 1e-9:
                continue
            image = Image.fromarray(self._renderer.render(physics))
            canvas = ImageDraw.Draw(image)
            canvas.rectangle((0, 0, self.size[1], 22), fill=(0, 0, 0))
            canvas.text((8, 5), f"t = {physics[0]:5.1f} s   {label}", fill=(255, 255, 255))
            self.frames.append(np.asarray(image))

    def save(self, path: str | Path) -> int:
        """Write the frames (.mp4 or .gif, atomically); return how many."""
        self._renderer.close()
        _write_video(_video_path(path), self.frames, self.fps)
        return len(self.frames)


def _video_path(path: str | Path) -> Path:
    target = Path(path)
    if target.suffix.lower() not in (".mp4", ".gif"):
        raise ValueError(f"the video must end in .mp4 or .gif, got {target.name}")
    return target


def render_policy(
    env: HexapodGaitEnv,
    policy: Policy,
    path: str | Path,
    seconds: float = 12.0,
    fps: int = 25,
    size: tuple[int, int] = (480, 640),
    start_state: int = 0,
) -> int:
    """Walk ``policy`` from rest in ``start_state`` and write ``seconds`` of video (.mp4 or
    .gif); return the frames."""
    target = _video_path(path)
    if seconds <= 0 or fps < 1:
        raise ValueError("seconds must be positive and fps at least 1")
    recorder = Recorder(env.simulator, fps, size, max_frames=round(seconds * fps))
    transitions = math.ceil(seconds / env.config.transition_s)
    walk_policy(
        env,
        policy,
        transitions,
        start_state,
        on_step=lambda sensed, action: recorder.capture(
            f"from {state_string(sensed)} to {state_string(action)}"
        ),
    )
    return recorder.save(target)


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
    run_dir: str | Path,
    path: str | Path | None = None,
    seconds: float = 12.0,
    fps: int = 25,
    playback: Playback | None = None,
) -> tuple[int, Path]:
    """Render a run's greedy gait from s0 on its own robot (to ``RUN/walk.mp4`` unless ``path``
    says otherwise), or with ``playback`` its learned cycle at servo speed from standing
    (``RUN/playback.mp4``); return the frames and the file."""
    run = RunDir(run_dir)
    agent, config = run.load_agent()
    if playback is None:
        target = Path(path) if path is not None else run.video_path
        env = HexapodGaitEnv(config.reward, config.sim, config.scenario)
        policy, start = greedy_policy(agent, config.seed), 0
    else:
        target = Path(path) if path is not None else run.playback_video_path
        cycle = [parse_state(s) for s in run.load_evaluation()["learned"]["cycle"]]
        if not cycle:
            raise ValueError(f"{run_dir}: the learned policy settles into no cycle to play back")
        actions = cycle_actions(cycle)
        env = HexapodGaitEnv(
            config.reward,
            playback.config(config.scenario, config.sim),
            playback.scenario(config.scenario),
        )
        policy, start = scripted_policy(actions), actions[-1]
    try:
        return render_policy(env, policy, target, seconds, fps, start_state=start), target
    finally:
        env.close()
