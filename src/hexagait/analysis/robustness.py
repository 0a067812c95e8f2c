"""How a gait survives the differences between the model and a real robot.

Each gait walks from s0 for a number of transitions on many robots at once
(one vector env), each robot with physics drawn from the documented ranges
(``hexagait.scenario.PHYSICS_RANGES``), beside one robot with the scenario's
own physics, the nominal. A walk succeeds when the robot does not fall,
reaches ``SUCCESS_SPEED_RATIO`` of the nominal walk's speed, and ends within
``SUCCESS_DRIFT_DEG`` of the heading it started with.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypedDict

import numpy as np

from hexagait.atomic import atomic_write_text
from hexagait.env import HexapodGaitVectorEnv
from hexagait.facts import PHYSICS_RANGES, SUCCESS_DRIFT_DEG, SUCCESS_SPEED_RATIO
from hexagait.fields import check_count
from hexagait.gaits import GAITS, cycle_states, gait_from_s0
from hexagait.learning.agent import greedy_policy
from hexagait.learning.config import PRESETS
from hexagait.learning.rundir import RunDir
from hexagait.scenario import Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.playback import Playback
from hexagait.sim.sensing import wrap_deg, yaw_rad_from_quat

MAX_VARIATIONS = 10_000
"""The most physics variations one test draws (each walks every gait)."""
MAX_TRANSITIONS = 10_000
"""The longest walk of a variation, in transitions."""

Controller = Callable[[int, np.ndarray], np.ndarray]
"""Actions (N,) of a step, from the step's index and the sensed states (N,)."""


@dataclass(frozen=True)
class GaitUnderTest:
    """A gait to test: its name, its robot, and how it picks actions."""

    name: str
    scenario: Scenario
    controller: Callable[[], Controller]
    """Makes a fresh controller (a learned policy remembers its tie-breaks)."""
    sim: SimConfig = field(default_factory=SimConfig)
    start_state: int = 0
    """The state it starts in at rest (s0: on its belly)."""


def scripted_gait(
    name: str = "tripod", scenario: Scenario | None = None, footholds: str = "fixed"
) -> GaitUnderTest:
    """A scripted gait from s0, open loop (``gaits.gait_from_s0``), on every robot; its
    landing feet on the paper's footholds, or placed off sensed holes (``footholds``:
    ``SimConfig.footholds``), its leg order kept."""
    if name not in GAITS:
        raise ValueError(f"unknown gait {name!r}; one of {', '.join(GAITS)}")
    sim = SimConfig(footholds=footholds)

    def make() -> Controller:
        script = gait_from_s0(name)

        def act(step: int, sensed: np.ndarray) -> np.ndarray:
            return np.full(len(sensed), script(int(sensed[0])), dtype=np.int64)

        return act

    label = f"scripted {name}" + ("" if footholds == "fixed" else f", footholds {footholds}")
    return GaitUnderTest(label, scenario or Scenario(), make, sim)


def played_gait(name: str = "tripod", playback: Playback | None = None) -> GaitUnderTest:
    """A scripted gait's cycle played back at servo speed (``hexagait.sim.playback``): open
    loop, from rest standing in its last state, on the healthy robot."""
    if name not in GAITS:
        raise ValueError(f"unknown gait {name!r}; one of {', '.join(GAITS)}")
    playback = playback or Playback()
    cycle = cycle_states(GAITS[name])

    def make() -> Controller:
        def act(step: int, sensed: np.ndarray) -> np.ndarray:
            return np.full(len(sensed), cycle[step % len(cycle)], dtype=np.int64)

        return act

    return GaitUnderTest(
        f"scripted {name} at servo speed ({playback.servo_margin:g} of no-load)",
        playback.scenario(Scenario()),
        make,
        playback.config(Scenario()),
        start_state=cycle[-1],
    )


def closed_loop(make_policy: Callable[[], Callable[[int], int]]) -> Callable[[], Controller]:
    """A controller maker for a leg-state policy: each robot's action from its own sensed
    state (``make_policy`` gives a fresh policy a walk: it may remember its tie-breaks)."""

    def make() -> Controller:
        policy = make_policy()

        def act(step: int, sensed: np.ndarray) -> np.ndarray:
            return np.array([policy(int(s)) for s in sensed], dtype=np.int64)

        return act

    return make


