"""What terrain and the landing reflex cost a transition.

64 robots walk the scripted tripod (every robot the same gait, as a
learner's batch would) for a few transitions in each setting, the settings
timed in alternation so that all see the same machine load: flat ground as
today (one rollout a transition), flat ground with the reflex (the
transition in chunks, IK solved as the feet find the floor), and rough,
stepped and gapped ground of the middle level with the reflex (heightfield
contacts). Prints each setting's median speed as a ratio of today's, and
each gait's walk ratio (the reflex against none) on flat and on the lowest
rough level, and how often the state sensed after an exploring transition
(random actions of the reduced space from s0, as a learner's first episodes
are) is the state commanded, with the reflex and without, on flat ground:
what the learner's experience is made of.

    python bench/terrain.py [--rounds 5] [--robots 64]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from hexagait.env import HexapodGaitVectorEnv
from hexagait.gaits import GAITS, cycle_states
from hexagait.learning.spaces import action_mask
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.simulator import TransitionSimulator

ROBOTS = 64
TRANSITIONS = 8
SETTINGS = {
    "flat, no reflex (today)": ("flat", "off"),
    "flat, reflex": ("flat", "on"),
    "rough 0.6, reflex": ("rough:0.6:1", "on"),
    "steps 0.6, reflex": ("steps:0.6:1", "on"),
    "gaps 0.6, reflex": ("gaps:0.6:1", "on"),
}


def tripod_speed_m_s(terrain: str, reflex: str, transitions: int = 60) -> float:
    """The scripted tripod's speed along +x from standing, one robot."""
    tripod = cycle_states(GAITS["tripod"])
    sim = TransitionSimulator(1, SimConfig(reflex=reflex), Scenario.build(terrain=terrain))
    sim.reset(np.array([0]), np.array([tripod[-1]]))
    for step in range(transitions):
        m = sim.step(np.array([tripod[step % len(tripod)]]))
    return float(m.x[0]) / (transitions * sim.config.transition_s)


def sensed_as_commanded(reflex: str, transitions: int = 120, robots: int = ROBOTS) -> float:
    """Share of exploring transitions on flat ground whose sensed state is the commanded one:
    64 robots, random reduced-space actions, episodes of 40 from s0."""
    mask = action_mask("reduced")
    env = HexapodGaitVectorEnv(robots, config=SimConfig(reflex=reflex), max_episode_steps=40)
    sensed, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    agree = []
    for _ in range(transitions):
        actions = np.array([rng.choice(np.flatnonzero(mask[s])) for s in sensed])
        sensed, _, _, _, info = env.step(actions)
        agree.append(info["sensed_state"] == actions)  # before any reset to s0
    env.close()
    return float(np.mean(agree))


def main(rounds: int, robots: int = ROBOTS) -> None:
    tripod = cycle_states(GAITS["tripod"])
    sims = {}
    for name, (terrain, reflex) in SETTINGS.items():
        sims[name] = TransitionSimulator(
            robots, SimConfig(reflex=reflex), Scenario.build(terrain=terrain)
        )
    times: dict[str, list[float]] = {name: [] for name in sims}
    for _ in range(rounds):
        for name, sim in sims.items():
            sim.reset(np.arange(robots), np.full(robots, tripod[-1]))
            began = time.perf_counter()
            for step in range(TRANSITIONS):
                sim.step(np.full(robots, tripod[step % len(tripod)]))
            times[name].append(time.perf_counter() - began)
    today = statistics.median(times["flat, no reflex (today)"])
    for name, measured in times.items():
        rate = robots * TRANSITIONS / statistics.median(measured)
        print(
            f"{name}: {today / statistics.median(measured):.3f} of today's speed "
            f"({rate:,.0f} transitions/s here)"
        )
    for terrain in ("flat", "rough:0.2:0"):
        ratio = tripod_speed_m_s(terrain, "on") / tripod_speed_m_s(terrain, "off")
        print(f"tripod on {terrain}: walks {ratio:.3f} as fast with the reflex as without")
    for reflex in ("off", "on"):
        agree = sensed_as_commanded(reflex, robots=robots)
        print(f"exploring, reflex {reflex}: sensed as commanded {agree:.3f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--robots", type=int, default=ROBOTS, help="timed and exploring")
    args = parser.parse_args()
    main(args.rounds, args.robots)
