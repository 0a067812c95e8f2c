"""Leg faults: a leg that is stuck, weak or missing. Sensing reports what really happens.

- ``stuck``: the leg's joints hold where they are, whatever is commanded.
- ``weak``: its servos give only a fraction of their torque (default 0.2).
- ``missing``: its foot never touches the ground (the leg stays attached, its
  mass too, but it carries nothing).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from hexagait.robot import names
from hexagait.robot.legs import LEGS

FAULT_KINDS = ("stuck", "weak", "missing")
DEFAULT_WEAK_FRACTION = 0.2


@dataclass(frozen=True)
class LegFault:
    """One leg's fault; ``fraction`` is the weak servos' share of their torque."""

    kind: str
    fraction: float = DEFAULT_WEAK_FRACTION

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ValueError(f"unknown fault {self.kind!r}; faults are {', '.join(FAULT_KINDS)}")
        if not 0.0 < self.fraction <= 1.0:
            raise ValueError(f"a weak leg's torque fraction must be in (0, 1], got {self.fraction}")


def parse_faults(spec: Mapping[str, str] | Iterable[str] | None) -> dict[str, LegFault]:
    """Faults from ``{"L2": "missing"}`` or CLI strings ``["L2:missing", "R1:weak:0.3"]``."""
    if not spec:
        return {}
    items = spec.items() if isinstance(spec, Mapping) else [_split(text) for text in spec]
    faults: dict[str, LegFault] = {}
    for leg, kind in items:
        if leg not in LEGS:
            raise ValueError(f"unknown leg {leg!r} in a fault; legs are {', '.join(LEGS)}")
        if leg in faults:
            raise ValueError(f"leg {leg} has two faults; give one")
        kind_name, _, fraction = str(kind).partition(":")
        try:
            value = float(fraction) if fraction else DEFAULT_WEAK_FRACTION
        except ValueError:
            raise ValueError(
                f"a weak leg's torque fraction must be a number, got {fraction!r}"
            ) from None
        if fraction and kind_name != "weak":
            raise ValueError(f"only a weak fault takes a fraction, got {leg}:{kind}")
        faults[leg] = LegFault(kind_name, value)
    return faults


def _split(text: str) -> tuple[str, str]:
    leg, sep, kind = text.partition(":")
    if not sep:
        raise ValueError(f"a fault is LEG:KIND (e.g. L2:missing), got {text!r}")
    return leg.strip(), kind.strip()


def left_right_symmetric(faults: Mapping[str, LegFault]) -> bool:
    """Whether the faults leave the robot its own mirror image (each leg's fault on its partner).

    Only then does a transition's left-right mirror image happen as well.
    """
    partner = {leg: ("R" if leg[0] == "L" else "L") + leg[1:] for leg in LEGS}
    return {partner[leg]: fault for leg, fault in faults.items()} == dict(faults)


def fault_strings(faults: Mapping[str, LegFault]) -> list[str]:
    """Faults back as ``LEG:KIND`` strings (for config files and labels)."""
    out = []
    for leg, fault in sorted(faults.items(), key=lambda item: LEGS.index(item[0])):
        suffix = (
            f":{fault.fraction:g}"
            if fault.kind == "weak" and fault.fraction != DEFAULT_WEAK_FRACTION
            else ""
        )
        out.append(f"{leg}:{fault.kind}{suffix}")
    return out


def apply_faults(model: mujoco.MjModel, faults: Mapping[str, LegFault]) -> None:
    """Weaken servos and take feet off the ground in ``model`` (stuck legs act through controls)."""
    for leg, fault in faults.items():
        if fault.kind == "weak":
            for part in names.LEG_PARTS:
                actuator = model.actuator(names.joint(leg, part)).id
                model.actuator_forcerange[actuator] *= fault.fraction
        elif fault.kind == "missing":
            geom = model.geom(names.foot_geom(leg)).id
            model.geom_contype[geom] = 0
            model.geom_conaffinity[geom] = 0


def stuck_columns(faults: Mapping[str, LegFault]) -> np.ndarray:
    """Control columns (of the 18) of the stuck legs' joints."""
    return np.array(
        [
            3 * LEGS.index(leg) + j
            for leg, f in faults.items()
            if f.kind == "stuck"
            for j in range(3)
        ],
        dtype=np.int64,
    )
