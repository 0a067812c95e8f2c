"""Transitions per second of the environments against the physical limit, bare ``mujoco.rollout``.

The limit: the same model, the same substeps a transition, the same threads,
one ``rollout`` call a batch from the same physics states with the same servo
targets, computed beforehand, into output arrays allocated beforehand, with
the rollout wrapper's checks skipped, and nothing else (the C++ rollout
alone). The environment adds control lookup, sensing, reward and resets on
top. Each round times the env's step,
then the bare rollout of exactly that step, so that both see the same machine
load; the medians are compared.

    python bench/throughput.py [--robots 64] [--rounds 40]

``--training-iterations`` and ``--search-fault`` (the search of a broken robot's
smaller graph) shorten the last two measures.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import mujoco
import numpy as np
from mujoco import rollout

import hexagait
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import N_STATES

WARMUP_ROUNDS = 3
TRAINING_ITERATIONS = 8192 * 2


class BareRollout:
    """The C++ rollout and nothing else: the wrapper's checks skipped, outputs kept per shape."""

    def __init__(self, threads: int) -> None:
        self.runner = rollout.Rollout(nthread=threads)
        self.outputs: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray]] = {}

    def __call__(self, models, datas, initial: np.ndarray, controls: np.ndarray) -> None:
        model = models[0]
        key = (id(model), *controls.shape)
        if key not in self.outputs:
            nstate = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
            shape = controls.shape[:2]
            self.outputs[key] = (
                np.empty((*shape, nstate)),
                np.empty((*shape, model.nsensordata)),
            )
        state, sensordata = self.outputs[key]
        self.runner.rollout(
            models, datas, np.ascontiguousarray(initial), np.ascontiguousarray(controls),
            skip_checks=True, nstep=controls.shape[1], state=state, sensordata=sensordata,
        )  # fmt: skip

    def __enter__(self) -> BareRollout:
        return self

    def __exit__(self, *_: object) -> None:
        self.runner.close()


def paired_rates(
    step: callable, simulator: TransitionSimulator, robots: int, rounds: int, seed: int
) -> tuple[float, float]:
    """Median transitions/s of ``step(actions)`` and of the bare rollout of the same transitions."""
    rng = np.random.default_rng(seed)
    threads = simulator.config.thread_count(robots)
    datas = [mujoco.MjData(simulator.model) for _ in range(threads)]
    models = [simulator.model] * robots
    env_s, bare_s = [], []
    with BareRollout(threads) as bare:
        for i in range(rounds + WARMUP_ROUNDS):
            actions = rng.integers(0, N_STATES, robots)
            initial = simulator.physics.copy()
            controls = simulator.controls(simulator.commanded, actions)
            start = time.perf_counter()
            step(actions)
            step_s = time.perf_counter() - start
            start = time.perf_counter()
            bare(models, datas, initial, controls)
            if i >= WARMUP_ROUNDS:
                env_s.append(step_s)
                bare_s.append(time.perf_counter() - start)
    return robots / statistics.median(env_s), robots / statistics.median(bare_s)


def training_rates(
    robots: int, rounds: int, iterations: int = TRAINING_ITERATIONS
) -> tuple[float, float]:
    """Transitions/s of the whole training loop and of the bare rollouts of exactly its physics.

    The training loop is the default preset's: selection, physics, sensing,
    reward, updates, Dyna-Q planning, greedy evaluations and checkpoints. Its
    robots' rollout calls are recorded (initial states and servo targets) and
    replayed afterwards with nothing else: the physical limit of the same
    transitions. Best of ``rounds`` for each.
    """
    import tempfile

    from hexagait.learning.config import preset_config
    from hexagait.learning.trainer import Trainer

    best_train = best_bare = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            config = preset_config(
                "default", robots=robots, iterations=iterations, stop_on_convergence=False
            )
            trainer = Trainer.create(config, f"{tmp}/run{r}")
            sim = trainer.env.simulator
            calls: list[tuple[np.ndarray, np.ndarray]] = []
            original = sim._rollout

            def recording(models, initial, controls, reuse=False, original=original, calls=calls):
                calls.append((initial.copy(), controls.copy()))
                return original(models, initial, controls, reuse)

            sim._rollout = recording  # bench instrumentation only
            start = time.perf_counter()
            result = trainer.run()
            best_train = max(best_train, result.iterations / (time.perf_counter() - start))
            threads = sim.config.thread_count(robots)
            datas = [mujoco.MjData(sim.model) for _ in range(threads)]
            with BareRollout(threads) as bare:
                start = time.perf_counter()
                replayed = 0
                for initial, controls in calls:
                    bare([sim.model] * len(initial), datas, initial, controls)
                    replayed += (
                        len(initial) if controls.shape[1] == sim.substeps_per_transition else 0
                    )
                best_bare = max(best_bare, replayed / (time.perf_counter() - start))
    return best_train, best_bare


