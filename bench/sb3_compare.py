"""hexagait's Q-learner against Stable-Baselines3's DQN and PPO: transitions and time to a tripod.

Each learner trains on 64 robots in one batched simulator from s0, with the
same fuzzy reward and a reset to s0 every 40 transitions (the default
preset's horizon). Every ``--eval-every`` transitions the learner's greedy
(deterministic) policy walks 24 transitions from s0 on the dynamic model, and
its speed over the second half is compared with the scripted tripod's,
measured the same way: the first evaluation at 0.95 or more of the tripod is
"a tripod-quality gait". SB3 learns in the paper's full 729 x 729 space (it
has no action masks); hexagait's default preset in its reduced space, and
the paper preset in the full space, for comparison.

    python bench/sb3_compare.py [--budget 200000] [--seed 0]
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from hexagait.env import HexapodGaitEnv
from hexagait.gaits import tripod_from_s0
from hexagait.learning.config import preset_config
from hexagait.learning.rundir import RunDir
from hexagait.learning.trainer import Trainer
from hexagait.walk import walk_policy

ROBOTS, HORIZON, WALK, TARGET = 64, 40, 24, 0.95


def greedy_speed(env: HexapodGaitEnv, policy) -> float:
    """Speed over the second half of a 24-transition walk from s0 (the trainer's measure)."""
    return walk_policy(env, policy, WALK).speed_m_s(skip=WALK // 2)


def q_learner(preset: str, budget: int, seed: int, tripod: float) -> tuple[str, float, float]:
    config = preset_config(
        preset,
        robots=ROBOTS,
        iterations=budget,
        seed=seed,
        horizon=HORIZON,
        stop_on_convergence=False,
        eval_every=2048,
        checkpoint_every=budget * 2048,
    )
    with tempfile.TemporaryDirectory() as tmp:
        started = time.perf_counter()
        Trainer.create(config, tmp).run()
        wall_s = time.perf_counter() - started
        metrics = RunDir(tmp).read_metrics(("iteration", "greedy_speed_m_s", "wall_s"))
    reached = np.flatnonzero(metrics["greedy_speed_m_s"] >= TARGET * tripod)
    best = float(metrics["greedy_speed_m_s"].max() / tripod)
    if len(reached):
        i = reached[0]
        return f"{int(metrics['iteration'][i]):,}", float(metrics["wall_s"][i]), best
    return f"not within {budget:,}", wall_s, best


def sb3_learner(name: str, budget: int, seed: int, tripod: float, every: int):
    import stable_baselines3 as sb3
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import Logger

    from hexagait.sb3 import HexapodSB3VecEnv

    env = HexapodSB3VecEnv(num_envs=ROBOTS, max_episode_steps=HORIZON)
    evaluator = HexapodGaitEnv()
    if name == "DQN":
        model = sb3.DQN(
            "MlpPolicy",
            env,
            learning_rate=5e-4,
            buffer_size=200_000,
            learning_starts=2048,
            batch_size=256,
            gamma=0.9,
            train_freq=1,
            gradient_steps=8,
            target_update_interval=2048,
            exploration_fraction=0.3,
            exploration_final_eps=0.02,
            policy_kwargs={"net_arch": [256, 256]},
            seed=seed,
        )
    else:
        model = sb3.PPO(
            "MlpPolicy",
            env,
            n_steps=64,
            batch_size=1024,
            n_epochs=4,
            gamma=0.9,
            ent_coef=0.01,
            learning_rate=3e-4,
            seed=seed,
        )

    model.set_logger(Logger(folder=None, output_formats=[]))  # no empty SB3-<date> folder in /tmp

    class Evaluate(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.next, self.reached, self.best = every, None, 0.0
            self.started = time.perf_counter()

        def _on_step(self) -> bool:
            if self.num_timesteps < self.next:
                return True
            self.next += every
            speed = greedy_speed(evaluator, lambda s: int(model.predict(s, deterministic=True)[0]))
            self.best = max(self.best, speed / tripod)
            if speed >= TARGET * tripod:
                self.reached = (self.num_timesteps, time.perf_counter() - self.started)
                return False
            return True

    callback = Evaluate()
    started = time.perf_counter()
    model.learn(total_timesteps=budget, callback=callback)
    if callback.reached:
        return f"{callback.reached[0]:,}", callback.reached[1], callback.best
    return f"not within {budget:,}", time.perf_counter() - started, callback.best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=200_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-every", type=int, default=8192)
    args = parser.parse_args()
    tripod = greedy_speed(HexapodGaitEnv(), tripod_from_s0())
    print(f"scripted tripod, same measure: {tripod:.4f} m/s; target {TARGET} of it")
    print("| learner | space | transitions to a tripod-quality gait | wall s | best / tripod |")
    print("|---|---|---|---|---|")
    rows = [
        (
            "hexagait Q-learning, default preset",
            "reduced",
            lambda: q_learner("default", args.budget, args.seed, tripod),
        ),
        (
            "hexagait Q-learning, paper preset",
            "full",
            lambda: q_learner("paper", args.budget, args.seed, tripod),
        ),
        (
            "SB3 DQN",
            "full",
            lambda: sb3_learner("DQN", args.budget, args.seed, tripod, args.eval_every),
        ),
        (
            "SB3 PPO",
            "full",
            lambda: sb3_learner("PPO", args.budget, args.seed, tripod, args.eval_every),
        ),
    ]
    for label, space, run in rows:
        reached, wall_s, best = run()
        print(f"| {label} | {space} | {reached} | {wall_s:.0f} | {best:.3f} |", flush=True)


if __name__ == "__main__":
    main()
