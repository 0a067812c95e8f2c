"""How the model's joint angles map to a real robot's servos: the calibration file.

The defaults (``phantomx.toml`` beside this module) describe a Trossen
PhantomX AX on Dynamixel AX-12A servos; a user edits a copy for their own
assembly. Everything about ticks, IDs, signs, offsets and limits is read from
the file, nothing is a constant in code.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from hexagait.robot import names
from hexagait.robot.legs import LEGS
from hexagait.tomlfile import is_finite_number, read_toml_file

DEFAULT_CALIBRATION = "phantomx.toml"
"""The default calibration file, shipped with the package."""

_SERVO_KEYS = (
    "ticks",
    "range_deg",
    "center_tick",
    "speed_unit_rpm",
    "max_speed_register",
    "no_load_speed_rpm",
    "stall_torque_nm",
    "continuous_torque_fraction",
    "speed_margin",
    "max_stall_s",
)
_JOINT_KEYS = ("direction", "zero_deg", "offset_deg", "limits_deg")


@dataclass(frozen=True)
class ServoSpec:
    """The servo model's figures (AX-12A defaults: ROBOTIS e-manual)."""

    model: str
    ticks: int
    range_deg: float
    center_tick: int
    speed_unit_rpm: float
    max_speed_register: int
    no_load_speed_rpm: float
    stall_torque_nm: float
    continuous_torque_fraction: float
    speed_margin: float
    max_stall_s: float
    """Longest time an export may hold a servo at its stall torque: longer, it cannot follow."""

    @property
    def deg_per_tick(self) -> float:
        """Angle of one goal-position tick."""
        return self.range_deg / self.ticks

    @property
    def speed_limit_deg_s(self) -> float:
        """Fastest joint speed an export may ask for: the no-load speed times the margin."""
        return self.no_load_speed_rpm * 6.0 * self.speed_margin

    @property
    def continuous_torque_nm(self) -> float:
        """The most continuous load ROBOTIS advises."""
        return self.stall_torque_nm * self.continuous_torque_fraction


@dataclass(frozen=True)
class Calibration:
    """Per-joint mapping from model angles to servo goal positions, IDs and limits.

    Arrays have one entry per joint in ``names.JOINTS`` order (leg-major).
    """

    servo: ServoSpec
    ids: np.ndarray  # (18,) servo IDs
    side_sign: np.ndarray  # (18,) +1 or -1
    direction: np.ndarray  # (18,)
    zero_deg: np.ndarray  # (18,)
    offset_deg: np.ndarray  # (18,)
    limits_deg: np.ndarray  # (18, 2) on servo_deg
    source: str
    text: str = ""
    """The file as read, so that an export can write the calibration it used."""

    @classmethod
    def load(cls, path: str | Path | None = None) -> Calibration:
        """Read a calibration file (the PhantomX defaults when ``path`` is None)."""
        if path is None:
            with resources.as_file(
                resources.files("hexagait.hardware") / DEFAULT_CALIBRATION
            ) as real:
                return cls.load(real)
        data = read_toml_file(path, "calibration")
        calibration = cls.from_dict(data, str(path))
        text = Path(path).read_bytes().decode("utf-8-sig")
        return dataclasses.replace(calibration, text=text)

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str) -> Calibration:
        """Validate the tables of a calibration file; one sentence names what is wrong."""
        servo = _servo(_table(data, "servo", source), source)
        joints = _table(data, "joints", source)
        legs = _table(data, "legs", source)
        per_part = {
            part: _joint(_table(joints, part, source, "joints."), part, source)
            for part in names.LEG_PARTS
        }
        ids, signs = [], []
        for leg in LEGS:
            table = _table(legs, leg, source, "legs.")
            _refuse_unknown(table, {"ids", "side_sign"}, f"legs.{leg}", source)
            leg_ids = table.get("ids")
            if not (
                isinstance(leg_ids, list)
                and len(leg_ids) == 3
                and all(isinstance(i, int) and 0 <= i <= 253 for i in leg_ids)
            ):
                raise ValueError(f"{source}: legs.{leg}.ids must be three servo IDs in 0..253")
            if table.get("side_sign") not in (1, -1):
                raise ValueError(f"{source}: legs.{leg}.side_sign must be 1 or -1")
            ids += leg_ids
            signs += [table["side_sign"]] * 3
        if len(set(ids)) != len(ids):
            raise ValueError(f"{source}: two joints share a servo ID")
        column = [per_part[part] for _ in LEGS for part in names.LEG_PARTS]
        return cls(
            servo,
            np.array(ids, dtype=np.int64),
            np.array(signs, dtype=float),
            np.array([c["direction"] for c in column]),
            np.array([c["zero_deg"] for c in column]),
            np.array([c["offset_deg"] for c in column]),
            np.array([c["limits_deg"] for c in column]),
            source,
        )

    # Conversions -------------------------------------------------------------

    def servo_deg(self, angles_rad: np.ndarray) -> np.ndarray:
        """Servo angles from centre (before the side's mirror sign) of model angles (..., 18)."""
        return self.direction * (np.degrees(angles_rad) - self.zero_deg) + self.offset_deg

    def model_rad(self, servo_deg: np.ndarray) -> np.ndarray:
        """Model joint angles of servo angles: the inverse of :meth:`servo_deg`."""
        return np.radians(
            (np.asarray(servo_deg) - self.offset_deg) / self.direction + self.zero_deg
        )

    def ticks(self, angles_rad: np.ndarray) -> np.ndarray:
        """Goal positions (rounded to whole ticks) of model angles (..., 18)."""
        raw = self.servo.center_tick + self.side_sign * self.servo_deg(angles_rad) / (
            self.servo.deg_per_tick
        )
        return np.rint(raw).astype(np.int64)

    def angles_rad(self, ticks: np.ndarray) -> np.ndarray:
        """Model joint angles of goal positions (..., 18)."""
        servo = (np.asarray(ticks) - self.servo.center_tick) * self.servo.deg_per_tick
        return self.model_rad(servo * self.side_sign)

    def speed_deg_s(self, register: np.ndarray) -> np.ndarray:
        """Joint speed of moving-speed register values."""
        return np.asarray(register) * self.servo.speed_unit_rpm * 6.0

    def speed_register(self, speed_deg_s: np.ndarray) -> np.ndarray:
        """Moving-speed register values that reach ``speed_deg_s``: rounded up, at least 1.

        0 would mean "no speed control" to the servo, so no frame writes it.
        """
        units = np.ceil(np.asarray(speed_deg_s) / 6.0 / self.servo.speed_unit_rpm - 1e-9)
        return np.clip(units, 1, self.servo.max_speed_register).astype(np.int64)


