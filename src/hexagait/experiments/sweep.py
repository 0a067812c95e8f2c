"""Sweeps: a grid of seeds x presets x faults x rewards x spaces, one training run a task.

Each task trains into its own run directory under the sweep's folder and
evaluates the result; a task is finished when its ``evaluation.json`` exists,
so an interrupted sweep, started again, runs only the missing tasks. Tasks run
in a local process pool, or on a Ray cluster (``hexagait[ray]``). A task that
fails is retried once; if it fails again its row says so (``status``), it is
never dropped.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import os
import shutil
import time
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

from hexagait.atomic import atomic_write_text
from hexagait.learning.config import PRESETS, TrainConfig, preset_config
from hexagait.sim.faults import fault_strings, parse_faults

SWEEP_FILE = "sweep.csv"
ROW_FIELDS = (
    "name",
    "preset",
    "reward",
    "space",
    "faults",
    "seed",
    "status",
    "iterations",
    "converged_at",
    "learned_speed_m_s",
    "tripod_speed_m_s",
    "speed_ratio",
    "heading_drift_deg",
    "falls",
    "gait_class",
    "wall_s",
    "error",
)


@dataclass(frozen=True)
class SweepSpec:
    """The grid. ``faults`` holds fault sets (each a list of ``LEG:KIND``, [] for healthy);
    ``spaces`` may hold ``None`` for each preset's own space; ``overrides`` apply to every run."""

    seeds: Sequence[int]
    presets: Sequence[str] = ("default",)
    faults: Sequence[Sequence[str]] = ((),)
    rewards: Sequence[str] = ("fuzzy",)
    spaces: Sequence[str | None] = (None,)
    overrides: dict[str, object] = field(default_factory=dict)

    def tasks(self) -> list[tuple[str, TrainConfig]]:
        """Every (run name, configuration) of the grid, checked."""
        if not (self.seeds and self.presets and self.faults and self.rewards and self.spaces):
            raise ValueError(
                "the sweep grid is empty: give at least one seed, preset, fault set, "
                "reward and space"
            )
        for preset in self.presets:
            if preset not in PRESETS:
                raise ValueError(f"unknown preset {preset!r}; one of {', '.join(PRESETS)}")
        out = []
        for preset, reward, space, faults, seed in itertools.product(
            self.presets, self.rewards, self.spaces, self.faults, self.seeds
        ):
            fault_set = tuple(fault_strings(parse_faults(list(faults))))
            settings = {**self.overrides, "seed": int(seed), "reward": reward, "faults": fault_set}
            if space is not None:
                settings["space"] = space
            config = preset_config(preset, **settings)
            label = "+".join(f.replace(":", "-") for f in fault_set) or "healthy"
            name = f"{preset}-{Path(reward).stem}-{config.space}-{label}-seed{seed}"
            out.append((name, config))
        return out


def run_task(name: str, config_toml: str, sweep_dir: str) -> dict[str, object]:
    """Train and evaluate one task in ``sweep_dir/name``; return its row (raises on failure)."""
    from hexagait.analysis.evaluate import evaluate_run
    from hexagait.learning.trainer import Trainer

    run = Path(sweep_dir) / name
    shutil.rmtree(run, ignore_errors=True)  # an unfinished run starts over
    config = TrainConfig.loads(config_toml, source=name)
    started = time.perf_counter()
    result = Trainer.create(config, run).run()
    evaluation = evaluate_run(run)
    learned = evaluation["learned"]
    return {
        "name": name,
        "preset": config.preset,
        "reward": config.reward,
        "space": config.space,
        "faults": " ".join(config.faults) or "-",
        "seed": config.seed,
        "status": "done",
        "iterations": result.iterations,
        "converged_at": "" if result.converged_at is None else result.converged_at,
        "learned_speed_m_s": learned["speed_m_s"],
        "tripod_speed_m_s": evaluation["tripod"]["speed_m_s"],
        "speed_ratio": evaluation["speed_ratio"],
        "heading_drift_deg": learned["heading_drift_deg"],
        "falls": learned["falls"],
        "gait_class": learned.get("gait", {}).get("gait_class", "-"),
        "wall_s": round(time.perf_counter() - started, 1),
        "error": "",
    }


def _finished_row(run: Path) -> dict[str, object] | None:
    path = run / "sweep-row.json"
    if path.is_file() and (run / "evaluation.json").is_file():
        return json.loads(path.read_text(encoding="utf-8"))
    return None


