"""The robot and its world for a run, described once: the :class:`Scenario`.

A scenario is built once (from the CLI, a configuration file or Python),
validated there, written into ``config.toml``, and passed unchanged to the
simulator, the environments, the agent, the search and the sweeps. It is the
one place that parses a fault: nothing else reads a ``LEG:KIND`` string.

It holds the robot's geometry, its leg faults, its physics variations and
its walking command (``robot.command``: which way "forward" is) and the
ground it walks on (``hexagait.terrain``). New descriptions of the robot and
its world are new fields here, read by whichever layer they concern.

Faults:

- ``stuck``: the leg's joints hold where they are, whatever is commanded;
  ``stuck:L``, ``stuck:F`` and ``stuck:B`` hold it in that leg state's pose
  (lifted, on the ground ahead, behind) from the start.
- ``weak``: its servos give only a fraction of their torque (default 0.2).
- ``missing``: its foot never touches the ground (the leg stays attached, its
  mass too, but it carries nothing).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from hexagait.facts import DEFAULT_WEAK_FRACTION, PHYSICS_RANGES, SENSING_RANGES
from hexagait.robot.codec import DIGIT_WEIGHTS, state_legs_table
from hexagait.robot.command import FORWARD, WalkCommand
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry, LegMount
from hexagait.robot.legs import LEGS, LegState
from hexagait.terrain import Terrain

FAULT_KINDS = ("stuck", "weak", "missing")
STUCK_STATES = {"L": LegState.LIFTED, "F": LegState.FRONT, "B": LegState.BACK}
"""The leg states a leg can be stuck in, by letter."""


@dataclass(frozen=True)
class LegFault:
    """One broken leg; ``fraction`` is a weak leg's share of its servos' torque, ``state``
    the leg state a stuck leg holds (None: where the fault finds it)."""

    leg: str
    kind: str
    fraction: float = DEFAULT_WEAK_FRACTION
    state: LegState | None = None

    def __post_init__(self) -> None:
        if self.leg not in LEGS:
            raise ValueError(f"unknown leg {self.leg!r} in a fault; legs are {', '.join(LEGS)}")
        if self.kind not in FAULT_KINDS:
            raise ValueError(f"unknown fault {self.kind!r}; faults are {', '.join(FAULT_KINDS)}")
        if not 0.0 < self.fraction <= 1.0:
            raise ValueError(f"a weak leg's torque fraction must be in (0, 1], got {self.fraction}")
        if self.kind != "weak" and self.fraction != DEFAULT_WEAK_FRACTION:
            raise ValueError(f"only a weak fault takes a fraction, got {self.leg}:{self.kind}")
        if self.state is not None:
            if self.kind != "stuck":
                raise ValueError(
                    f"only a stuck fault takes a leg state, got {self.leg}:{self.kind}"
                )
            object.__setattr__(self, "state", LegState(self.state))

    @classmethod
    def parse(cls, leg: str, kind: str) -> LegFault:
        """A fault from its leg and ``KIND``, ``weak:FRACTION`` or ``stuck:L|F|B`` text."""
        if "," in kind:
            raise ValueError(
                f"a fault is one LEG:KIND, got {leg}:{kind}; name each broken leg as a fault "
                "of its own (train: --fault L2:missing --fault R2:missing)"
            )
        kind_name, _, fraction = kind.strip().partition(":")
        if kind_name == "stuck" and fraction:
            if fraction.strip().upper() not in STUCK_STATES:
                raise ValueError(
                    f"a stuck leg's state is L, F or B (lifted, front, back), got {leg}:{kind}"
                )
            return cls(leg.strip(), kind_name, state=STUCK_STATES[fraction.strip().upper()])
        if fraction and kind_name != "weak":
            raise ValueError(f"only a weak fault takes a fraction, got {leg}:{kind}")
        try:
            value = float(fraction) if fraction else DEFAULT_WEAK_FRACTION
        except ValueError:
            raise ValueError(
                f"a weak leg's torque fraction must be a number, got {fraction!r}"
            ) from None
        return cls(leg.strip(), kind_name, value)

    @property
    def lifted(self) -> bool:
        """Whether the leg is stuck in the air (it never reaches the ground)."""
        return self.kind == "stuck" and self.state == LegState.LIFTED

    def __str__(self) -> str:
        suffix = (
            f":{self.fraction:g}"
            if self.kind == "weak" and self.fraction != DEFAULT_WEAK_FRACTION
            else ""
        )
        if self.state is not None:
            suffix = f":{'LFB'[self.state]}"
        return f"{self.leg}:{self.kind}{suffix}"


_FACTORS = PHYSICS_RANGES | SENSING_RANGES


@dataclass(frozen=True)
class Physics:
    """How the real robot differs from the model as built (1 and 0: no difference).

    Attributes
    ----------
    friction:
        Scale of every contact's sliding friction.
    mass:
        Scale of the body's mass and inertia (a payload on the plate).
    strength:
        Scale of every servo's torque limit (its speed under load scales with it).
    latency_s:
        Delay between a command and the servos acting on it.
    sensor_noise_n:
        Standard deviation of the noise on each foot's touch reading when the
        state is sensed.
    height_noise_m:
        Standard deviation of the noise on each ground height the robot senses
        at its candidate footholds (``hexagait.sim.ground``).
    """

    friction: float = 1.0
    mass: float = 1.0
    strength: float = 1.0
    latency_s: float = 0.0
    sensor_noise_n: float = 0.0
    height_noise_m: float = 0.0

    def __post_init__(self) -> None:
        for name, span in _FACTORS.items():
            value = getattr(self, name)
            low, high = span.bounds
            if not (isinstance(value, int | float) and low <= value <= high):
                raise ValueError(f"physics {name} must be within {low:g}..{high:g}, got {value!r}")

    @classmethod
    def parse(cls, text: str) -> Physics:
        """Physics from ``"friction=0.7,mass=1.2"`` (unnamed factors keep their nominal value)."""
        values: dict[str, float] = {}
        for item in (part.strip() for part in text.split(",") if part.strip()):
            name, sep, value = item.partition("=")
            name = name.strip()
            if not sep or name not in _FACTORS:
                raise ValueError(
                    f"physics is NAME=VALUE[,NAME=VALUE] with names {', '.join(_FACTORS)}; "
                    f"got {item!r}"
                )
            if name in values:
                raise ValueError(f"physics gives {name} more than once, in {text!r}")
            try:
                values[name] = float(value)
            except ValueError:
                raise ValueError(
                    f"physics {name} must be a number, got {value.strip()!r}"
                ) from None
        return cls(**values)

    @classmethod
    def draw(cls, rng: np.random.Generator, sensing: Physics | None = None) -> Physics:
        """A variation drawn uniformly from every factor's documented range; the ground
        sensing's noise (:data:`SENSING_RANGES`, not drawn) is ``sensing``'s."""
        drawn = cls(**{n: float(rng.uniform(r.low, r.high)) for n, r in PHYSICS_RANGES.items()})
        return drawn if sensing is None else drawn.sensing_as(sensing)

    def sensing_as(self, other: Physics) -> Physics:
        """This physics with ``other``'s ground sensing (:data:`SENSING_RANGES`)."""
        return dataclasses.replace(self, **{n: getattr(other, n) for n in SENSING_RANGES})

    @property
    def nominal(self) -> bool:
        """Whether this is the model as built."""
        return self == Physics()

    def __str__(self) -> str:
        nominal = Physics()
        changed = [
            f"{n}={getattr(self, n):g}" for n in _FACTORS if getattr(self, n) != getattr(nominal, n)
        ]
        return ",".join(changed) or "nominal"