def search_rates(space: str = "reduced", faults: list[str] | None = None) -> tuple[float, float]:
    """Transitions/s of ``hexagait optimum``'s graph and of the bare rollouts of its physics.

    Every rollout call of the search (rest states and transitions) is recorded
    and replayed afterwards with nothing else, as for training.
    """
    from hexagait.analysis.optimum import transition_graph
    from hexagait.scenario import Scenario

    calls: list[tuple[mujoco.MjModel, np.ndarray, np.ndarray, int]] = []
    original = TransitionSimulator._rollout

    def recording(self, models, initial, controls, reuse=False):
        calls.append((self.model, initial.copy(), controls.copy(), self._threads))
        return original(self, models, initial, controls, reuse)

    TransitionSimulator._rollout = recording  # bench instrumentation only
    try:
        start = time.perf_counter()
        graph = transition_graph(space, scenario=Scenario.build(faults or None))
        search_s = time.perf_counter() - start
    finally:
        TransitionSimulator._rollout = original
    kinds = {(id(model), threads): (model, threads) for model, _, _, threads in calls}
    bares = {key: BareRollout(threads) for key, (_, threads) in kinds.items()}
    datas = {key: [mujoco.MjData(model) for _ in range(t)] for key, (model, t) in kinds.items()}
    start = time.perf_counter()
    for model, initial, controls, threads in calls:
        key = (id(model), threads)
        bares[key]([model] * len(initial), datas[key], initial, controls)
    bare_s = time.perf_counter() - start
    for bare in bares.values():
        bare.runner.close()
    return graph.edges / search_s, graph.edges / bare_s


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=64)
    parser.add_argument("--rounds", type=int, default=40)
    parser.add_argument("--training-rounds", type=int, default=2)
    parser.add_argument("--training-iterations", type=int, default=TRAINING_ITERATIONS)
    parser.add_argument(
        "--search-fault", action="append", default=[], help="LEG:KIND of the searched robot"
    )
    args = parser.parse_args()

    vector = gym.make_vec(
        hexagait.ENV_ID, num_envs=args.robots, vectorization_mode="vector_entry_point"
    ).unwrapped
    vector.reset(seed=0, options={"state": "FBFBFB"})
    vector_rate, limit_rate = paired_rates(
        vector.step, vector.simulator, args.robots, args.rounds, seed=0
    )

    single = gym.make(hexagait.ENV_ID).unwrapped
    single.reset(seed=0, options={"state": "FBFBFB"})
    single_rate, single_limit = paired_rates(
        lambda a: single.step(int(a[0])), single.simulator, 1, args.rounds * 4, seed=1
    )

    threads = vector.config.thread_count(args.robots)
    print(
        f"model: {vector.substeps_per_transition} substeps a transition of "
        f"{vector.config.transition_s:g} s, timestep {vector.config.timestep_s * 1e3:g} ms, "
        f"{threads} threads, random actions"
    )
    print(f"vector env ({args.robots} robots):   {vector_rate:9,.0f} transitions/s")
    print(f"bare rollout ({args.robots} robots): {limit_rate:9,.0f} transitions/s")
    print(f"ratio vector env / limit:   {vector_rate / limit_rate:.3f}")
    print(f"single env:                 {single_rate:9,.0f} transitions/s")
    print(f"bare rollout (1 robot):     {single_limit:9,.0f} transitions/s")
    print(f"ratio single env / limit:   {single_rate / single_limit:.3f}")
    train_rate, train_limit = training_rates(
        args.robots, args.training_rounds, args.training_iterations
    )
    print(f"training, default preset:   {train_rate:9,.0f} transitions/s (iterations/s)")
    print(f"bare rollout, same robots:  {train_limit:9,.0f} transitions/s")
    print(f"ratio training / limit:     {train_rate / train_limit:.3f}")
    search_rate, search_limit = search_rates(faults=args.search_fault)
    print(f"search, reduced space:      {search_rate:9,.0f} transitions/s (hexagait optimum)")
    print(f"bare rollout, same calls:   {search_limit:9,.0f} transitions/s")
    print(f"ratio search / limit:       {search_rate / search_limit:.3f}")


if __name__ == "__main__":
    main()
