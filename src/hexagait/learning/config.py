"""Training parameters, the presets, and ``config.toml``."""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

import tomli_w

from hexagait.atomic import atomic_write_text
from hexagait.fields import Field, check_fields, check_table
from hexagait.learning.agent import KalmanSettings
from hexagait.learning.planning import PlannerConfig
from hexagait.learning.spaces import SPACES
from hexagait.reward.choice import check_reward
from hexagait.robot.command import WalkCommand
from hexagait.scenario import Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.terrain import Terrain, TerrainCurriculum
from hexagait.tomlfile import read_toml_file

TABLES = ("train", "sim", "scenario", "planner")
"""The tables of a configuration file, as ``config.toml`` writes them."""

VERSIONS_TABLE = "versions"
"""The table of a run's ``config.toml`` that records the software it was made under
(``hexagait.provenance``); read as a note, never as a setting."""

MAX_ROBOTS = 4096
"""Robots one run simulates together, at most (about 300 MB of trajectories a step)."""

MAX_ITERATIONS = 10_000_000
"""The longest run: about 14 hours on two cores at the default's 200 iterations a second
(the paper's convergence takes 150,000)."""

MAX_EVAL_TRANSITIONS = 10_000
"""The longest greedy evaluation, in transitions (about a minute of simulation each time)."""


