"""What the scripted tripod meets on a terrain curriculum's tiles, kind by kind and level by level.

One robot walks the scripted tripod from s0 for one episode (40 transitions,
the default preset's horizon) on each of the first ``--tiles`` tiles of every
kind at the two lowest levels, as a curriculum run of seed 0 draws them.
Prints the mean fuzzy reward a transition and the distance walked, against
the pace that moves a robot up a level (``TerrainCurriculum.next_level``).
A table shared by every robot averages these: where the tripod's reward is
negative on some kinds, its pairs are worth less than on flat ground.

    python bench/curriculum_tiles.py [--tiles 4]
"""

from __future__ import annotations

import argparse

import numpy as np

from hexagait.env import HexapodGaitEnv
from hexagait.facts import SUCCESS_DISTANCE_M, SUCCESS_TRANSITIONS
from hexagait.gaits import gait_from_s0
from hexagait.scenario import Scenario
from hexagait.terrain import DRAWN_KINDS, TerrainCurriculum

EPISODE = 40


def main(tiles: int) -> None:
    curriculum = TerrainCurriculum.parse("all")
    pace_m = SUCCESS_DISTANCE_M / SUCCESS_TRANSITIONS * EPISODE
    print(f"a robot moves up after {pace_m:.2f} m in {EPISODE} transitions")
    for robot, kind in enumerate(DRAWN_KINDS):
        for level in (0, 1):
            rewards, walked = [], []
            for draw in range(tiles):
                ground = curriculum.tile(robot, level, draw, run_seed=0)
                env = HexapodGaitEnv("fuzzy", scenario=Scenario().with_terrain(ground))
                sensed, _ = env.reset()
                script = gait_from_s0("tripod")
                for _ in range(EPISODE):
                    sensed, reward, *_, info = env.step(script(int(sensed)))
                    rewards.append(reward)
                walked.append(info["x"])
                env.close()
            print(
                f"{kind} level {curriculum.levels[level]:g}: tripod's mean reward "
                f"{np.mean(rewards):+.3f} a transition, {np.mean(walked):.2f} m an episode"
            )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tiles", type=int, default=4)
    main(parser.parse_args().tiles)
