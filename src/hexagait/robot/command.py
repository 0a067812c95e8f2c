"""The walking command: which way the body should move, as ROS's ``cmd_vel`` says it.

A command is a body twist direction ``(vx, vy, yaw)`` in the body frame:
``vx`` forward, ``vy`` to the left, ``yaw`` counter-clockwise. Only its
direction matters (the speed is what the gait makes of it). ``yaw`` is
scaled by the turn radius, the farthest neutral foot's distance from the
body's centre, so that ``(0, 0, 1)`` moves that foot as far as ``(1, 0, 0)``
moves every foot.

The command shapes the footholds, not the states: FRONT and BACK stay "on
the ground, ahead of neutral" and "behind it", but ahead now means along the
leg's stroke vector, the body's translation plus its rotation about the
centre at that foot (:func:`stroke_vectors`). Straight ahead, ``(1, 0, 0)``,
gives the paper's footholds exactly.

A command may carry a ``trim``: a turn added to the footholds and not to the
goal, as a radio-controlled model's steering trim. A broken robot that drags
to one side walks straight with strokes shaped to turn against the drag,
while its progress, speed and heading drift are still measured against the
command itself (``hexagait.analysis.planner`` picks a trim where its fastest
gait turns).

A command may also carry a ``stride``: the share of the full stroke its
footholds keep, as a ``cmd_vel``'s speed is a share of the robot's top speed.
The path follower shortens its strides to stop on a waypoint rather than
stride past it; 1, the default, is the geometry's stroke.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hexagait.robot.geometry import HexapodGeometry

_NAMED: dict[str, tuple[float, float, float]] = {
    "forward": (1.0, 0.0, 0.0),
    "backward": (-1.0, 0.0, 0.0),
    "left": (0.0, 1.0, 0.0),
    "right": (0.0, -1.0, 0.0),
    "forward-left": (math.sqrt(0.5), math.sqrt(0.5), 0.0),
    "forward-right": (math.sqrt(0.5), -math.sqrt(0.5), 0.0),
    "backward-left": (-math.sqrt(0.5), math.sqrt(0.5), 0.0),
    "backward-right": (-math.sqrt(0.5), -math.sqrt(0.5), 0.0),
    "turn-left": (0.0, 0.0, 1.0),
    "turn-right": (0.0, 0.0, -1.0),
    "arc-left": (1.0, 0.0, 0.5),
    "arc-right": (1.0, 0.0, -0.5),
}
COMMAND_NAMES = tuple(_NAMED)
"""The gait library's commands, by name."""


