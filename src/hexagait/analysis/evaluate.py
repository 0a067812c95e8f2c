"""Evaluate a trained run on the dynamic model: ``RUN/evaluation.json``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hexagait.analysis.compare import healthy_twin, summarize, tripod_from_s0
from hexagait.analysis.gait import analyse_cycle, stride
from hexagait.analysis.rollout import PolicyRun, run_policy
from hexagait.atomic import atomic_write_text
from hexagait.learning.agent import QAgent
from hexagait.learning.checkpoint import load_checkpoint
from hexagait.learning.config import TrainConfig
from hexagait.learning.trainer import AGENT_FILE, CONFIG_FILE, greedy_policy, make_agent
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import stability_margins, state_string

EVALUATION_FILE = "evaluation.json"


def load_agent(run_dir: str | Path) -> tuple[QAgent, TrainConfig]:
    """The trained agent of a run and its configuration."""
    run = Path(run_dir)
    if not (run / CONFIG_FILE).is_file():
        raise ValueError(f"{run} is not a training run (no {CONFIG_FILE})")
    config = TrainConfig.load(run / CONFIG_FILE)
    agent = make_agent(config)
    agent.restore(load_checkpoint(run / AGENT_FILE, robots=config.robots))
    return agent, config


def _trajectory(run: PolicyRun) -> dict[str, list]:
    return {
        "x": run.x.tolist(),
        "y": run.y.tolist(),
        "yaw_deg": run.yaw_deg.tolist(),
        "tilt_deg": run.tilt_deg.tolist(),
        "sensed": [state_string(s) for s in run.sensed],
        "commanded": [state_string(s) for s in run.commanded],
    }


def describe_walk(run: PolicyRun, body_length_m: float) -> dict[str, object]:
    """Distances, speeds, drifts, tilt, falls, the cycle and its gait analysis."""
    summary = summarize(run)
    out: dict[str, object] = {
        "transitions": run.transitions,
        "distance_m": summary.distance_m,
        "speed_m_s": summary.speed_m_s,
        "heading_drift_deg": summary.heading_drift_deg,
        "sideways_drift_m": summary.sideways_drift_m,
        "mean_tilt_deg": float(run.tilt_deg.mean()),
        "max_tilt_deg": summary.max_tilt_deg,
        "falls": summary.falls,
        "body_contacts_after_standing": summary.body_contacts_after_standing,
        "cycle": [state_string(s) for s in summary.cycle],
    }
    if summary.cycle:
        cycle = summary.cycle
        gait = analyse_cycle(cycle)
        # Speed over the cycle itself: the last whole cycles of the walk.
        whole = (run.transitions // 2 // len(cycle)) * len(cycle)
        start = run.transitions - whole
        cycle_speed = run.speed_m_s(skip=start) if whole else summary.speed_m_s
        length_m, period_s = stride(cycle, cycle_speed, run.transition_s)
        out.update(
            {
                "gait": gait.as_dict(),
                "cycle_speed_m_s": cycle_speed,
                "stride_length_m": length_m,
                "stride_period_s": period_s,
                "body_lengths_per_cycle": None if length_m is None else length_m / body_length_m,
            }
        )
    out["trajectory"] = _trajectory(run)
    return out


def evaluate_run(run_dir: str | Path, transitions: int = 120, starts: int = 0) -> dict[str, object]:
    """Greedy policy from s0 (and from ``starts`` random stable states) and the scripted tripod.

    Writes ``RUN/evaluation.json`` atomically and returns its content.
    """
    if transitions < 8:
        raise ValueError(f"--transitions must be at least 8, got {transitions}")
    if starts < 0:
        raise ValueError(f"--starts must be non-negative, got {starts}")
    agent, config = load_agent(run_dir)
    simulator = TransitionSimulator(1, config.sim, faults=list(config.faults))
    body_length = simulator.geometry.body_length_m
    learned = describe_walk(
        run_policy(simulator, greedy_policy(agent, config.seed), transitions), body_length
    )
    # The reference is the healthy robot's tripod, whatever legs this run had broken.
    tripod = describe_walk(
        run_policy(healthy_twin(simulator), tripod_from_s0(), transitions), body_length
    )
    rng = np.random.default_rng(config.seed)
    stable = np.flatnonzero(stability_margins() > 0.01)
    others = []
    for start in rng.choice(stable, size=starts, replace=False) if starts else []:
        walk = run_policy(simulator, greedy_policy(agent, config.seed), transitions, int(start))
        entry = describe_walk(walk, body_length)
        entry.pop("trajectory")
        others.append({"start": state_string(int(start)), **entry})
    evaluation = {
        "run": str(run_dir),
        "faults": list(config.faults),
        "iterations": agent.iteration,
        "transition_s": config.sim.transition_s,
        "learned": learned,
        "tripod": tripod,
        "speed_ratio": learned["speed_m_s"] / tripod["speed_m_s"],
        "from_random_stable_states": others,
        "learned_cycle_text": ">".join(learned["cycle"]),
    }
    atomic_write_text(Path(run_dir) / EVALUATION_FILE, json.dumps(evaluation, indent=2) + "\n")
    return evaluation
