"""Training parameters, the presets, and ``config.toml``."""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

import tomli_w

from hexagait.atomic import atomic_write_text
from hexagait.fields import Field, check_fields, check_table
from hexagait.learning.groups import (
    GROUP_OF,
    GROUPS,
    MAX_ITERATIONS,
    CurriculumConfig,
    EvaluationConfig,
    LearningConfig,
)
from hexagait.learning.planning import PlannerConfig
from hexagait.learning.spaces import SPACES
from hexagait.reward.choice import check_reward
from hexagait.robot.command import WalkCommand
from hexagait.scenario import Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.terrain import Terrain
from hexagait.tomlfile import read_toml_file

TABLES = ("train", *GROUPS, "sim", "scenario", "planner")
"""The tables of a configuration file, as ``config.toml`` writes them."""

VERSIONS_TABLE = "versions"
"""The table of a run's ``config.toml`` that records the software it was made under
(``hexagait.provenance``); read as a note, never as a setting."""

MAX_ROBOTS = 4096
"""Robots one run simulates together, at most (about 300 MB of trajectories a step)."""


@dataclass(frozen=True)
class TrainConfig:
    """Everything a training run depends on; saved as the run's ``config.toml``.

    The run's own settings are ``config.toml``'s ``[train]`` table; the rest
    come in groups, each a table of its own. A grouped setting can be given by
    its flat name (:meth:`of`, ``--set alpha=0.3``, a file written before the
    groups), which says its group (``hexagait.learning.groups.GROUP_OF``).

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
    seed:
        Seeds exploration, tie-breaking and nothing else (the physics is deterministic).
    learning:
        How the table learns: exploration, Eq. 4's rates, optimism, mirror
        images, Dyna-Q, neighbour optimism, Kalman filtering (``[learning]``).
    curriculum:
        What the robots train on besides the scenario from s0: episodes, drawn
        physics, terrain tiles, a warm start (``[curriculum]``).
    evaluation:
        When the greedy gait is measured, checkpoints written and learning
        counted converged (``[evaluation]``).
    planner:
        What the run does once learned, and the numbers the planner and its
        search decide by (``hexagait.learning.planning.PlannerConfig``: its
        ``kind`` is ``search``, ``none`` or ``auto``; ``[planner]``).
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
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 0
    learning: LearningConfig = field(default_factory=LearningConfig)
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    evaluation: EvaluationConfig = field(default_factory=EvaluationConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    scenario: Scenario = field(default_factory=Scenario)
    sim: SimConfig = field(default_factory=SimConfig)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.robots > MAX_ROBOTS:
            raise ValueError(
                f"robots must be at most {MAX_ROBOTS:,}, got {self.robots:,} (a robot's "
                "transition trajectory takes about 70 KB: 100,000 robots took 7.2 GB)"
            )
        if self.space not in SPACES:
            raise ValueError(f"unknown space {self.space!r}; one of {', '.join(SPACES)}")
        check_reward(self.reward)

    @classmethod
    def of(cls, **settings: object) -> TrainConfig:
        """A configuration from settings by their flat names: a grouped one (``alpha``)
        goes into its group, laid over the group given whole (``learning=...``) or its
        defaults; the others are the run's own."""
        own = {k: v for k, v in settings.items() if k not in GROUP_OF}
        for table, kind in GROUPS.items():
            flat = {k: v for k, v in settings.items() if GROUP_OF.get(k) == table}
            if flat:
                own[table] = dataclasses.replace(own.get(table, kind()), **flat)
        return cls(**own)  # type: ignore[arg-type]

    def replaced(self, **settings: object) -> TrainConfig:
        """The same configuration with some settings changed, by their flat names."""
        own = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return TrainConfig.of(**(own | settings))

    @property
    def planner_used(self) -> str:
        """The planner this run uses: ``auto`` is the search where a leg is broken."""
        if self.planner.kind == "auto":
            return "search" if self.scenario.faults else "none"
        return self.planner.kind

    def in_free_frame(self) -> TrainConfig:
        """The same training in the free gait's frame (:data:`FREE_FRAME_SIM` and
        :data:`FREE_FRAME_REWARD`), the learner alone: what ``PlannerConfig.free_frame``
        learns beside a run."""
        framed = self.with_sim(FREE_FRAME_SIM)
        return dataclasses.replace(
            framed, preset="free", reward=FREE_FRAME_REWARD, planner=PlannerConfig()
        )

    def with_sim(self, settings: Mapping[str, object]) -> TrainConfig:
        """The same training with some simulator settings changed (``{"state": ...}``)."""
        return dataclasses.replace(self, sim=dataclasses.replace(self.sim, **settings))

    def with_scenario(self, scenario: Scenario) -> TrainConfig:
        """The same training of another robot or world."""
        return dataclasses.replace(self, scenario=scenario)

    def with_command(self, command: WalkCommand) -> TrainConfig:
        """The same training walking another command (a trim, say)."""
        return self.with_scenario(self.scenario.with_command(command))

    def to_toml(self) -> str:
        """The configuration as TOML: the run's own settings in ``[train]``, then each group,
        the simulator, the scenario and the planner in tables of their own."""
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        tables: dict[str, object] = {"train": data}
        tables |= {table: dataclasses.asdict(data.pop(table)) for table in GROUPS}
        sim = {k: v for k, v in dataclasses.asdict(data.pop("sim")).items() if v is not None}
        tables |= {"sim": sim, "scenario": data.pop("scenario").to_dict()}
        tables["planner"] = data.pop("planner").to_dict()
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

    @classmethod
    def from_dict(cls, data: dict[str, object], source: str = "config") -> TrainConfig:
        """Build from the ``train``, ``sim``, ``scenario`` and ``planner`` tables, checking
        the keys."""
        train, sim = settings_from_dict(data, source)
        planner = PlannerConfig.from_dict(train.pop("planner", {}))  # type: ignore[arg-type]
        return cls.of(**train, sim=SimConfig(**sim), planner=planner)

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
        A grouped setting is named flat, here and in ``sets`` (``alpha=0.3``) as in a
        file's ``[train]``, or in its group's table (``learning.alpha=0.3``).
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
        scenario = _scenario_given(base.scenario, faults, physics, command, terrain)
        if scenario != base.scenario:
            chosen["scenario"] = scenario
        return base.replaced(**chosen)