@dataclass(frozen=True)
class TrainConfig:
    """Everything a training run depends on; saved as the run's ``config.toml``.

    Attributes
    ----------
    preset:
        Name of the preset the run started from (``paper``, ``default`` or ``free``).
    iterations:
        Budget of iterations; one iteration is one transition of one robot
        (so that counts compare with the paper's).
    robots:
        Robots sharing the table, simulated together.
    space:
        State-action space (``hexagait.learning.spaces.SPACES``).
    reward:
        A reward kind (``hexagait.reward.REWARD_KINDS``) or a rule file's path.
    epsilon_start, epsilon_end, epsilon_decay_iterations:
        Exploration: linear decay from start to end; decay 0 keeps it at start.
    alpha, gamma:
        Learning rate and discount of Eq. 4.
    seed:
        Seeds exploration, tie-breaking and nothing else (the physics is deterministic).
    initial_q:
        Initial value of every allowed pair (optimism explores).
    mirror:
        Learn each transition's left-right mirror image too (only while the
        faults leave the robot left-right symmetric).
    planning_sweeps:
        Dyna-Q sweeps over the learned model after each step (0: plain Q-learning).
    neighbour_optimism:
        How far above ``initial_q`` an untried pair next to a good one is raised,
        so that exploration follows what it found (0: off;
        ``hexagait.learning.agent``).
    kalman, kalman_noise_var, kalman_drift_var, kalman_prior_var:
        Kalman-filtered Q-learning in place of Eq. 4's fixed alpha, and its
        variances (``hexagait.learning.agent.KalmanSettings``).
    planner:
        What the run does once learned, and the numbers the planner and its
        search decide by (``hexagait.learning.planning.PlannerConfig``: its
        ``kind`` is ``search``, ``none`` or ``auto``); ``config.toml``'s
        ``[planner]`` table.
    warm_start:
        A run directory whose Q table this run starts from, read when the run
        starts (a curriculum step: flat ground first, then terrain); empty:
        the preset's initial values.
    horizon:
        Transitions after which a robot is reset to s0 (0: only on a fall or divergence).
    randomize_physics:
        Domain randomisation: every robot's physics is drawn anew from the
        documented ranges (``hexagait.scenario.PHYSICS_RANGES``) at each
        episode start (see ``horizon``).
    terrain_curriculum:
        Kinds of ground (``rough,gaps``, or ``all``) each robot trains on, a
        tile of its own at a level of its own, moving up as it walks
        (``hexagait.terrain.TerrainCurriculum``; needs a ``horizon``); empty:
        the scenario's ground for every robot. The greedy evaluations walk
        the scenario's ground.
    eval_every:
        Iterations between greedy-gait evaluations and metrics rows.
    checkpoint_every:
        Iterations between checkpoints (a multiple of ``eval_every``).
    eval_transitions:
        Transitions of each greedy-gait evaluation, from s0.
    patience:
        Convergence: evaluations in a row with the same greedy cycle...
    convergence_tol:
        ...whose pairs' Q values moved by less than this between evaluations.
    stop_on_convergence:
        End the run once converged.
    scenario:
        The robot and its world: geometry and broken legs (``hexagait.scenario``).
    sim:
        The simulator's configuration.
    """

    preset: str = "default"
    iterations: Annotated[int, Field(ge=1, le=MAX_ITERATIONS)] = 50_000
    robots: Annotated[int, Field(ge=1)] = 64
    space: str = "reduced"
    reward: str = "fuzzy"
    epsilon_start: Annotated[float, Field(ge=0.0, le=1.0)] = 0.2
    epsilon_end: Annotated[float, Field(ge=0.0, le=1.0)] = 0.2
    epsilon_decay_iterations: Annotated[int, Field(ge=0, le=MAX_ITERATIONS)] = 0
    alpha: Annotated[float, Field(gt=0.0, le=1.0)] = 0.1
    gamma: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.9
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 0
    initial_q: float = 0.0
    mirror: bool = False
    planning_sweeps: Annotated[int, Field(ge=0, le=100)] = 0
    neighbour_optimism: Annotated[float, Field(ge=0.0)] = 0.0
    kalman: bool = False
    kalman_noise_var: Annotated[float, Field(gt=0.0)] = KalmanSettings.noise_var
    kalman_drift_var: Annotated[float, Field(gt=0.0)] = KalmanSettings.drift_var
    kalman_prior_var: Annotated[float, Field(gt=0.0)] = KalmanSettings.prior_var
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    warm_start: str = ""
    horizon: Annotated[int, Field(ge=0, le=MAX_ITERATIONS)] = 0
    randomize_physics: bool = False
    terrain_curriculum: str = ""
    eval_every: Annotated[int, Field(ge=1, le=MAX_ITERATIONS)] = 2048
    checkpoint_every: Annotated[int, Field(ge=1, le=MAX_ITERATIONS)] = 8192
    eval_transitions: Annotated[int, Field(ge=8, le=MAX_EVAL_TRANSITIONS)] = 24
    patience: Annotated[int, Field(ge=1, le=1000)] = 4
    convergence_tol: Annotated[float, Field(ge=0.0)] = 0.05
    stop_on_convergence: bool = True
    scenario: Scenario = field(default_factory=Scenario)
    sim: SimConfig = field(default_factory=SimConfig)

    def __post_init__(self) -> None:
        check_fields(self)
        checks = [
            (
                self.robots <= MAX_ROBOTS,
                f"robots must be at most {MAX_ROBOTS:,}, got {self.robots:,} (a robot's "
                "transition trajectory takes about 70 KB: 100,000 robots took 7.2 GB)",
            ),
            (self.space in SPACES, f"unknown space {self.space!r}; one of {', '.join(SPACES)}"),
            (
                not self.terrain_curriculum or self.horizon > 0,
                "a terrain curriculum moves robots between levels at episode ends: give the "
                "run a horizon (the default preset's is 40; [train] horizon in a --config)",
            ),
            (
                self.checkpoint_every >= self.eval_every
                and self.checkpoint_every % self.eval_every == 0,
                "checkpoint_every must be a multiple of eval_every",
            ),
        ]
        for ok, message in checks:
            if not ok:
                raise ValueError(message)
        if self.terrain_curriculum:
            TerrainCurriculum.parse(self.terrain_curriculum)
        check_reward(self.reward)

    @property
    def planner_used(self) -> str:
        """The planner this run uses: ``auto`` is the search where a leg is broken."""
        if self.planner.kind == "auto":
            return "search" if self.scenario.faults else "none"
        return self.planner.kind

    def with_scenario(self, scenario: Scenario) -> TrainConfig:
        """The same training of another robot or world."""
        return dataclasses.replace(self, scenario=scenario)

    def with_command(self, command: WalkCommand) -> TrainConfig:
        """The same training walking another command (a trim, say)."""
        return self.with_scenario(self.scenario.with_command(command))

    def to_toml(self) -> str:
        """The configuration as TOML: training, the simulator, the scenario and the planner
        in their tables."""
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        sim = {k: v for k, v in dataclasses.asdict(data.pop("sim")).items() if v is not None}
        scenario = data.pop("scenario").to_dict()
        planner = data.pop("planner").to_dict()
        tables = {"train": data, "sim": sim, "scenario": scenario, "planner": planner}
        return tomli_w.dumps(tables)

    def save(self, path: str | Path) -> None:
        """Write ``config.toml`` atomically."""
        atomic_write_text(path, self.to_toml())

    @classmethod
    def load(cls, path: str | Path) -> TrainConfig:
        """Read a ``config.toml`` (unknown keys are an error naming them)."""
        return cls.from_dict(_read_toml(path), source=str(path))

    @classmethod
    def loads(cls, text: str, source: str = "config") -> TrainConfig:
        """Parse the TOML text of a configuration."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{source}: cannot read the configuration ({exc})") from None
        return cls.from_dict(data, source=source)

    @property
    def curriculum(self) -> TerrainCurriculum | None:
        """The terrain curriculum the robots train on, if any."""
        return TerrainCurriculum.parse(self.terrain_curriculum) if self.terrain_curriculum else None

    @classmethod
    def from_dict(cls, data: dict[str, object], source: str = "config") -> TrainConfig:
        """Build from the ``train``, ``sim``, ``scenario`` and ``planner`` tables, checking
        the keys."""
        train, sim = settings_from_dict(data, source)
        planner = PlannerConfig.from_dict(train.pop("planner", {}))  # type: ignore[arg-type]
        return cls(**train, sim=SimConfig(**sim), planner=planner)  # type: ignore[arg-type]

    @classmethod
    def resolve(
        cls,
        preset: str | None = None,
        file: str | Path | None = None,
        faults: list[str] | None = None,
        physics: str | None = None,
        command: str | None = None,
        terrain: str | None = None,
        sets: Sequence[str] = (),
        **overrides: object,
    ) -> TrainConfig:
        """A run's configuration: a preset, then the keys a file gives and the ``sets``
        (``"sim.move_s=0.25"``: any key of the file's tables, :func:`settings_from_sets`),
        then the flags.

        The preset is ``preset``, else the one the file names, else ``default``.
        ``faults`` replace the scenario's broken legs and ``physics``
        (``"friction=0.7,mass=1.2"``) its physics, ``command`` (``"turn-left"``,
        ``"heading=45"``) its walking command, ``terrain`` (``"rough:0.4"``) its
        ground; its geometry stays.
        ``overrides`` of None are not given; ``epsilon`` sets the starting
        exploration rate, and the end rate too where the preset does not decay it.
        """
        given: dict[str, object] = {}
        sim: dict[str, object] = {}
        data = merged(_read_toml(file) if file is not None else {}, settings_from_sets(sets))
        source = " and ".join(
            [*([str(file)] if file is not None else []), *(["--set"] * bool(sets))]
        )
        if data:
            given, sim = settings_from_dict(data, source)
        named = given.pop("preset", None)
        if preset is not None and named is not None and named != preset:
            raise ValueError(f"{source} gives a {named!r} configuration, not {preset!r}")
        planner_table = given.pop("planner", {})
        base = preset_config(str(preset or named or "default"), **given)
        chosen = {k: v for k, v in overrides.items() if v is not None}
        if isinstance(chosen.get("warm_start"), Path):
            chosen["warm_start"] = str(chosen["warm_start"])
        kind = chosen.pop("planner", None)
        if planner_table or kind is not None:
            table = merged(base.planner.to_dict(), planner_table)  # type: ignore[arg-type]
            chosen["planner"] = PlannerConfig.from_dict(table | ({"kind": kind} if kind else {}))
        epsilon = chosen.pop("epsilon", None)
        if epsilon is not None:
            chosen.update(epsilon_settings(base, float(epsilon)))  # type: ignore[arg-type]
        if sim:
            chosen["sim"] = SimConfig(**{**dataclasses.asdict(base.sim), **sim})
        scenario = base.scenario
        if faults is not None:
            scenario = dataclasses.replace(scenario, faults=Scenario.build(faults).faults)
        if physics is not None:
            scenario = scenario.with_physics(Physics.parse(physics))
        if command is not None:
            scenario = scenario.with_command(WalkCommand.parse(command))
        if terrain is not None:
            scenario = scenario.with_terrain(Terrain.parse(terrain))
        if scenario != base.scenario:
            chosen["scenario"] = scenario
        return dataclasses.replace(base, **chosen)


def settings_from_sets(sets: Sequence[str]) -> dict[str, object]:
    """``KEY=VALUE`` texts as the tables of a configuration file: ``alpha=0.3`` (a
    ``[train]`` key), ``sim.move_s=0.25``, ``scenario.geometry.stroke_m=0.05``. A value
    is read as TOML (``true``, ``0.25``, ``[1, 2]``, ``"text"``), else as text; the
    schema checks it as it checks a file's. A key given twice is refused."""
    tables: dict[str, object] = {}
    for item in sets:
        key, sep, text = item.partition("=")
        path = [part.strip() for part in key.split(".")]
        if not sep or not all(path):
            raise ValueError(f"--set takes KEY=VALUE, as sim.move_s=0.25, got {item!r}")
        if path[0] not in TABLES or path == ["planner"]:  # planner=KIND: its kind
            path = ["train", *path]
        try:
            value = tomllib.loads(f"value = {text.strip()}")["value"]
        except tomllib.TOMLDecodeError:
            value = text.strip()
        table = tables
        for part in path[:-1]:
            inner = table.setdefault(part, {})
            if not isinstance(inner, dict):
                raise ValueError(f"--set gives {'.'.join(path[:-1])} as a value and as a table")
            table = inner
        if path[-1] in table:
            raise ValueError(f"--set gives {'.'.join(path)} more than once")
        table[path[-1]] = value
    return tables


def merged(base: dict[str, object], over: dict[str, object]) -> dict[str, object]:
    """``base``'s tables with ``over``'s keys laid over them, table by table."""
    out = dict(base)
    for key, value in over.items():
        below = out.get(key)
        both = isinstance(below, dict) and isinstance(value, dict)
        out[key] = merged(below, value) if both else value  # type: ignore[arg-type]
    return out


def epsilon_settings(base: TrainConfig, epsilon: float) -> dict[str, float]:
    """The settings that make ``epsilon`` a configuration's exploration rate: the start
    rate, and the end rate too where the configuration does not decay it."""
    settings = {"epsilon_start": epsilon}
    if base.epsilon_decay_iterations == 0:
        settings["epsilon_end"] = epsilon
    return settings


def _read_toml(path: str | Path) -> dict[str, object]:
    return read_toml_file(path, "configuration")


def settings_from_dict(
    data: dict[str, object], source: str = "config"
) -> tuple[dict[str, object], dict[str, object]]:
    """The training settings (the scenario among them) and the simulator settings of a file.

    Unknown tables and keys are an error naming them; a run's ``[versions]`` is
    not a setting, and is passed over. A ``faults`` key in
    ``[train]`` (files written before the scenario table) is read as the
    scenario's faults.
    """
    unknown_tables = set(data) - {*TABLES, VERSIONS_TABLE}
    if unknown_tables:
        raise ValueError(f"{source}: unknown table {', '.join(sorted(unknown_tables))}")
    for name in TABLES:
        if not isinstance(data.get(name, {}), dict):
            raise ValueError(f"{source}: {name} is a table of settings, got {data[name]!r}")
    train = dict(data.get("train", {}))  # type: ignore[call-overload]
    sim = dict(data.get("sim", {}))  # type: ignore[call-overload]
    scenario = dict(data.get("scenario", {}))  # type: ignore[call-overload]
    planner = dict(data.get("planner", {}))  # type: ignore[call-overload]
    if "faults" in train:
        scenario.setdefault("faults", train.pop("faults"))
    if isinstance(train.get("planner"), str):  # files before the [planner] table
        planner.setdefault("kind", train.pop("planner"))
    nested = {"sim", "scenario", "planner"} & set(train)
    if nested:
        raise ValueError(f"{source}: unknown setting {sorted(nested)[0]} (it is a table)")
    try:
        check_table(TrainConfig, train)
        check_table(SimConfig, sim, "sim.")
        if planner:
            PlannerConfig.from_dict(planner)
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None
    if "scenario" in data or scenario:
        train["scenario"] = Scenario.from_dict(scenario, source)
    if planner:
        train["planner"] = planner  # a table: laid over the preset's (TrainConfig.resolve)
    return train, sim


PRESETS: dict[str, dict[str, object]] = {
    # The paper's setting, literally: the full space, constant epsilon 0.2, the
    # fuzzy reward, 150,000 iterations, plain Q-learning.
    "paper": {
        "preset": "paper",
        "iterations": 150_000,
        "space": "full",
        "epsilon_start": 0.2,
        "epsilon_end": 0.2,
        "alpha": 0.1,
        "gamma": 0.9,
        "stop_on_convergence": False,
    },
    # The fastest configuration measured to learn a gait at least as fast as
    # the tripod (docs/results.md): the reduced space, optimistic values,
    # mirror symmetry, Dyna-Q planning, and a reset to s0 every 40 transitions
    # so that standing up is learned as well as walking.
    "default": {
        "preset": "default",
        "iterations": 50_000,
        "space": "reduced",
        "epsilon_start": 0.2,
        "epsilon_end": 0.0,
        "epsilon_decay_iterations": 20_000,
        "alpha": 0.5,
        "gamma": 0.9,
        "initial_q": 2.0,
        "mirror": True,
        "planning_sweeps": 1,
        "horizon": 40,
        "planner": PlannerConfig(kind="auto"),
    },
}
# The free gait's frame: the default's levers, with the target last commanded as the
# state (it holds the pose the sensed state loses: the body sagging on five legs, a foot
# over a hollow), landing feet placed off sensed holes or held up where every foothold
# is one, and the straight rules (a broken robot's fastest cycles turn). The learner
# alone, no planner.
PRESETS["free"] = PRESETS["default"] | {
    "preset": "free",
    "reward": "straight",
    "planner": PlannerConfig(),
    "sim": SimConfig(state="commanded", footholds="masked"),
}


def preset_config(name: str, **overrides: object) -> TrainConfig:
    """A preset with some settings changed (those given as None keep the preset's; a
    ``planner`` given as text is the planner's kind, its numbers the preset's)."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; one of {', '.join(PRESETS)}")
    settings = {**PRESETS[name], **{k: v for k, v in overrides.items() if v is not None}}
    if isinstance(kind := settings.get("planner"), str):
        planner = PRESETS[name].get("planner", PlannerConfig())
        assert isinstance(planner, PlannerConfig)
        settings["planner"] = dataclasses.replace(planner, kind=kind)
    return TrainConfig(**settings)  # type: ignore[arg-type]
