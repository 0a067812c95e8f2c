"""Evaluate a trained run on the dynamic model: the learned gait against the scripted tripod.

Both walk from s0; with broken legs the learned policy walks on them and the
reference stays the healthy robot's tripod (a broken robot's tripod hardly
walks at all). Then the learned cycle and the tripod are played back at servo
speed (``hexagait.sim.playback``), open loop from rest in the cycle's first
state, as an exported gait runs on a robot. The result is the run's
``evaluation.json``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hexagait.analysis.gait import analyse_cycle, foot_slip, stride
from hexagait.env import HexapodGaitEnv
from hexagait.gaits import GAITS, cycle_actions, cycle_states, scripted_policy, tripod_from_s0
from hexagait.learning.agent import QAgent, greedy_policy
from hexagait.learning.config import TrainConfig
from hexagait.learning.records import Evaluation, PlaybackEvaluation
from hexagait.learning.rundir import RunDir
from hexagait.provenance import software_versions
from hexagait.scenario import Scenario
from hexagait.sim.playback import Playback
from hexagait.states import stability_margins, state_string
from hexagait.walk import (
    Walk,
    stride_efficiency,
    summarize,
    walk_policy,
)

MIN_TRANSITIONS = 8


def _trajectory(walk: Walk) -> dict[str, list]:
    return {
        "x": walk.x.tolist(),
        "y": walk.y.tolist(),
        "yaw_deg": walk.yaw_deg.tolist(),
        "tilt_deg": walk.tilt_deg.tolist(),
        "sensed": [state_string(s) for s in walk.sensed],
        "feet": [state_string(s) for s in (walk.sensed if walk.feet is None else walk.feet)],
        "commanded": [state_string(s) for s in walk.commanded],
        "foot_slip_m": walk.foot_slip_m.tolist(),
    }


def describe_walk(walk: Walk, body_length_m: float) -> dict[str, object]:
    """The walk's summary, its cycle's gait analysis and stride, and its trajectory."""
    summary = summarize(walk)
    out = summary.as_dict()
    if summary.cycle:
        cycle = summary.cycle
        # Speed over the cycle itself: the last whole cycles of the walk.
        whole = (walk.transitions // 2 // len(cycle)) * len(cycle)
        start = walk.transitions - whole
        cycle_speed = walk.speed_m_s(skip=start) if whole else summary.speed_m_s
        length_m, period_s = stride(cycle, cycle_speed, walk.transition_s)
        slip = foot_slip(walk.foot_slip_m[start:] if whole else walk.foot_slip_m, len(cycle))
        gait = analyse_cycle(cycle).as_dict()
        if slip["sliding"]:
            gait["gait_class"] += ", sliding"
        out.update(
            {
                "gait": gait,
                "foot_slip": slip,
                "cycle_speed_m_s": cycle_speed,
                "stride_length_m": length_m,
                "stride_period_s": period_s,
                "body_lengths_per_cycle": None if length_m is None else length_m / body_length_m,
            }
        )
    out["trajectory"] = _trajectory(walk)
    return out


def play_cycle(
    actions: list[int],
    config: TrainConfig,
    playback: Playback,
    transitions: int,
    scenario: Scenario | None = None,
) -> dict[str, object]:
    """A cycle of commanded states (ending where it starts) played open loop at servo
    speed from rest in its last state, on the run's robot or ``scenario``'s."""
    scenario = scenario or config.scenario
    env = HexapodGaitEnv(
        config.reward, playback.config(scenario, config.sim), playback.scenario(scenario)
    )
    walk = walk_policy(env, scripted_policy(actions), transitions, start_state=actions[-1])
    env.close()
    entry = describe_walk(walk, scenario.geometry.body_length_m)
    entry["stride_efficiency"] = stride_efficiency(walk, actions, float(entry["distance_m"]))
    return entry


def evaluate_playback(
    cycle: tuple[int, ...], config: TrainConfig, playback: Playback, transitions: int
) -> PlaybackEvaluation:
    """The learned cycle and the healthy robot's tripod played back at servo speed."""
    timed = playback.config(config.scenario, config.sim)
    learned = play_cycle(cycle_actions(cycle), config, playback, transitions)
    tripod = play_cycle(
        cycle_states(GAITS["tripod"]), config, playback, transitions, config.scenario.healthy()
    )
    geometry = config.scenario.geometry
    return {
        "servo_margin": playback.servo_margin,
        "joint_speed_deg_s": float(np.degrees(playback.servo_speed_rad_s(geometry))),
        "lift_m": playback.lift_m,
        "transition_s": timed.transition_s,
        "learned": learned,
        "tripod": tripod,
        "speed_ratio": learned["speed_m_s"] / tripod["speed_m_s"],
    }


def evaluate_agent(
    agent: QAgent,
    config: TrainConfig,
    transitions: int = 120,
    starts: int = 0,
    playback: Playback | None = None,
) -> Evaluation:
    """Greedy policy from s0 (and from ``starts`` random stable states) and the scripted
    tripod; the learned cycle and the tripod played back (``playback``, by default
    :class:`Playback`'s defaults)."""
    if transitions < MIN_TRANSITIONS:
        raise ValueError(f"transitions must be at least {MIN_TRANSITIONS}, got {transitions}")
    if starts < 0:
        raise ValueError(f"starts must be non-negative, got {starts}")
    env = HexapodGaitEnv(config.reward, config.sim, config.scenario)
    healthy = HexapodGaitEnv(config.reward, config.sim, config.scenario.healthy())
    body_length = config.scenario.geometry.body_length_m
    greedy = walk_policy(env, greedy_policy(agent, config.seed), transitions)
    learned = describe_walk(greedy, body_length)
    tripod = describe_walk(walk_policy(healthy, tripod_from_s0(), transitions), body_length)
    rng = np.random.default_rng(config.seed)
    stable = np.flatnonzero(stability_margins() > 0.01)
    others = []
    for start in rng.choice(stable, size=starts, replace=False) if starts else []:
        walk = walk_policy(env, greedy_policy(agent, config.seed), transitions, int(start))
        entry = describe_walk(walk, body_length)
        entry.pop("trajectory")
        others.append({"start": state_string(int(start)), **entry})
    env.close()
    healthy.close()
    return {
        "faults": list(config.scenario.fault_strings),
        "terrain": str(config.scenario.terrain),
        "iterations": agent.iteration,
        "transition_s": config.sim.transition_s,
        "learned": learned,
        "tripod": tripod,
        "speed_ratio": learned["speed_m_s"] / tripod["speed_m_s"],
        "from_random_stable_states": others,
        "learned_cycle_text": ">".join(learned["cycle"]),
        "playback": (
            evaluate_playback(cycle, config, playback or Playback(), transitions)
            if (cycle := summarize(greedy).cycle)
            else None
        ),
    }


def evaluate_run(
    run_dir: str | Path,
    transitions: int = 120,
    starts: int = 0,
    playback: Playback | None = None,
) -> Evaluation:
    """Evaluate a run's trained agent; writes its ``evaluation.json`` and returns it.

    It records the software it walked under, and how that differs from the
    software the run was trained under (``version_differences``: empty where
    the walks are expected bit for bit as training saw them).
    """
    run = RunDir(run_dir)
    agent, config = run.load_agent()
    versions = software_versions()
    evaluation = {
        "run": str(run_dir),
        **evaluate_agent(agent, config, transitions, starts, playback),
        "versions": versions,
        "version_differences": run.version_differences(versions),
    }
    with run.lock():
        run.save_evaluation(evaluation)
    return evaluation
