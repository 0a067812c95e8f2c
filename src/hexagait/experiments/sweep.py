"""Sweeps: a grid of seeds x presets x faults x rewards x spaces x exploration rates, one
training run a task.

Each task trains into its own run directory under the sweep's folder and
evaluates the result; a task is finished when its ``evaluation.json`` exists,
so an interrupted sweep, started again, runs only the missing tasks, and a
task stopped with a checkpoint continues from it. Tasks run in a local
process pool (``hexagait.pool``: Ctrl-C or SIGTERM stops every
worker, with a checkpoint), or on a Ray cluster (``hexagait[ray]``). A task that
fails is retried once; if it fails again its row says so (``status``), it is
never dropped.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import itertools
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass, field
from pathlib import Path

from hexagait.atomic import atomic_write_text
from hexagait.fields import seed_list
from hexagait.learning.config import PRESETS, TrainConfig, epsilon_settings, preset_config
from hexagait.learning.groups import LearningConfig
from hexagait.learning.rundir import RunDir
from hexagait.pool import call_unless_stopped, default_workers, stoppable_pool
from hexagait.scenario import Scenario
from hexagait.terrain import Terrain

_DEFAULT_EPSILON = LearningConfig.epsilon_start
POLL_S = 2.0
"""How often a local sweep looks for tasks its workers finished (their saved rows)."""
SWEEP_FILE = "sweep.csv"
SWEEP_FIGURE = "sweep.png"
ROW_FIELDS = (
    "name",
    "configuration",
    "preset",
    "reward",
    "space",
    "faults",
    "terrain",
    "seed",
    "status",
    "iterations",
    "planning_transitions",
    "converged_at",
    "learned_speed_m_s",
    "tripod_speed_m_s",
    "speed_ratio",
    "heading_drift_deg",
    "cost_of_transport",
    "friction_work_j",
    "falls",
    "gait_class",
    "epsilon",
    "explored_pairs",
    "wall_s",
    "error",
)


@dataclass(frozen=True)
class SweepSpec:
    """The grid. ``faults`` holds fault sets (each a list of ``LEG:KIND``, [] for healthy);
    ``rewards`` and ``spaces`` may hold ``None`` for each preset's own reward and space,
    ``epsilons`` ``None`` for its own exploration rate; ``overrides`` apply to every run."""

    seeds: Sequence[int]
    presets: Sequence[str] = ("default",)
    faults: Sequence[Sequence[str]] = ((),)
    rewards: Sequence[str | None] = (None,)
    spaces: Sequence[str | None] = (None,)
    overrides: dict[str, object] = field(default_factory=dict)
    epsilons: Sequence[float | None] = (None,)
    terrains: Sequence[str] = ("flat",)

    @classmethod
    def from_text(
        cls,
        seeds: str,
        presets: Sequence[str] = ("default",),
        faults: Sequence[str] = ("none",),
        rewards: Sequence[str | None] = (None,),
        spaces: Sequence[str | None] = (None,),
        overrides: dict[str, object] | None = None,
        epsilons: Sequence[float | None] = (None,),
        terrains: Sequence[str] = ("flat",),
    ) -> SweepSpec:
        """A grid from command-line text.

        ``seeds`` like ``0,1,2``; each fault set ``none`` or ``L2:missing,R2:missing``.
        """
        for epsilon in epsilons:
            if epsilon is not None and not 0.0 <= epsilon <= 1.0:
                raise ValueError(f"an exploration rate is in [0, 1], got {epsilon:g}")
        seeds_given = seed_list(seeds, most=1000)
        fault_sets = [[] if f.strip() == "none" else _items(f, "fault") for f in faults]
        given = {k: v for k, v in (overrides or {}).items() if v is not None}
        for terrain in terrains:
            Terrain.parse(terrain)  # one sentence for a bad one, before anything runs
        return cls(seeds_given, presets, fault_sets, rewards, spaces, given, epsilons, terrains)

    def tasks(self) -> list[tuple[str, TrainConfig]]:
        """Every (run name, configuration) of the grid, checked; a name is its
        configuration's label (:func:`configuration_label`) and ``-seedN``."""
        if not (
            self.seeds
            and self.presets
            and self.faults
            and self.rewards
            and self.spaces
            and self.epsilons
            and self.terrains
        ):
            raise ValueError(
                "the sweep grid is empty: give at least one seed, preset, fault set, "
                "reward and space"
            )
        for preset in self.presets:
            if preset not in PRESETS:
                raise ValueError(f"unknown preset {preset!r}; one of {', '.join(PRESETS)}")
        out = []
        for preset, reward, space, epsilon, terrain, faults, seed in itertools.product(
            self.presets,
            self.rewards,
            self.spaces,
            self.epsilons,
            self.terrains,
            self.faults,
            self.seeds,
        ):
            scenario = Scenario.build(list(faults), terrain=terrain)
            settings = {**self.overrides, "seed": int(seed), "scenario": scenario}
            if reward is not None:
                settings["reward"] = reward
            if space is not None:
                settings["space"] = space
            config = preset_config(preset, **settings)
            if epsilon is not None:
                config = config.replaced(**epsilon_settings(config, epsilon))
            out.append((f"{configuration_label(config)}-seed{seed}", config))
        return out