def _scenario_given(
    scenario: Scenario,
    faults: list[str] | None,
    physics: str | None,
    command: str | None,
    terrain: str | None,
) -> Scenario:
    """``scenario`` with the broken legs, physics, command and ground that are given as
    text (the flags'); its geometry stays."""
    if faults is not None:
        scenario = dataclasses.replace(scenario, faults=Scenario.build(faults).faults)
    if physics is not None:
        scenario = scenario.with_physics(Physics.parse(physics))
    if command is not None:
        scenario = scenario.with_command(WalkCommand.parse(command))
    if terrain is not None:
        scenario = scenario.with_terrain(Terrain.parse(terrain))
    return scenario


def settings_from_sets(sets: Sequence[str]) -> dict[str, object]:
    """``KEY=VALUE`` texts as the tables of a configuration file: ``alpha=0.3`` (a
    ``[train]`` key, which is the ``[learning]`` group's), ``sim.move_s=0.25``,
    ``scenario.geometry.stroke_m=0.05``. A value is read as TOML (``true``, ``0.25``,
    ``[1, 2]``, ``"text"``), else as text; the schema checks it as it checks a file's. A
    key given twice is refused."""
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
    if base.learning.epsilon_decay_iterations == 0:
        settings["epsilon_end"] = epsilon
    return settings


def _read_toml(path: str | Path) -> dict[str, object]:
    return read_toml_file(path, "configuration")


def settings_from_dict(
    data: dict[str, object], source: str = "config"
) -> tuple[dict[str, object], dict[str, object]]:
    """The training settings (the scenario among them) and the simulator settings of a file.

    Unknown tables and keys are an error naming them; a run's ``[versions]`` is
    not a setting, and is passed over. The groups' tables (``[learning]``,
    ``[curriculum]``, ``[evaluation]``) come back as flat settings, as a file
    written before them gives them in ``[train]``. A ``faults`` key in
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
    nested = {"sim", "scenario", "planner", *GROUPS} & set(train)
    if nested:
        raise ValueError(f"{source}: unknown setting {sorted(nested)[0]} (it is a table)")
    try:
        check_table(TrainConfig, {k: v for k, v in train.items() if k not in GROUP_OF})
        train |= _grouped_settings(data, train)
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


def _grouped_settings(data: dict[str, object], train: dict[str, object]) -> dict[str, object]:
    """The groups' settings of a file, flat: those its ``[train]`` names (checked under
    their flat names) and its groups' tables (under ``table.name``); one given in both is
    refused."""
    flat: dict[str, object] = {}
    for table, kind in GROUPS.items():
        check_table(kind, {k: v for k, v in train.items() if GROUP_OF.get(k) == table})
        given = data.get(table, {})
        check_table(kind, given, f"{table}.")  # type: ignore[arg-type]
        twice = sorted(set(given) & set(train))  # type: ignore[arg-type]
        if twice:
            raise ValueError(f"{twice[0]} is given in [train] and in [{table}]")
        flat |= given  # type: ignore[arg-type]
    return flat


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
        # A broken robot: the search, and a learner in the free gait's frame beside it.
        "planner": PlannerConfig(kind="auto", free_frame=True),
    },
}
FREE_FRAME_REWARD = "straight"
FREE_FRAME_SIM = {"state": "commanded", "footholds": "masked"}
"""The free gait's frame: the target last commanded as the state (it holds the pose the
sensed state loses: the body sagging on five legs, a foot over a hollow), landing feet
placed off sensed holes or held up where every foothold is one, and the straight rules
(a broken robot's fastest cycles turn): its reward and the simulator's settings."""
# The free preset: the default's levers in the free gait's frame; the learner alone.
PRESETS["free"] = PRESETS["default"] | {
    "preset": "free",
    "reward": FREE_FRAME_REWARD,
    "planner": PlannerConfig(),
    "sim": SimConfig(**FREE_FRAME_SIM),
}


def preset_config(name: str, **overrides: object) -> TrainConfig:
    """A preset with some settings changed (those given as None keep the preset's; a
    ``planner`` given as text is the planner's kind, its numbers the preset's; a group
    given whole, ``learning=LearningConfig(...)``, replaces the preset's)."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; one of {', '.join(PRESETS)}")
    given = {k: v for k, v in overrides.items() if v is not None}
    preset = {k: v for k, v in PRESETS[name].items() if GROUP_OF.get(k) not in given}
    settings = {**preset, **given}
    if isinstance(kind := settings.get("planner"), str):
        planner = PRESETS[name].get("planner", PlannerConfig())
        assert isinstance(planner, PlannerConfig)
        settings["planner"] = dataclasses.replace(planner, kind=kind)
    return TrainConfig.of(**settings)
