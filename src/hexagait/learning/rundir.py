"""A training run's directory: the one module that knows its files.

    RUN/config.toml       every parameter (TrainConfig, the scenario among them), and
                          in [versions] the software the run was made under
    RUN/agent.npz         the checkpoint (hexagait.checkpoint)
    RUN/metrics.csv       one row an evaluation, streamed while training
    RUN/evaluation.json   the evaluation on the dynamic model
    RUN/figures/          PNG and SVG figures (figures.json lists them)
    RUN/report.html       the self-contained report
    RUN/walk.mp4          the video of the learned gait (``hexagait render``)
    RUN/sweep-row.json    the row of a sweep task that finished
    RUN/plan.json         what the planner weighed and chose (``[planner] kind = "search"``)
    RUN/export/           servo trajectories for a real robot (``hexagait export``)
    RUN/free-frame/       a run of its own: the robot learned in the free gait's frame
                          beside a planned run (``[planner] free_frame``), and in
    RUN/free-frame-mirrored/  its mirror image's, for a robot that is not its own
    RUN/rules-<sha>.toml  the run's own copy of a rule file it was given (the
                          name holds the first 16 hex digits of its sha256)
    RUN/.lock             held (an OS file lock) by the one process writing the run

Everything else asks a :class:`RunDir` for a path or a load or save.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import fcntl
import glob
import hashlib
import io
import json
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from hexagait.atomic import atomic_write, atomic_write_text
from hexagait.checkpoint import load_checkpoint, save_checkpoint
from hexagait.learning.agent import QAgent, make_agent
from hexagait.learning.config import VERSIONS_TABLE, TrainConfig
from hexagait.learning.records import Evaluation, PlanRecord
from hexagait.outputs import remove, restore_aside
from hexagait.provenance import software_versions, version_differences
from hexagait.tomlfile import read_toml_file

CONFIG_FILE = "config.toml"
AGENT_FILE = "agent.npz"
METRICS_FILE = "metrics.csv"
EVALUATION_FILE = "evaluation.json"
REPORT_FILE = "report.html"
VIDEO_FILE = "walk.mp4"
PLAYBACK_VIDEO_FILE = "playback.mp4"
FIGURES_DIR = "figures"
FIGURES_MANIFEST = "figures.json"
"""The figures folder's record of its files (``hexagait.outputs``)."""
EXPORT_DIR = "export"
FREE_FRAME_DIR = "free-frame"
SWEEP_ROW_FILE = "sweep-row.json"
PLAN_FILE = "plan.json"
PLAN_KEY = "plan"
"""The checkpoint array holding a planned run's record (``hexagait.analysis.planner``)."""
LOCK_FILE = ".lock"
RULES_PREFIX = "rules-"
_FIGURE_SUFFIXES = (".png", ".svg")
_RUN_ENTRIES = {
    CONFIG_FILE,
    AGENT_FILE,
    METRICS_FILE,
    EVALUATION_FILE,
    REPORT_FILE,
    VIDEO_FILE,
    PLAYBACK_VIDEO_FILE,
    FIGURES_DIR,
    SWEEP_ROW_FILE,
    PLAN_FILE,
    LOCK_FILE,
}


class RunLockedError(ValueError):
    """Another process is writing the run directory."""