def _items(text: str, parameter: str) -> list[str]:
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise ValueError(f"{parameter} needs at least one value")
    return items


def configuration_label(config: TrainConfig) -> str:
    """What a run is, but for its seed: ``preset-reward-space-faults``, ``-KIND-LEVEL-SEED``
    on ground that is not flat, ``-epsE`` where its exploration rate is not its preset's,
    ``-kalman`` where it is Kalman-filtered, ``-dr`` where domain-randomised, ``-nbN``
    where untried pairs next to good ones are raised by N (``neighbour_optimism``) and
    its preset does not, ``-search`` where a planner follows the learning."""
    faults = "+".join(f.replace(":", "-") for f in config.scenario.fault_strings) or "healthy"
    label = f"{config.preset}-{Path(config.reward).stem}-{config.space}-{faults}"
    if not config.scenario.terrain.flat:
        label += "-" + str(config.scenario.terrain).replace(":", "-")
    if config.learning.epsilon_start != PRESETS[config.preset].get(
        "epsilon_start", _DEFAULT_EPSILON
    ):
        label += f"-eps{config.learning.epsilon_start:g}"
    if config.learning.kalman:
        label += "-kalman"
    if config.curriculum.randomize_physics:
        label += "-dr"
    if config.learning.neighbour_optimism != PRESETS[config.preset].get("neighbour_optimism", 0.0):
        label += f"-nb{config.learning.neighbour_optimism:g}"
    if config.planner_used != "none":
        label += f"-{config.planner_used}"
    return label


def run_task(name: str, config_toml: str, sweep_dir: str) -> dict[str, object]:
    """Train and evaluate one task in ``sweep_dir/name``; return its row (raises on failure)."""
    from hexagait import pipeline
    from hexagait.analysis.planner import searching_alone

    run = RunDir(Path(sweep_dir) / name)
    config = TrainConfig.loads(config_toml, source=name)
    started = time.perf_counter()
    # A task stopped (Ctrl-C, SIGTERM, a killed worker) goes on where it stopped. It has
    # one core (a Ray task asks for one; a local worker's siblings have the others).
    with searching_alone():
        result = pipeline.run(config, run.path, existing="continue", evaluate=True)
    planned, evaluation = result.plan, result.evaluation
    assert evaluation is not None  # evaluate=True
    agent, _ = run.load_agent()
    learned = evaluation["learned"]
    return {
        "name": name,
        "configuration": configuration_label(config),
        "preset": config.preset,
        "reward": config.reward,
        "space": config.space,
        "faults": " ".join(config.scenario.fault_strings) or "-",
        "terrain": str(config.scenario.terrain),
        "seed": config.seed,
        "status": "done",
        "iterations": agent.iteration if planned is None else planned["learned_iterations"],
        "planning_transitions": 0 if planned is None else planned["planning_transitions"],
        "converged_at": "" if (converged := run.converged_at()) is None else converged,
        "learned_speed_m_s": learned["speed_m_s"],
        "tripod_speed_m_s": evaluation["tripod"]["speed_m_s"],
        "speed_ratio": evaluation["speed_ratio"],
        "heading_drift_deg": learned["heading_drift_deg"],
        "cost_of_transport": (
            "" if learned["cost_of_transport"] is None else learned["cost_of_transport"]
        ),
        "friction_work_j": learned["friction_work_j"],
        "falls": learned["falls"],
        "gait_class": learned.get("gait", {}).get("gait_class", "-"),
        "epsilon": config.learning.epsilon_start,
        "explored_pairs": int((agent.visits > 0).sum()),
        "wall_s": round(time.perf_counter() - started, 1),
        "error": "",
    }