def gait_of_run(run_dir: str | Path, name: str | None = None) -> GaitUnderTest:
    """A run's greedy policy, closed loop on each robot's state as it knows it (sensed, or
    the target last commanded: the run's ``SimConfig.state``)."""
    agent, config = RunDir(run_dir).load_agent()
    own_space = PRESETS.get(config.preset, {}).get("space", "reduced")
    changed = list(config.scenario.fault_strings)  # the robot first: it matters most
    changed += [f"{config.space} space"] if config.space != own_space else []
    changed += [f"{Path(config.reward).stem} reward"] if config.reward != "fuzzy" else []
    changed += ["domain-randomised"] if config.curriculum.randomize_physics else []
    changed += ["Kalman"] if config.learning.kalman else []
    changed += (
        [f"{config.curriculum.terrain_curriculum} curriculum"]
        if config.curriculum.terrain_curriculum
        else []
    )
    changed += [f"{config.planner_used} planner"] if config.planner_used != "none" else []
    name = name or f"{', '.join([f'{config.preset} preset', *changed])} ({run_dir})"
    make = closed_loop(lambda: greedy_policy(agent, config.seed))
    return GaitUnderTest(name, config.scenario, make, config.sim)


def draw_variations(count: int, seed: int) -> list[Physics]:
    """``count`` physics variations drawn uniformly from the documented ranges."""
    check_count("variations", count, MAX_VARIATIONS, "50 times the default's 200: hours of walking")
    rng = np.random.Generator(np.random.PCG64(seed))
    return [Physics.draw(rng) for _ in range(count)]


def walk_variations(
    gait: GaitUnderTest, variations: list[Physics], transitions: int, seed: int = 0
) -> dict[str, np.ndarray]:
    """Walk ``gait`` on the nominal robot (index 0) and one robot a variation.

    Returns per-robot arrays: speed along +x (m/s), heading drift (deg),
    whether it fell, and its transitions walked before a fall.
    """
    check_count("transitions", transitions, MAX_TRANSITIONS, "minutes of walking a variation")
    own = gait.scenario.physics  # the variations keep its ground sensing
    physics = [own, *(v.sensing_as(own) for v in variations)]
    env = HexapodGaitVectorEnv(len(physics), "forward", gait.sim, gait.scenario)
    sensed, _ = env.reset(seed=seed, options={"physics": physics})
    yaw0 = yaw_rad_from_quat(env.simulator.physics[:, 4:8])
    act = gait.controller()
    fallen = np.zeros(len(physics), dtype=bool)
    x = np.zeros(len(physics))
    yaw = yaw0.copy()
    for step in range(transitions):
        sensed, _, terminated, _, info = env.step(act(step, sensed))
        alive = ~fallen
        x[alive], yaw[alive] = info["x"][alive], np.radians(info["yaw_deg"][alive])
        fallen |= terminated
    env.close()
    transition_s = gait.sim.transition_s
    return {
        "speed_m_s": x / (transitions * transition_s),
        "heading_drift_deg": wrap_deg(np.degrees(yaw - yaw0)),
        "fallen": fallen,
    }


def succeeded(walked: dict[str, np.ndarray]) -> np.ndarray:
    """Which of ``walk_variations``' robots after the nominal one succeed: no fall,
    ``SUCCESS_SPEED_RATIO`` of the nominal walk's speed, within ``SUCCESS_DRIFT_DEG``."""
    speed = walked["speed_m_s"][1:]
    fast = speed >= SUCCESS_SPEED_RATIO * walked["speed_m_s"][0]
    straight = np.abs(walked["heading_drift_deg"][1:]) <= SUCCESS_DRIFT_DEG
    return ~walked["fallen"][1:] & fast & straight


def expected_speed_m_s(gait: GaitUnderTest, variations: list[Physics], transitions: int) -> float:
    """Mean speed along +x of ``gait`` walked under each of ``variations`` (the nominal
    robot left out; a fall counts as nowhere): what a robot whose physics is one of
    them, not known which, can expect."""
    walked = walk_variations(gait, variations, transitions)
    return float(np.mean(np.where(walked["fallen"], 0.0, walked["speed_m_s"])[1:]))