@dataclass(frozen=True)
class WalkCommand:
    """A body twist direction: forward ``vx``, leftward ``vy``, counter-clockwise ``yaw``;
    ``trim`` turns the footholds only (the goal stays ``(vx, vy, yaw)``); ``stride`` is
    the share of the full stroke the footholds keep."""

    vx: float = 1.0
    vy: float = 0.0
    yaw: float = 0.0
    trim: float = 0.0
    stride: float = 1.0

    def __post_init__(self) -> None:
        values = (self.vx, self.vy, self.yaw)
        if not all(math.isfinite(v) for v in (*values, self.trim, self.stride)):
            raise ValueError(
                f"a walking command must be finite, got {(*values, self.trim, self.stride)}"
            )
        if not any(values):
            raise ValueError("a walking command needs a direction: vx, vy and yaw are all 0")
        if not -1.0 <= self.trim <= 1.0:
            raise ValueError(f"a walking command's trim must be in [-1, 1], got {self.trim}")
        if not 0.0 < self.stride <= 1.0:
            raise ValueError(f"a walking command's stride must be in (0, 1], got {self.stride}")

    @classmethod
    def parse(cls, text: str) -> WalkCommand:
        """A command from a name (``forward``, ``turn-left``, ...), ``heading=DEG[,turn=T]``
        or ``vx=..,vy=..,yaw=..`` (missing terms 0), each with an optional ``,trim=T`` and
        ``,stride=S``."""
        parts = [part.strip() for part in text.split(",") if part.strip()]
        named = parts[0] if parts and parts[0] in _NAMED else None
        terms: dict[str, float] = {}
        for item in parts[1:] if named else parts:
            key, sep, value = item.partition("=")
            key = key.strip()
            extras = ("trim", "stride")
            allowed = extras if named else ("vx", "vy", "yaw", "heading", "turn", *extras)
            if not sep or key not in allowed:
                raise ValueError(
                    f"unknown walking command {text.strip()!r}: give a name "
                    f"({', '.join(COMMAND_NAMES)}), heading=DEG[,turn=T] or vx=..,vy=..,yaw=.., "
                    "each with an optional ,trim=T and ,stride=S"
                )
            if key in terms:
                raise ValueError(f"walking command {text.strip()!r} gives {key} more than once")
            try:
                terms[key] = float(value)
            except ValueError:
                raise ValueError(f"walking command {key} must be a number, got {value!r}") from None
            if not math.isfinite(terms[key]):
                raise ValueError(f"walking command {key} must be a finite number, got {value!r}")
        trim = terms.pop("trim", 0.0)
        stride = terms.pop("stride", 1.0)
        if named:
            command = cls(*_NAMED[named])
        elif "heading" in terms or "turn" in terms:
            if {"vx", "vy", "yaw"} & terms.keys():
                raise ValueError("give a walking command as heading/turn or as vx/vy/yaw, not both")
            command = cls.from_heading(terms.get("heading", 0.0), terms.get("turn", 0.0))
        else:
            command = cls(terms.get("vx", 0.0), terms.get("vy", 0.0), terms.get("yaw", 0.0))
        return command.trimmed(trim).strided(stride)

    def trimmed(self, trim: float) -> WalkCommand:
        """The same goal with footholds turned by ``trim`` (replacing any trim it had)."""
        return WalkCommand(self.vx, self.vy, self.yaw, trim, self.stride)

    def strided(self, stride: float) -> WalkCommand:
        """The same goal with footholds ``stride`` of the full stroke apart (replacing any
        stride it had)."""
        return WalkCommand(self.vx, self.vy, self.yaw, self.trim, stride)

    @classmethod
    def from_heading(cls, heading_deg: float, turn: float = 0.0) -> WalkCommand:
        """Translation along ``heading_deg`` (counter-clockwise from forward) mixed with a
        turn ``turn`` in [-1, 1] (1: turning left in place)."""
        if not -1.0 <= turn <= 1.0:
            raise ValueError(f"turn must be in [-1, 1], got {turn}")
        if heading_deg == 0.0 and turn == 0.0:
            return cls()
        share = 1.0 - abs(turn)
        heading = math.radians(heading_deg)
        return cls(share * math.cos(heading), share * math.sin(heading), turn)

    @property
    def name(self) -> str | None:
        """The command's library name, if it has one (untrimmed, at full stride)."""
        for name, values in _NAMED.items():
            if values == (self.vx, self.vy, self.yaw) and not self.trim and self.stride == 1.0:
                return name
        return None

    @property
    def translates(self) -> bool:
        """The body should move, not only turn."""
        return self.vx != 0.0 or self.vy != 0.0

    @property
    def heading_deg(self) -> float:
        """Direction of the translation, counter-clockwise from forward (0 when none)."""
        return math.degrees(math.atan2(self.vy, self.vx)) if self.translates else 0.0

    def mirrored(self) -> WalkCommand:
        """The left-right mirror image: sideways and turning (the trim too) reversed (0
        stays 0, not -0.0, so that L1's mirror image writes as R1 does)."""
        return WalkCommand(self.vx, -self.vy + 0.0, -self.yaw + 0.0, -self.trim + 0.0, self.stride)

    def reversed(self) -> WalkCommand:
        """The command walked backward: every stroke reversed."""
        return WalkCommand(-self.vx, -self.vy, -self.yaw, -self.trim, self.stride)

    def twist(self, geometry: HexapodGeometry) -> np.ndarray:
        """Unit twist ``(vx, vy, turn_radius * yaw)`` in metric units, shape (3,):
        the direction that progress is measured along."""
        vector = np.array([self.vx, self.vy, self.yaw * turn_radius_m(geometry)])
        return vector / np.linalg.norm(vector)

    def __str__(self) -> str:
        if self.name:
            return self.name
        vx, vy, yaw, trim = (
            0.0 if abs(v) < 1e-12 else v + 0.0 for v in (self.vx, self.vy, self.yaw, self.trim)
        )
        goal = (
            WalkCommand(self.vx, self.vy, self.yaw).name or f"vx={vx:.6g},vy={vy:.6g},yaw={yaw:.6g}"
        )
        text = f"{goal},trim={trim:.6g}" if self.trim else goal
        return f"{text},stride={self.stride:.6g}" if self.stride != 1.0 else text