def _attempt(
    run_one: Callable[..., dict], name: str, toml: str, sweep_dir: str
) -> dict[str, object]:
    """One task, retried once; a second failure becomes a failed row."""
    error = ""
    for _ in range(2):
        try:
            row = run_one(name, toml, sweep_dir)
            RunDir(Path(sweep_dir) / name).save_sweep_row(row)
            return row
        except Exception:  # a task may fail in any way; the sweep reports it and goes on
            error = traceback.format_exc(limit=3).strip().splitlines()[-1]
    return {**dict.fromkeys(ROW_FIELDS, ""), "name": name, "status": "failed", "error": error}


def _with_configuration(row: dict[str, object], config: TrainConfig) -> dict[str, object]:
    """A row with its configuration label (rows saved before the column get it here)."""
    return {**row, "configuration": configuration_label(config)}


def run_sweep(
    spec: SweepSpec,
    out_dir: str | Path,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    task: Callable[..., dict] = run_task,
    on_finished: Callable[[dict[str, object], int, int], None] | None = None,
) -> tuple[list[dict[str, object]], int]:
    """Run the tasks not finished yet; write ``sweep.csv``.

    Returns every row (finished earlier or now, in grid order) and how many
    tasks ran in this call. ``on_finished(row, finished, total)`` is called in
    this process for each task run now, as it ends (done or failed), with the
    tasks of the grid ended so far, earlier ones included, for a progress bar.
    A local worker runs a batch of tasks, so its ended ones are found by their
    saved rows (``RunDir.save_sweep_row``) every ``POLL_S``.
    """
    if backend not in ("local", "ray"):
        raise ValueError(f"unknown backend {backend!r}; local or ray")
    tasks = spec.tasks()  # a bad grid is refused before the folder is made
    with RunDir(out_dir).lock():  # a second sweep into the folder is refused, not run beside
        return _run_sweep(tasks, Path(out_dir), backend, workers, address, task, on_finished)


def _run_sweep(
    tasks: list[tuple[str, TrainConfig]],
    out: Path,
    backend: str,
    workers: int | None,
    address: str | None,
    task: Callable[..., dict],
    on_finished: Callable[[dict[str, object], int, int], None] | None,
) -> tuple[list[dict[str, object]], int]:
    rows: dict[str, dict[str, object]] = {}
    pending = []
    for name, config in tasks:
        done = RunDir(out / name).load_sweep_row()
        if done is not None:
            rows[name] = done
        else:
            pending.append((name, config.to_toml()))
    reported: set[str] = set()

    def report(name: str, row: dict[str, object]) -> None:
        reported.add(name)
        if on_finished is not None:
            on_finished(row, len(tasks) - len(pending) + len(reported), len(tasks))

    if pending and backend == "local":
        count = workers or default_workers()
        batches = robot_batches(pending, count)
        with stoppable_pool(count) as pool:
            futures = {pool.submit(_attempt_each, task, b, str(out)): b for b in batches}
            running = set(futures)
            while running:
                ended, running = wait(running, timeout=POLL_S, return_when=FIRST_COMPLETED)
                for future in ended:
                    for (name, _), row in zip(futures[future], future.result(), strict=True):
                        rows[name] = row
                for name, _ in pending:
                    if name not in reported:
                        row = rows.get(name) or RunDir(out / name).load_sweep_row()
                        if row is not None:
                            report(name, row)
    elif pending:
        for name, row in _run_on_ray(task, pending, str(out), address):
            rows[name] = row
            report(name, row)
    ordered = [_with_configuration(rows[name], config) for name, config in tasks]
    write_rows(out / SWEEP_FILE, ordered)
    return ordered, len(pending)