FaultSpec = Mapping[str, str] | Iterable[str | LegFault] | str | None
"""Faults as ``{"L2": "missing"}``, ``["L2:missing", "R1:weak:0.3"]``, LegFaults, or one
text of them joined by commas (``"L2:missing,R2:missing"``, as a sweep's ``--fault`` gives
a robot)."""


def _parse_faults(spec: FaultSpec) -> tuple[LegFault, ...]:
    if not spec:
        return ()
    if isinstance(spec, str):
        spec = [part.strip() for part in spec.split(",") if part.strip()]
    if isinstance(spec, Mapping):
        items = [LegFault.parse(str(leg), str(kind)) for leg, kind in spec.items()]
    else:
        items = [item if isinstance(item, LegFault) else _parse_text(item) for item in spec]
    return tuple(items)


def _parse_text(text: str) -> LegFault:
    leg, sep, kind = str(text).partition(":")
    if not sep:
        raise ValueError(f"a fault is LEG:KIND (e.g. L2:missing), got {text!r}")
    return LegFault.parse(leg, kind)


def _mirror_leg(leg: str) -> str:
    return ("R" if leg[0] == "L" else "L") + leg[1:]


@dataclass(frozen=True)
class Scenario:
    """Everything that describes the robot and its world for a run.

    Attributes
    ----------
    geometry:
        The robot's dimensions, masses and servo figures.
    faults:
        Broken legs, at most one fault a leg, kept in LEGS order. Build with
        :meth:`build` from strings or a mapping.
    physics:
        How the simulated world differs from the model as built (friction,
        payload, servo strength, latency, sensor noise).
    command:
        The way to walk: it shapes the footholds (each leg strokes along it)
        and the reward's progress is measured along it.
    terrain:
        The ground: flat, or a heightfield of a kind, difficulty and seed.
    """

    geometry: HexapodGeometry = DEFAULT_GEOMETRY
    faults: tuple[LegFault, ...] = field(default=())
    physics: Physics = field(default_factory=Physics)
    command: WalkCommand = FORWARD
    terrain: Terrain = field(default_factory=Terrain)

    def __post_init__(self) -> None:
        faults = tuple(self.faults)
        if not all(isinstance(f, LegFault) for f in faults):
            raise ValueError("Scenario.faults holds LegFault objects; use Scenario.build(...)")
        legs = [f.leg for f in faults]
        for leg in legs:
            if legs.count(leg) > 1:
                raise ValueError(f"leg {leg} has two faults; give one")
        off_the_ground = {f.leg for f in faults if f.kind == "missing" or f.lifted}
        if len(off_the_ground) == len(LEGS):
            raise ValueError(
                "every leg is missing or stuck lifted: the robot has no leg to stand on"
            )
        object.__setattr__(self, "faults", tuple(sorted(faults, key=lambda f: LEGS.index(f.leg))))

    @classmethod
    def build(
        cls,
        faults: FaultSpec = None,
        geometry: HexapodGeometry = DEFAULT_GEOMETRY,
        physics: Physics | str | None = None,
        command: WalkCommand | str | None = None,
        terrain: Terrain | str | None = None,
    ) -> Scenario:
        """A scenario from fault strings (``["L2:missing"]``) or ``{"L2": "missing"}``,
        physics as a :class:`Physics` or ``"friction=0.7,mass=1.2"``, a command as a
        :class:`WalkCommand` or its text (``"turn-left"``, ``"heading=45"``), and a
        terrain as a :class:`Terrain` or its text (``"rough:0.4:3"``)."""
        if isinstance(physics, str):
            physics = Physics.parse(physics)
        if isinstance(command, str):
            command = WalkCommand.parse(command)
        if isinstance(terrain, str):
            terrain = Terrain.parse(terrain)
        return cls(
            geometry=geometry,
            faults=_parse_faults(faults),
            physics=physics or Physics(),
            command=command or FORWARD,
            terrain=terrain or Terrain(),
        )

    # What the faults mean ------------------------------------------------------

    def fault(self, leg: str) -> LegFault | None:
        """The fault of one leg, or None when it is healthy."""
        return next((f for f in self.faults if f.leg == leg), None)

    def legs_with(self, kind: str) -> tuple[str, ...]:
        """Legs with a fault of ``kind``, in LEGS order."""
        return tuple(f.leg for f in self.faults if f.kind == kind)

    @property
    def pinned_legs(self) -> dict[int, LegState]:
        """Legs stuck in a given leg state: leg index -> the state it holds."""
        return {
            LEGS.index(f.leg): f.state
            for f in self.faults
            if f.kind == "stuck" and f.state is not None
        }

    def pin(self, states: np.ndarray) -> np.ndarray:
        """Robot states (indices) as the stuck legs make them: each pinned leg in its state."""
        pins = self.pinned_legs
        if not pins:
            return states
        legs = state_legs_table()[states].copy()
        for leg, state in pins.items():
            legs[..., leg] = state
        return legs @ DIGIT_WEIGHTS

    @property
    def fault_strings(self) -> tuple[str, ...]:
        """The faults as ``LEG:KIND`` strings (for files and labels)."""
        return tuple(str(f) for f in self.faults)

    @property
    def left_right_symmetric(self) -> bool:
        """Whether the robot is its own mirror image (each leg's fault on its partner too).

        Only then, and with a command that is its own mirror image (no sideways
        or turning part), does a transition's left-right mirror image happen as well.
        """
        return self.mirrored() == self

    def mirrored(self) -> Scenario:
        """The left-right mirror image of the robot and its command: each fault on its
        partner leg (the ground as it is)."""
        faults = tuple(dataclasses.replace(f, leg=_mirror_leg(f.leg)) for f in self.faults)
        return dataclasses.replace(self, faults=faults, command=self.command.mirrored())

    @property
    def total_mass_kg(self) -> float:
        """The robot's mass with its physics variation (a payload scales the body's)."""
        g = self.geometry
        return g.total_mass_kg + g.body_mass_kg * (self.physics.mass - 1.0)

    def healthy(self) -> Scenario:
        """The same robot and world with no broken leg, and no trim (the correction of a
        broken robot's drag): the reference a broken robot is measured against."""
        return dataclasses.replace(self, faults=(), command=self.command.trimmed(0.0))

    def with_physics(self, physics: Physics) -> Scenario:
        """The same robot in a world of other physics."""
        return dataclasses.replace(self, physics=physics)

    def with_command(self, command: WalkCommand) -> Scenario:
        """The same robot walking another way."""
        return dataclasses.replace(self, command=command)

    def with_terrain(self, terrain: Terrain) -> Scenario:
        """The same robot on other ground."""
        return dataclasses.replace(self, terrain=terrain)

    # config.toml ---------------------------------------------------------------

    def to_dict(self) -> dict[str, object]:
        """Plain tables for ``config.toml`` (flat ground, as before terrains, says nothing)."""
        tables: dict[str, object] = {
            "faults": list(self.fault_strings),
            "geometry": dataclasses.asdict(self.geometry),
            # Noiseless ground sensing (every run before it) says nothing.
            "physics": {
                k: v
                for k, v in dataclasses.asdict(self.physics).items()
                if k in PHYSICS_RANGES or v
            },
            # An untrimmed command at full stride writes its table as before either.
            "command": {
                k: v
                for k, v in dataclasses.asdict(self.command).items()
                if (k, v) not in (("trim", 0.0), ("stride", 1.0))
            },
        }
        if not self.terrain.flat:
            tables["terrain"] = dataclasses.asdict(self.terrain)
        return tables

    @classmethod
    def from_dict(cls, data: Mapping[str, object], source: str = "config") -> Scenario:
        """Read the tables :meth:`to_dict` writes, naming any unknown key."""
        unknown = set(data) - {"faults", "geometry", "physics", "command", "terrain"}
        if unknown:
            raise ValueError(f"{source}: unknown setting scenario.{', '.join(sorted(unknown))}")
        faults = data.get("faults", [])
        if not isinstance(faults, list):
            raise ValueError(f"{source}: scenario.faults must be a list of LEG:KIND strings")
        geometry = _geometry_from_dict(data.get("geometry", {}), source)
        physics = data.get("physics", {})
        if not isinstance(physics, Mapping) or set(physics) - set(_FACTORS):
            raise ValueError(f"{source}: scenario.physics is a table of {', '.join(_FACTORS)}")
        command = data.get("command", {})  # absent in runs made before commands
        if not isinstance(command, Mapping) or set(command) - {"vx", "vy", "yaw", "trim", "stride"}:
            raise ValueError(
                f"{source}: scenario.command is a table of vx, vy, yaw, trim and stride"
            )
        terrain = data.get("terrain", {})  # absent on flat ground
        if not isinstance(terrain, Mapping) or set(terrain) - {"kind", "difficulty", "seed"}:
            raise ValueError(f"{source}: scenario.terrain is a table of kind, difficulty, seed")
        try:
            return cls.build(
                faults,
                geometry,
                Physics(**physics),
                WalkCommand(**command) if command else None,
                Terrain(**terrain) if terrain else None,
            )
        except ValueError as exc:
            raise ValueError(f"{source}: scenario.{exc}") from None


def _geometry_from_dict(data: object, source: str) -> HexapodGeometry:
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: scenario.geometry must be a table")
    names = {f.name for f in dataclasses.fields(HexapodGeometry)}
    unknown = set(data) - names
    if unknown:
        raise ValueError(f"{source}: unknown setting scenario.geometry.{sorted(unknown)[0]}")
    values = dict(data)
    try:
        if "mounts" in values:
            values["mounts"] = tuple(LegMount(**m) for m in values["mounts"])  # type: ignore[union-attr]
        for name in ("coxa_range_deg", "femur_range_deg", "tibia_range_deg"):
            if name in values:
                values[name] = tuple(values[name])  # type: ignore[arg-type]
        return HexapodGeometry(**values)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        named = str(exc).split(" ", 1)[0].split(".", 1)[0] in names  # a field's sentence
        raise ValueError(f"{source}: scenario.geometry{'.' if named else ': '}{exc}") from None
