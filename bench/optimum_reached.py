"""How close learned gaits come to the search's optimum of their space, by reward and by speed.

Issue 17's yardstick: in a space and under a reward, the learned greedy gait
should reach 0.9 or more of the search's most rewarded cycle, by the reward
it meets and by its speed. Each run's greedy policy walks 120 transitions
from s0, as ``hexagait evaluate`` walks it; each optimum cycle of a
``hexagait optimum --out FILE`` result walks the same number from rest in its
first state. Both are judged over the walk's second half (the stand-up and
the way onto the cycle left out): the mean reward the run's own reward gave,
and the speed. The optimum file must be the search of the runs' space and
reward (checked).

    hexagait optimum --space full --out opt-full.json
    python bench/optimum_reached.py --optimum opt-full.json RUN...
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from hexagait.env import HexapodGaitEnv
from hexagait.learning.agent import greedy_policy
from hexagait.learning.rundir import RunDir
from hexagait.states import parse_state, state_string
from hexagait.walk import Walk, gait_cycle, walk_policy

TRANSITIONS = 120


def steady(walk: Walk) -> tuple[float, float]:
    """Mean reward and speed (m/s) over the walk's second half."""
    half = walk.transitions // 2
    return float(walk.reward[half:].mean()), walk.speed_m_s(skip=half)


def optimum_walks(path: Path, reward: str) -> dict[str, tuple[str, float, float]]:
    """Each weight's cycle of a search result: its text, steady reward and speed."""
    found = json.loads(path.read_text())
    if found["reward"] != reward:
        raise SystemExit(
            f"{path} searched the {found['reward']!r} reward, the runs learn {reward!r}"
        )
    walks = {}
    for weight in ("reward", "forward"):
        best = found["best_by"][weight]
        cycle = [parse_state(s) for s in best["cycle"]]
        actions = dict(zip(cycle, (parse_state(s) for s in best["actions"]), strict=True))
        env = HexapodGaitEnv(reward)
        try:
            walk = walk_policy(env, actions.__getitem__, TRANSITIONS, cycle[0])
        finally:
            env.close()
        walks[weight] = (">".join(best["cycle"]), *steady(walk))
    return walks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--optimum", type=Path, required=True, help="hexagait optimum's JSON")
    parser.add_argument("runs", nargs="+", type=Path)
    args = parser.parse_args()
    rows, reward, space = [], None, None
    for run in args.runs:
        agent, config = RunDir(run).load_agent()
        if reward is not None and (config.reward, config.space) != (reward, space):
            raise SystemExit(f"{run} learns another space or reward than {args.runs[0]}")
        reward, space = config.reward, config.space
        env = HexapodGaitEnv(config.reward, config.sim, config.scenario)
        try:
            walk = walk_policy(env, greedy_policy(agent, config.seed), TRANSITIONS)
        finally:
            env.close()
        cycle = ">".join(state_string(s) for s in gait_cycle(walk.sensed, TRANSITIONS // 2))
        rows.append((run.name, config.seed, agent.iteration, cycle, *steady(walk)))
    assert reward is not None
    optimum = optimum_walks(args.optimum, reward)
    _, best_reward, best_speed = optimum["reward"]
    print(f"space {space}, reward {reward}; walks of {TRANSITIONS} transitions, second half")
    for weight, (text, value, speed) in optimum.items():
        print(f"optimum by {weight}: {text}: reward {value:+.4f}, {speed:.4f} m/s")
    print("| run | seed | iterations | cycle | reward | / optimum | m/s | / optimum |")
    print("|---|---|---|---|---|---|---|---|")
    for name, seed, iterations, cycle, value, speed in rows:
        print(
            f"| {name} | {seed} | {iterations:,} | {cycle} | {value:+.4f} | "
            f"{value / best_reward:.3f} | {speed:.4f} | {speed / best_speed:.3f} |"
        )


if __name__ == "__main__":
    main()
