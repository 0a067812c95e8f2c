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
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, Field, ValidationError, create_model

from hexagait.fields import STRICT, first_error, sentence
from hexagait.robot import names
from hexagait.robot.legs import LEGS
from hexagait.tomlfile import read_toml_file

DEFAULT_CALIBRATION = "phantomx.toml"
"""The default calibration file, shipped with the package."""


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
        try:
            table = _CalibrationFile.model_validate(data)
        except ValidationError as exc:
            raise ValueError(f"{source}: {sentence(first_error(exc), unknown='key')}") from None
        legs = [getattr(table.legs, leg) for leg in LEGS]
        ids = [i for leg in legs for i in leg.ids]
        if len(set(ids)) != len(ids):
            raise ValueError(f"{source}: two joints share a servo ID")
        servo = table.servo
        if not servo.center_tick < servo.ticks:
            raise ValueError(f"{source}: servo.center_tick must be a goal position")
        for part in names.LEG_PARTS:
            joint = getattr(table.joints, part)
            if joint.direction not in (1.0, -1.0):
                raise ValueError(f"{source}: joints.{part}.direction must be 1 or -1")
            low, high = joint.limits_deg
            if not low < high:
                raise ValueError(
                    f"{source}: joints.{part}.limits_deg must be [low, high] degrees, low < high"
                )
        column = [getattr(table.joints, part) for _ in LEGS for part in names.LEG_PARTS]
        return cls(
            ServoSpec(**servo.model_dump()),
            np.array(ids, dtype=np.int64),
            np.array([leg.side_sign for leg in legs for _ in names.LEG_PARTS], dtype=float),
            np.array([c.direction for c in column], dtype=float),
            np.array([c.zero_deg for c in column], dtype=float),
            np.array([c.offset_deg for c in column], dtype=float),
            np.array([c.limits_deg for c in column], dtype=float),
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


# The file's schema (pydantic, strict: a number is a TOML number, unknown keys refused).


class _Servo(BaseModel):
    model_config = STRICT
    model: str = "servo"
    ticks: Annotated[int, Field(gt=0)]
    range_deg: Annotated[float, Field(gt=0.0)]
    center_tick: Annotated[int, Field(ge=0)]
    speed_unit_rpm: Annotated[float, Field(gt=0.0)]
    max_speed_register: Annotated[int, Field(ge=1)]
    no_load_speed_rpm: Annotated[float, Field(gt=0.0)]
    stall_torque_nm: Annotated[float, Field(gt=0.0)]
    continuous_torque_fraction: Annotated[float, Field(gt=0.0, le=1.0)]
    speed_margin: Annotated[float, Field(gt=0.0, le=1.0)]
    max_stall_s: Annotated[float, Field(gt=0.0)]


class _Joint(BaseModel):
    model_config = STRICT
    direction: float
    zero_deg: float
    offset_deg: float
    limits_deg: Annotated[list[float], Field(min_length=2, max_length=2)]


ServoId = Annotated[int, Field(ge=0, le=253)]


class _Leg(BaseModel):
    model_config = STRICT
    ids: Annotated[list[ServoId], Field(min_length=3, max_length=3)]
    side_sign: Literal[1, -1]


_Joints = create_model(
    "_Joints", __config__=STRICT, **{part: (_Joint, ...) for part in names.LEG_PARTS}
)
_Legs = create_model("_Legs", __config__=STRICT, **{leg: (_Leg, ...) for leg in LEGS})


class _CalibrationFile(BaseModel):
    model_config = STRICT
    servo: _Servo
    joints: _Joints  # type: ignore[valid-type]
    legs: _Legs  # type: ignore[valid-type]