class RunLock:
    """The OS lock on a run directory, held while one process writes it.

    ``flock`` is released by the kernel when its holder dies, so a crashed or
    killed writer never blocks the next one. The lock file keeps the writer's
    pid while it holds the lock: a pid found there on taking the lock is a
    writer that ended without finishing (``stale_pid``).
    """

    def __init__(self, run: RunDir) -> None:
        lock_path = run.path / LOCK_FILE
        # What taking the lock makes, innermost first, for a refused writer to take back.
        self._made = [p for p in (lock_path, run.path, *run.path.parents) if not p.exists()]
        run.path.mkdir(parents=True, exist_ok=True)
        self._file = open(lock_path, "a+", encoding="utf-8")  # noqa: SIM115
        try:
            fcntl.flock(self._file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._file.seek(0)
            holder = self._file.read().strip() or "unknown"
            self._file.close()
            raise RunLockedError(
                f"{run.path} is being written by another hexagait process (pid {holder}); "
                "wait for it to finish or use another folder"
            ) from None
        self._file.seek(0)
        self.stale_pid: int | None = int(self._file.read().strip() or 0) or None
        self._file.truncate(0)
        self._file.write(str(os.getpid()))
        self._file.flush()
        # Whoever wrote these temporary files died before renaming them.
        for leftover in run.path.glob(".*.tmp"):
            leftover.unlink(missing_ok=True)

    def release(self, undo: bool = False) -> None:
        """Clear the pid and release the lock (a finished writer leaves none behind).

        ``undo``: a writer refused before it wrote anything removes the lock file
        and the folders that taking the lock made, leaving the place as it was.
        """
        if not self._file.closed:
            if undo:
                for made in self._made:  # the lock file first, then the folders inward out
                    with contextlib.suppress(OSError):
                        made.unlink() if made.name == LOCK_FILE else made.rmdir()
            self._file.truncate(0)
            self._file.flush()
            fcntl.flock(self._file, fcntl.LOCK_UN)
            self._file.close()

    def __enter__(self) -> RunLock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


@dataclass(frozen=True)
class RunDir:
    """The files of one training run under ``path``."""

    path: Path

    def __init__(self, path: str | Path) -> None:
        object.__setattr__(self, "path", Path(path))

    def __str__(self) -> str:
        return str(self.path)

    # Paths ---------------------------------------------------------------------

    @property
    def config_path(self) -> Path:
        """``config.toml``."""
        return self.path / CONFIG_FILE

    @property
    def agent_path(self) -> Path:
        """``agent.npz``, the checkpoint."""
        return self.path / AGENT_FILE

    @property
    def metrics_path(self) -> Path:
        """``metrics.csv``."""
        return self.path / METRICS_FILE

    @property
    def evaluation_path(self) -> Path:
        """``evaluation.json``."""
        return self.path / EVALUATION_FILE

    @property
    def report_path(self) -> Path:
        """``report.html``."""
        return self.path / REPORT_FILE

    @property
    def video_path(self) -> Path:
        """``walk.mp4``, the video ``hexagait render`` writes by default."""
        return self.path / VIDEO_FILE

    @property
    def playback_video_path(self) -> Path:
        """``playback.mp4``, the learned cycle at servo speed (``hexagait render --playback``)."""
        return self.path / PLAYBACK_VIDEO_FILE

    @property
    def figures_dir(self) -> Path:
        """``figures/``."""
        return self.path / FIGURES_DIR

    @property
    def export_dir(self) -> Path:
        """Where ``hexagait export`` writes by default."""
        return self.path / EXPORT_DIR

    @property
    def sweep_row_path(self) -> Path:
        """``sweep-row.json``."""
        return self.path / SWEEP_ROW_FILE

    @property
    def plan_path(self) -> Path:
        """``plan.json``: the planner's candidates and its choice."""
        return self.path / PLAN_FILE

    def free_frame(self, mirrored: bool = False) -> RunDir:
        """``free-frame/``, the run that learns this one's robot in the free gait's frame
        for its planner (``PlannerConfig.free_frame``); ``mirrored``:
        ``free-frame-mirrored/``, its mirror image's."""
        return RunDir(self.path / (FREE_FRAME_DIR + ("-mirrored" if mirrored else "")))

    # Life cycle ----------------------------------------------------------------

    def lock(self) -> RunLock:
        """Take the run's lock (a RunLockedError error when another process holds it)."""
        return RunLock(self)

    def holds_run(self) -> bool:
        """Whether a run has trained here (a checkpoint or metrics exist)."""
        return self.agent_path.exists() or self.metrics_path.exists()

    def require(self) -> RunDir:
        """This run directory, or a ValueError saying it is not one."""
        if not self.config_path.is_file():
            raise ValueError(f"{self.path} is not a training run (no {CONFIG_FILE})")
        return self

    def create(self, config: TrainConfig, metrics_fields: Sequence[str]) -> None:
        """Start a new run here: the folder, ``config.toml`` and the metrics header."""
        if self.holds_run():
            raise ValueError(f"{self.path} already holds a run; resume it or use another folder")
        self.path.mkdir(parents=True, exist_ok=True)
        if config.reward.endswith(".toml"):  # a user's rule file: the run keeps its own copy
            rules = Path(config.reward).read_bytes()
            name = f"{RULES_PREFIX}{hashlib.sha256(rules).hexdigest()[:16]}.toml"
            atomic_write(self.path / name, lambda handle: handle.write(rules))
            config = dataclasses.replace(config, reward=name)
        self.save_config(config)
        header = io.StringIO()
        csv.writer(header).writerow(metrics_fields)
        atomic_write_text(self.metrics_path, header.getvalue())

    def wrote(self, relative: Path) -> bool:
        """Whether an entry of this folder (its path within it) is one that a run writes and
        a new run replaces: its own files, and the figures in ``figures/``. A user's files
        anywhere, and the export (a robot's files, which a user may have edited), are not."""
        top = relative.parts[0]
        if top == FIGURES_DIR:  # the folder is looked into: a user's files in it stay
            inside = len(relative.parts) > 1
            return inside and (
                relative.suffix in _FIGURE_SUFFIXES or relative.name == FIGURES_MANIFEST
            )
        if top == EXPORT_DIR:
            return False
        rules = len(relative.parts) == 1 and top.startswith(RULES_PREFIX) and top.endswith(".toml")
        return rules or (len(relative.parts) == 1 and top in _RUN_ENTRIES)

    def replacement(self) -> RunDir:
        """A hidden sibling in which a run that replaces this one starts (``--force``): this
        run stays whole until the new one's first checkpoint swaps the two
        (``hexagait.outputs.swap_in``). What an earlier replacement left is cleared, and a
        run it had moved aside is moved back."""
        path = self.path.resolve()  # a run given as a link, or as ".", swaps where it is
        restore_aside(path)
        for leftover in path.parent.glob(f".{glob.escape(path.name)}.new-*"):
            remove(leftover)
        return RunDir(path.parent / f".{path.name}.new-{os.getpid()}")

    def clear(self) -> None:
        """Delete the files a run wrote here (for ``--force``); other files stay."""
        for path in (
            self.config_path,
            self.agent_path,
            self.metrics_path,
            self.evaluation_path,
            self.report_path,
            self.video_path,
            self.playback_video_path,
            self.sweep_row_path,
            self.plan_path,
            *self.path.glob(f"{RULES_PREFIX}*.toml"),
        ):
            path.unlink(missing_ok=True)
        if self.figures_dir.is_dir():
            for figure in self.figures_dir.iterdir():
                if figure.suffix in _FIGURE_SUFFIXES:
                    figure.unlink()

    def copy_run(self, source: RunDir) -> None:
        """Make this folder the run ``source`` holds, byte for byte (its configuration,
        metrics and checkpoint, the checkpoint last), in place of any run here: a learner
        another run trained on the very same configuration."""
        if self.path.is_dir():
            self.clear()
        self.path.mkdir(parents=True, exist_ok=True)
        for name in (CONFIG_FILE, METRICS_FILE, AGENT_FILE):
            data = (source.path / name).read_bytes()
            atomic_write(self.path / name, lambda handle, data=data: handle.write(data))

    # Configuration and checkpoint ------------------------------------------------

    def load_config(self) -> TrainConfig:
        """The run's configuration; a rule file it was given is its own copy, checked."""
        config = TrainConfig.load(self.require().config_path)
        name = Path(config.reward).name
        if not (name.startswith(RULES_PREFIX) and Path(config.reward).parent == Path(".")):
            return config
        copy = self.path / name
        try:
            digest = hashlib.sha256(copy.read_bytes()).hexdigest()[:16]
        except OSError:
            raise ValueError(f"{copy}: the run's copy of its rule file is missing") from None
        if name != f"{RULES_PREFIX}{digest}.toml":
            raise ValueError(
                f"{copy} has changed since the run began (its sha256 starts {digest}); "
                "put it back or start a new run"
            )
        return dataclasses.replace(config, reward=str(copy))

    def save_config(self, config: TrainConfig) -> None:
        """Write ``config.toml`` atomically (the run's rule-file copy named by its file name),
        with the versions the run was made under: this process's for a new run, those it
        recorded when it is saved again (a resume with more iterations)."""
        if Path(config.reward).parent == self.path and Path(config.reward).name.startswith(
            RULES_PREFIX
        ):
            config = dataclasses.replace(config, reward=Path(config.reward).name)
        versions = self.recorded_versions() if self.config_path.is_file() else software_versions()
        recorded = tomli_w.dumps({VERSIONS_TABLE: versions}) if versions else ""
        atomic_write_text(self.config_path, config.to_toml() + "\n" + recorded)

    def recorded_versions(self) -> dict[str, str]:
        """The software the run was made under (``provenance.software_versions``); empty
        for a run written before runs recorded it."""
        data = read_toml_file(self.require().config_path, "run configuration")
        table = data.get(VERSIONS_TABLE, {})
        return {str(k): str(v) for k, v in table.items()} if isinstance(table, dict) else {}

    def version_differences(self, current: dict[str, str] | None = None) -> list[str]:
        """How this process's software (``current``, else read now) differs from the run's,
        one phrase each (empty: the same, so its walks are expected bit for bit)."""
        return version_differences(self.recorded_versions(), current or software_versions())

    def load_checkpoint(self) -> dict[str, np.ndarray]:
        """The checkpoint's arrays (format checked; each part checks its own)."""
        return load_checkpoint(self.agent_path)

    def save_checkpoint(self, arrays: dict[str, np.ndarray]) -> Path:
        """Write ``agent.npz`` atomically."""
        return save_checkpoint(self.agent_path, arrays)

    def load_agent(self) -> tuple[QAgent, TrainConfig]:
        """The trained agent and the configuration its gait walks with: the one it was
        trained with, its command trimmed where the planner chose a trim, in the free
        gait's frame where the planner chose the gait learned there."""
        config = self.load_config()
        agent = make_agent(config)
        arrays = self.load_checkpoint()
        agent.load_state(arrays, str(self.agent_path))
        plan = json.loads(str(arrays[PLAN_KEY])) if PLAN_KEY in arrays else {}
        if trim := plan.get("trim", 0.0):
            config = config.with_command(config.scenario.command.trimmed(trim))
        if frame := plan.get("sim"):
            config = config.with_sim(frame)
        return agent, config

    def planned(self) -> bool:
        """Whether the checkpoint holds a plan (``hexagait.analysis.planner``)."""
        return PLAN_KEY in self.load_checkpoint()

    def converged_at(self) -> int | None:
        """The iteration the run converged at, from its checkpoint (None: not converged)."""
        converged = int(self.load_checkpoint()["converged_at"])
        return None if converged < 0 else converged

    # Metrics -------------------------------------------------------------------

    @contextmanager
    def metrics_log(self) -> Iterator[Callable[[Sequence[object]], None]]:
        """A function that appends one row to ``metrics.csv`` and flushes it to the file."""
        with open(self.metrics_path, "a", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)

            def write(row: Sequence[object]) -> None:
                writer.writerow(row)
                handle.flush()

            yield write

    def truncate_metrics(self, iteration: int, fields: Sequence[str]) -> dict[str, str] | None:
        """Keep the metrics rows up to ``iteration`` (a resumed run writes the rest again).

        The file is rewritten atomically, its header ``fields`` (a missing or
        empty file gets one). Returns the last row kept, or None.
        """
        rows: list[list[str]] = []
        if self.metrics_path.is_file():
            with open(self.metrics_path, newline="", encoding="utf-8") as handle:
                rows = list(csv.reader(handle))[1:]
        kept = [r for r in rows if r and r[0].isdigit() and int(r[0]) <= iteration]
        buffer = io.StringIO()
        csv.writer(buffer).writerows([list(fields), *kept])
        atomic_write_text(self.metrics_path, buffer.getvalue())
        return dict(zip(fields, kept[-1], strict=False)) if kept else None

    def read_metrics(self, columns: Sequence[str]) -> dict[str, np.ndarray]:
        """Numeric columns of ``metrics.csv``."""
        with open(self.metrics_path, newline="", encoding="utf-8") as handle:
            rows = list(csv.DictReader(handle))
        return {c: np.array([float(r[c]) for r in rows]) for c in columns}

    # Evaluation and sweep row ------------------------------------------------------

    def has_evaluation(self) -> bool:
        """Whether ``evaluation.json`` exists."""
        return self.evaluation_path.is_file()

    def load_evaluation(self) -> Evaluation:
        """``evaluation.json``, or a ValueError saying to evaluate first."""
        if not self.has_evaluation():
            raise ValueError(f"{self.path} has no {EVALUATION_FILE}: run hexagait evaluate first")
        return json.loads(self.evaluation_path.read_text(encoding="utf-8"))

    def save_evaluation(self, evaluation: Evaluation) -> Path:
        """Write ``evaluation.json`` atomically."""
        return atomic_write_text(self.evaluation_path, json.dumps(evaluation, indent=2) + "\n")

    def save_plan(self, plan: PlanRecord) -> Path:
        """Write ``plan.json`` atomically."""
        return atomic_write_text(self.plan_path, json.dumps(plan, indent=2) + "\n")

    def load_plan(self) -> PlanRecord | None:
        """The planner's record, None where the run was not planned."""
        if not self.plan_path.is_file():
            return None
        return json.loads(self.plan_path.read_text(encoding="utf-8"))

    def load_sweep_row(self) -> dict[str, Any] | None:
        """The sweep row of a finished task (its evaluation written), else None."""
        if self.sweep_row_path.is_file() and self.has_evaluation():
            return json.loads(self.sweep_row_path.read_text(encoding="utf-8"))
        return None

    def save_sweep_row(self, row: dict[str, Any]) -> Path:
        """Write ``sweep-row.json`` atomically."""
        return atomic_write_text(self.sweep_row_path, json.dumps(row) + "\n")