def robot_batches(pending: list[tuple[str, str]], workers: int) -> list[list[tuple[str, str]]]:
    """The tasks in batches a worker runs one after another: a robot's seeds, and its
    mirror image's, together where there are at least ``workers`` of those, else one
    task a batch.

    A planned run's search does not depend on the seed, a lopsided robot's
    planner also searches its mirror image, and a worker keeps its searches
    (``hexagait.analysis.planner``): on one worker, a robot and its mirror
    image are searched once each instead of once a worker and seed.
    """
    robots: dict[str, list[tuple[str, str]]] = {}
    for name, toml in pending:
        config = dataclasses.replace(TrainConfig.loads(toml, source=name), seed=0)
        mirrored = config.with_scenario(config.scenario.mirrored())
        key = min(config.to_toml(), mirrored.to_toml())
        robots.setdefault(key, []).append((name, toml))
    if len(robots) < workers:
        return [[item] for item in pending]
    return list(robots.values())


def _attempt_each(
    run_one: Callable[..., dict], batch: list[tuple[str, str]], sweep_dir: str
) -> list[dict[str, object]]:
    """A batch's tasks, one after another in this worker; none after a signal stopped one."""
    from hexagait.learning.trainer import TrainingStoppedError

    return [
        call_unless_stopped(_attempt, run_one, name, toml, sweep_dir, stops=(TrainingStoppedError,))
        for name, toml in batch
    ]


def _run_on_ray(
    task: Callable[..., dict], pending: list[tuple[str, str]], sweep_dir: str, address: str | None
) -> Iterator[tuple[str, dict]]:
    """Each pending task on the cluster: its name and row, in the order they finish."""
    try:
        import ray
    except ImportError:
        raise ValueError("the ray backend needs Ray: pip install 'hexagait[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(_attempt)
        names = {remote.remote(task, name, toml, sweep_dir): name for name, toml in pending}
        running = list(names)
        while running:
            ended, running = ray.wait(running, num_returns=1)
            yield names[ended[0]], ray.get(ended[0])
    finally:
        if started_here:
            ray.shutdown()


SUMMARY_COLUMNS = (
    "configuration",
    "seeds",
    "iterations to converge",
    "learned / healthy tripod",
    "heading drift deg",
    "cost of transport",
    "falls",
    "gait class",
    "explored pairs",
)


def groups(rows: list[dict[str, object]]) -> dict[str, list[dict[str, object]]]:
    """The finished rows of each configuration, in grid order."""
    out: dict[str, list[dict[str, object]]] = {}
    for row in rows:
        if row["status"] == "done":
            out.setdefault(str(row["configuration"]), []).append(row)
    return out


def _spread(values: list[float], fmt: str) -> str:
    if not values:
        return "-"
    mean = sum(values) / len(values)
    return f"{mean:{fmt}} ({min(values):{fmt}} to {max(values):{fmt}})"


def summary_rows(rows: list[dict[str, object]]) -> list[tuple[str, ...]]:
    """Per configuration, mean and range over its finished seeds (``SUMMARY_COLUMNS``)."""
    out = []
    for name, group in groups(rows).items():
        converged = [float(r["converged_at"]) for r in group if r["converged_at"] != ""]
        out.append(
            (
                name,
                str(len(group)),
                f"{_spread(converged, ',.0f')} ({len(converged)} of {len(group)} converged)",
                _spread([float(r["speed_ratio"]) for r in group], ".3f"),
                _spread([float(r["heading_drift_deg"]) for r in group], "+.1f"),
                # Rows written before the column have none; a walk that went nowhere has none.
                _spread(
                    [float(r["cost_of_transport"]) for r in group if r.get("cost_of_transport")],
                    ".2f",
                ),
                str(sum(int(r["falls"]) for r in group)),
                "; ".join(sorted({str(r["gait_class"]) for r in group})),
                # Rows written before the column have none.
                _spread(
                    [float(r["explored_pairs"]) for r in group if r.get("explored_pairs")], ",.0f"
                ),
            )
        )
    return out


def read_rows(sweep_dir: str | Path) -> list[dict[str, object]]:
    """The rows of a sweep's ``sweep.csv`` (a ValueError when the folder is no sweep)."""
    path = Path(sweep_dir) / SWEEP_FILE
    if not path.is_file():
        raise ValueError(f"{sweep_dir} is not a sweep (no {SWEEP_FILE})")
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def write_rows(path: Path, rows: list[dict[str, object]]) -> None:
    """``sweep.csv``, atomically."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=ROW_FIELDS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())