def _attempt(
    run_one: Callable[..., dict], name: str, toml: str, sweep_dir: str
) -> dict[str, object]:
    """One task, retried once; a second failure becomes a failed row."""
    error = ""
    for _ in range(2):
        try:
            row = run_one(name, toml, sweep_dir)
            atomic_write_text(Path(sweep_dir) / name / "sweep-row.json", json.dumps(row) + "\n")
            return row
        except Exception:  # a task may fail in any way; the sweep reports it and goes on
            error = traceback.format_exc(limit=3).strip().splitlines()[-1]
    return {**dict.fromkeys(ROW_FIELDS, ""), "name": name, "status": "failed", "error": error}


def run_sweep(
    spec: SweepSpec,
    out_dir: str | Path,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    task: Callable[..., dict] = run_task,
) -> tuple[list[dict[str, object]], int]:
    """Run the tasks not finished yet; write ``sweep.csv`` and the figure.

    Returns every row (finished earlier or now, in grid order) and how many
    tasks ran in this call.
    """
    if backend not in ("local", "ray"):
        raise ValueError(f"unknown backend {backend!r}; local or ray")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tasks = spec.tasks()
    rows: dict[str, dict[str, object]] = {}
    pending = []
    for name, config in tasks:
        done = _finished_row(out / name)
        if done is not None:
            rows[name] = done
        else:
            pending.append((name, config.to_toml()))
    if pending:
        if backend == "local":
            count = workers or max(1, (os.cpu_count() or 1) // 2)
            with ProcessPoolExecutor(max_workers=count, mp_context=get_context("spawn")) as pool:
                futures = [pool.submit(_attempt, task, n, t, str(out)) for n, t in pending]
                for (name, _), future in zip(pending, futures, strict=True):
                    rows[name] = future.result()
        else:
            for (name, _), row in zip(
                pending, _run_on_ray(task, pending, str(out), address), strict=True
            ):
                rows[name] = row
    ordered = [rows[name] for name, _ in tasks]
    write_rows(out / SWEEP_FILE, ordered)
    if any(r["status"] == "done" for r in ordered):
        from hexagait.viz.sweep import plot_sweep

        plot_sweep(ordered, out / "sweep.png")
    return ordered, len(pending)


def _run_on_ray(
    task: Callable[..., dict], pending: list[tuple[str, str]], sweep_dir: str, address: str | None
) -> list[dict]:
    try:
        import ray
    except ImportError:
        raise ValueError("the ray backend needs Ray: pip install 'hexagait[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(_attempt)
        return ray.get([remote.remote(task, name, toml, sweep_dir) for name, toml in pending])
    finally:
        if started_here:
            ray.shutdown()


def configuration(row: dict[str, object]) -> str:
    """A row's configuration: its run name without the seed."""
    return str(row["name"]).rsplit("-seed", 1)[0]


def summary_table(rows: list[dict[str, object]]) -> str:
    """A markdown table: per configuration, mean and range over its finished seeds."""
    groups: dict[str, list[dict[str, object]]] = {}
    for row in rows:
        if row["status"] == "done":
            groups.setdefault(configuration(row), []).append(row)
    lines = [
        "| configuration | seeds | iterations to converge | learned / healthy tripod | "
        "heading drift deg | falls | gait class |",
        "|---|---|---|---|---|---|---|",
    ]

    def spread(values: list[float], fmt: str) -> str:
        if not values:
            return "-"
        mean = sum(values) / len(values)
        return f"{mean:{fmt}} ({min(values):{fmt}} to {max(values):{fmt}})"

    for name, group in groups.items():
        converged = [float(r["converged_at"]) for r in group if r["converged_at"] != ""]
        classes = sorted({str(r["gait_class"]) for r in group})
        lines.append(
            f"| {name} | {len(group)} | {spread(converged, ',.0f')} "
            f"({len(converged)} of {len(group)} converged) "
            f"| {spread([float(r['speed_ratio']) for r in group], '.3f')} "
            f"| {spread([float(r['heading_drift_deg']) for r in group], '+.1f')} "
            f"| {sum(int(r['falls']) for r in group)} | {', '.join(classes)} |"
        )
    return "\n".join(lines)


def write_rows(path: Path, rows: list[dict[str, object]]) -> None:
    """``sweep.csv``, atomically."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=ROW_FIELDS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())