def _table(data: dict[str, Any], key: str, source: str, prefix: str = "") -> dict[str, Any]:
    value = data.get(key)
    if not isinstance(value, dict):
        raise ValueError(f"{source}: the calibration needs a [{prefix}{key}] table")
    return value


def _number(table: dict[str, Any], key: str, where: str, source: str) -> float:
    value = table.get(key)
    if not is_finite_number(value):
        raise ValueError(f"{source}: {where}.{key} must be a finite number, got {value!r}")
    return float(value)


def _refuse_unknown(table: dict[str, Any], known: set[str], where: str, source: str) -> None:
    unknown = set(table) - known
    if unknown:
        raise ValueError(f"{source}: unknown key {where}.{sorted(unknown)[0]}")


def _servo(table: dict[str, Any], source: str) -> ServoSpec:
    _refuse_unknown(table, {*_SERVO_KEYS, "model"}, "servo", source)
    values = {key: _number(table, key, "servo", source) for key in _SERVO_KEYS}
    for key in ("ticks", "center_tick", "max_speed_register"):
        if not values[key].is_integer():
            raise ValueError(f"{source}: servo.{key} must be a whole number")
    positive = (
        "ticks",
        "range_deg",
        "speed_unit_rpm",
        "no_load_speed_rpm",
        "stall_torque_nm",
        "max_stall_s",
    )
    for key in positive:
        if values[key] <= 0:
            raise ValueError(f"{source}: servo.{key} must be positive")
    for key in ("continuous_torque_fraction", "speed_margin"):
        if not 0 < values[key] <= 1:
            raise ValueError(f"{source}: servo.{key} must be in (0, 1]")
    if not 0 <= values["center_tick"] < values["ticks"]:
        raise ValueError(f"{source}: servo.center_tick must be a goal position")
    return ServoSpec(
        model=str(table.get("model", "servo")),
        ticks=int(values["ticks"]),
        range_deg=values["range_deg"],
        center_tick=int(values["center_tick"]),
        speed_unit_rpm=values["speed_unit_rpm"],
        max_speed_register=int(values["max_speed_register"]),
        no_load_speed_rpm=values["no_load_speed_rpm"],
        stall_torque_nm=values["stall_torque_nm"],
        continuous_torque_fraction=values["continuous_torque_fraction"],
        speed_margin=values["speed_margin"],
        max_stall_s=values["max_stall_s"],
    )


def _joint(table: dict[str, Any], part: str, source: str) -> dict[str, Any]:
    where = f"joints.{part}"
    _refuse_unknown(table, set(_JOINT_KEYS), where, source)
    direction = _number(table, "direction", where, source)
    if direction not in (1.0, -1.0):
        raise ValueError(f"{source}: {where}.direction must be 1 or -1")
    limits = table.get("limits_deg")
    if not (
        isinstance(limits, list)
        and len(limits) == 2
        and all(is_finite_number(v) for v in limits)
        and limits[0] < limits[1]
    ):
        raise ValueError(f"{source}: {where}.limits_deg must be [low, high] degrees, low < high")
    return {
        "direction": direction,
        "zero_deg": _number(table, "zero_deg", where, source),
        "offset_deg": _number(table, "offset_deg", where, source),
        "limits_deg": [float(v) for v in limits],
    }