FORWARD = WalkCommand()


@dataclass(frozen=True)
class CommandRange:
    """Walking commands drawn per episode: a heading and a turn, each uniform in its range
    and rounded to its step (so that the footholds a run builds stay a few dozen tables).

    ``CommandRange.parse("heading=-90..90,turn=-0.2..0.2")``; a single value is a range
    of one.
    """

    heading_deg: tuple[float, float] = (-180.0, 180.0)
    turn: tuple[float, float] = (0.0, 0.0)
    heading_step_deg: float = 15.0
    turn_step: float = 0.1

    def __post_init__(self) -> None:
        for name, (low, high) in (("heading_deg", self.heading_deg), ("turn", self.turn)):
            if not (math.isfinite(low) and math.isfinite(high) and low <= high):
                raise ValueError(f"command range {name} must be low <= high, got {low}..{high}")
        if not -1.0 <= self.turn[0] <= self.turn[1] <= 1.0:
            raise ValueError(f"command range turn must be within [-1, 1], got {self.turn}")
        if not (self.heading_step_deg > 0 and self.turn_step > 0):
            raise ValueError("command range steps must be positive")

    @classmethod
    def parse(cls, text: str) -> CommandRange:
        """A range from ``heading=LOW..HIGH[,turn=LOW..HIGH]`` (degrees; turn shares)."""
        given: dict[str, tuple[float, float]] = {}
        for item in filter(None, (part.strip() for part in text.split(","))):
            key, sep, value = item.partition("=")
            key = {"heading": "heading_deg"}.get(key.strip(), key.strip())
            if not sep or key not in ("heading_deg", "turn"):
                raise ValueError(
                    f"unknown command range {text!r}: give heading=LOW..HIGH[,turn=LOW..HIGH]"
                )
            low, _, high = value.partition("..")
            try:
                given[key] = (float(low), float(high or low))
            except ValueError:
                raise ValueError(f"command range {key} must be numbers, got {value!r}") from None
        return cls(**given)

    def draw(self, rng: np.random.Generator) -> WalkCommand:
        """One command from the range."""
        heading = _rounded(rng.uniform(*self.heading_deg), self.heading_step_deg, self.heading_deg)
        turn = _rounded(rng.uniform(*self.turn), self.turn_step, self.turn)
        if turn in (-1.0, 1.0):
            return WalkCommand(0.0, 0.0, turn)
        return WalkCommand.from_heading(heading, turn)


def _rounded(value: float, step: float, bounds: tuple[float, float]) -> float:
    """``value`` on the nearest multiple of ``step`` within ``bounds`` (or a bound itself)."""
    low, high = bounds
    rounded = step * round(value / step)
    if rounded < low - 1e-12 or rounded > high + 1e-12:
        return low if abs(value - low) <= abs(value - high) else high
    return float(rounded) + 0.0


def turn_radius_m(geometry: HexapodGeometry) -> float:
    """Distance of the farthest neutral foot from the body's centre: the radius a
    command's ``yaw`` is measured at."""
    return float(np.max(np.hypot(*geometry.neutral_feet_m()[:, :2].T)))


def stroke_vectors(geometry: HexapodGeometry, command: WalkCommand = FORWARD) -> np.ndarray:
    """Each leg's stroke direction, body frame, shape (6, 2), the longest of unit length.

    The ground moves under a stance foot against the body's twist: a foot at
    ``p`` sees the body move by ``v + yaw * z x p``. FRONT lies half a stroke
    along this vector from the neutral point and BACK half a stroke against it. The
    command's trim adds to its yaw here, and only here.
    """
    feet = geometry.neutral_feet_m()[:, :2]
    yaw = command.yaw + command.trim
    rate = yaw / turn_radius_m(geometry) if yaw else 0.0
    vectors = np.empty((len(feet), 2))
    vectors[:, 0] = command.vx - rate * feet[:, 1]
    vectors[:, 1] = command.vy + rate * feet[:, 0]
    longest = float(np.max(np.hypot(vectors[:, 0], vectors[:, 1])))
    return vectors / longest
