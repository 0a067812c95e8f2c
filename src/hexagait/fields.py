"""The types a configuration's fields declare, held to: no truthiness, no NaN.

A configuration file is TOML, whose strings, booleans and numbers are told
apart, but a dataclass takes whatever it is given: ``mirror = "false"`` would
be truthy, ``robots = "many"`` would fail deep inside a comparison. Each
configuration checks its fields here first, so that a wrong type is one
sentence naming the field. (A validation library would do this too; these
configurations are frozen dataclasses used across the package, and a check of
their declared types is all they need.)
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import types
import typing
from typing import Any

import numpy as np


def _kinds(hint: Any) -> tuple[set[type], bool]:
    """The plain types a field's hint allows, and whether it allows None."""
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        kinds: set[type] = set()
        optional = False
        for arm in typing.get_args(hint):
            if arm is type(None):
                optional = True
            else:
                kinds |= _kinds(arm)[0]
        return kinds, optional
    return ({hint} if isinstance(hint, type) else set()), False


def _problem(value: object, kinds: set[type]) -> str | None:
    """What is wrong with ``value`` for a field of ``kinds`` (None: nothing)."""
    is_bool = isinstance(value, bool | np.bool_)
    if bool in kinds and is_bool:
        return None
    if int in kinds and isinstance(value, numbers.Integral) and not is_bool:
        return None
    if float in kinds and isinstance(value, numbers.Real) and not is_bool:
        return None if math.isfinite(float(value)) else "a finite number"
    if str in kinds and isinstance(value, str):
        return None
    if not kinds & {bool, int, float, str}:
        return None  # a nested configuration or another object: its own checks hold it
    if bool in kinds:
        return "true or false (a boolean, not a string or number)"
    if int in kinds:
        return "a whole number"
    if float in kinds:
        return "a finite number"
    return "text"


def check_field_types(config: Any) -> None:
    """Raise a ValueError naming the first field of dataclass ``config`` whose value is not
    of its declared type: booleans only where a field is a bool, whole numbers where an int,
    finite numbers where a float (an int counts), strings where a str."""
    hints = typing.get_type_hints(type(config))
    for field in dataclasses.fields(config):
        value = getattr(config, field.name)
        kinds, optional = _kinds(hints[field.name])
        if value is None and optional:
            continue
        problem = _problem(value, kinds)
        if problem is not None:
            raise ValueError(f"{field.name} must be {problem}, got {value!r}")


def seed_list(text: str, parameter: str = "seeds") -> list[int]:
    """Seeds given as ``0,1,2``: whole numbers of at least 0, at least one, each once (a
    seed given twice would be one run counted twice)."""
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise ValueError(f"{parameter} needs at least one seed, got {text!r}")
    try:
        seeds = [int(item) for item in items]
    except ValueError:
        raise ValueError(
            f"{parameter} takes whole numbers separated by commas, got {text!r}"
        ) from None
    if min(seeds) < 0:
        raise ValueError(f"{parameter} must be at least 0, got {min(seeds)}")
    repeated = sorted({seed for seed in seeds if seeds.count(seed) > 1})
    if repeated:
        raise ValueError(f"{parameter} gives seed {repeated[0]} more than once")
    return seeds