class GaitRobustness(TypedDict):
    """One gait over the variations: its nominal walk, its rates, and each variation's walk."""

    gait: str
    nominal_speed_m_s: float
    nominal_heading_drift_deg: float
    nominal_fallen: bool
    success_rate: float
    fall_rate: float
    slow_rate: float
    """Under ``SUCCESS_SPEED_RATIO`` of the nominal walk's speed."""
    drift_rate: float
    """Beyond ``SUCCESS_DRIFT_DEG`` of heading."""
    median_speed_ratio: float | None
    success: list[bool]
    speed_m_s: list[float]
    heading_drift_deg: list[float]
    fallen: list[bool]


class Robustness(TypedDict):
    """``robustness.json``: the draws, what success is, and a record a gait."""

    variations: int
    seed: int
    transitions: int
    success: dict[str, float | bool]
    ranges: dict[str, dict[str, float | str]]
    """Each factor's documented range (``PHYSICS_RANGES``): low, high, source."""
    factors: dict[str, list[float]]
    """Each factor's value in each variation."""
    gaits: list[GaitRobustness]


def robustness(
    gaits: list[GaitUnderTest], count: int = 200, seed: int = 0, transitions: int = 120
) -> Robustness:
    """Success of every gait over the same ``count`` variations; the JSON a figure reads."""
    variations = draw_variations(count, seed)
    factors = {name: [getattr(p, name) for p in variations] for name in PHYSICS_RANGES}
    results: list[GaitRobustness] = []
    for gait in gaits:
        walked = walk_variations(gait, variations, transitions, seed)
        nominal = float(walked["speed_m_s"][0])
        speed = walked["speed_m_s"][1:]
        drift = walked["heading_drift_deg"][1:]
        fell = walked["fallen"][1:]
        fast = speed >= SUCCESS_SPEED_RATIO * nominal
        straight = np.abs(drift) <= SUCCESS_DRIFT_DEG
        success = succeeded(walked)
        results.append(
            {
                "gait": gait.name,
                "nominal_speed_m_s": nominal,
                "nominal_heading_drift_deg": float(walked["heading_drift_deg"][0]),
                "nominal_fallen": bool(walked["fallen"][0]),
                "success_rate": float(success.mean()),
                "fall_rate": float(fell.mean()),
                "slow_rate": float((~fast).mean()),
                "drift_rate": float((~straight).mean()),
                "median_speed_ratio": float(np.median(speed) / nominal) if nominal else None,
                "success": success.tolist(),
                "speed_m_s": speed.tolist(),
                "heading_drift_deg": drift.tolist(),
                "fallen": fell.tolist(),
            }
        )
    return {
        "variations": count,
        "seed": seed,
        "transitions": transitions,
        "success": {
            "speed_ratio": SUCCESS_SPEED_RATIO,
            "heading_drift_deg": SUCCESS_DRIFT_DEG,
            "no_fall": True,
        },
        "ranges": {
            name: {"low": r.low, "high": r.high, "source": r.source}
            for name, r in PHYSICS_RANGES.items()
        },
        "factors": factors,
        "gaits": results,
    }


def breaking_factor(result: Robustness, gait: GaitRobustness) -> tuple[str, float]:
    """The factor whose worst fifth of its range loses the most successes, and that rate."""
    success = np.array(gait["success"], dtype=bool)
    worst: tuple[str, float] = ("", 1.0)
    for name, values in result["factors"].items():
        values = np.asarray(values)
        low, high = result["ranges"][name]["low"], result["ranges"][name]["high"]
        edges = np.linspace(low, high, 6)
        for lo, hi in itertools.pairwise(edges):
            inside = (values >= lo) & (values <= hi)
            if inside.any() and success[inside].mean() < worst[1]:
                worst = (f"{name} in {lo:.3g}..{hi:.3g}", float(success[inside].mean()))
    return worst


def save_robustness(result: Robustness, path: str | Path) -> Path:
    """Write the result as JSON (atomically)."""
    target = Path(path)
    atomic_write_text(target, json.dumps(result, indent=1) + "\n")
    return target
