"""The schema of every configuration: declared types and ranges, held by pydantic.

A configuration file is TOML, whose strings, booleans and numbers are told
apart, but a dataclass takes whatever it is given: ``mirror = "false"`` would
be truthy, ``robots = "many"`` would fail deep inside a comparison. Each
configuration (a frozen dataclass used across the package) declares its
fields' types, with their ranges as ``Annotated[int, Field(ge=1)]``, and
checks them here with pydantic in strict mode: no truthiness (a boolean is a
boolean), whole numbers where an int, finite numbers where a float, unknown
keys refused. A wrong value is one sentence naming the field, its allowed
values and what was given.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import numbers
import operator
import types
import typing
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pydantic
from pydantic import ConfigDict, Field, GetPydanticSchema, ValidationError
from pydantic_core import ErrorDetails, core_schema

__all__ = [
    "IS_INSTANCE",
    "Field",
    "check_arguments",
    "check_count",
    "check_fields",
    "check_table",
    "first_error",
    "seed_list",
    "sentence",
]

STRICT = ConfigDict(strict=True, allow_inf_nan=False, extra="forbid", arbitrary_types_allowed=True)
"""Validation without coercion: what a file or a caller gives is what the field declares."""

_KIND = {
    "bool_type": "true or false (a boolean, not a string or number)",
    "int_type": "a whole number",
    "float_type": "a finite number",
    "finite_number": "a finite number",
    "string_type": "text",
    "list_type": "a list",
    "dict_type": "a table",
    "model_type": "a table",
}
_BOUND = {
    "greater_than_equal": ("at least", "ge"),
    "greater_than": ("more than", "gt"),
    "less_than_equal": ("at most", "le"),
    "less_than": ("below", "lt"),
    "too_short": ("a list of at least {} items", "min_length"),
    "too_long": ("a list of at most {} items", "max_length"),
}


IS_INSTANCE = GetPydanticSchema(lambda kind, _handler: core_schema.is_instance_schema(kind))
"""``Annotated[Scenario, IS_INSTANCE]``: a field holding an object of its type, checked to be
one and nothing more (the object validates itself when it is made)."""


def _number(value: object) -> str:
    return f"{value:,}" if isinstance(value, int) and abs(value) >= 10_000 else repr(value)


def sentence(error: ErrorDetails, where: str = "", unknown: str = "setting") -> str:
    """One pydantic error as a sentence: the field, what it must be, what was given (an
    unknown key is an ``unknown setting``, or another noun)."""
    name = where + ".".join(str(part) for part in error["loc"])
    kind, ctx = error["type"], error.get("ctx") or {}
    if kind == "extra_forbidden":
        return f"unknown {unknown} {name}"
    if kind == "missing":
        return f"{name} is missing"
    if kind in _BOUND:
        phrase, key = _BOUND[kind]
        bound = ctx.get(key)
        must = phrase.format(bound) if "{}" in phrase else f"{phrase} {_number(bound)}"
    elif kind == "is_instance_of":
        must = f"a {ctx.get('class', 'object')}"
    else:
        told = error["msg"].removeprefix("Input should be ")
        must = _KIND.get(kind, told[:1].lower() + told[1:])
    return f"{name} must be {must}, got {_number(error['input'])}"


def first_error(exc: ValidationError) -> ErrorDetails:
    """The error to tell: an unknown key first (a misspelt key is also a missing one)."""
    errors = exc.errors()
    return next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])


def _plain(value: object) -> object:
    """Numpy's scalars as the Python values they hold (a seed drawn by numpy is a seed)."""
    return value.item() if isinstance(value, np.generic) else value


def _held(hint: Any) -> Any:
    """A hint as the schema checks it: an object of a dataclass (a scenario, a simulator
    configuration) by its type alone, since it checked itself when it was made; an object
    of a protocol (a reward function) not at all, since no isinstance can tell it."""
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return typing.Annotated[hint, IS_INSTANCE]
    if getattr(hint, "_is_protocol", False):
        return Any
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        return functools.reduce(operator.or_, [_held(arm) for arm in typing.get_args(hint)])
    return hint


@functools.lru_cache(maxsize=256)
def _schema(cls: type) -> type[pydantic.BaseModel]:
    """A pydantic model of dataclass ``cls``'s fields, types and defaults."""
    hints = typing.get_type_hints(cls, include_extras=True)
    fields: dict[str, Any] = {}
    for field in dataclasses.fields(cls):
        if field.default is not dataclasses.MISSING:
            default: Any = field.default
        elif field.default_factory is not dataclasses.MISSING:
            default = Field(default_factory=field.default_factory)
        else:
            default = ...
        fields[field.name] = (_held(hints[field.name]), default)
    return pydantic.create_model(f"{cls.__name__}Schema", __config__=STRICT, **fields)


@functools.lru_cache(maxsize=256)
def _call_schema(function: Callable[..., Any]) -> type[pydantic.BaseModel]:
    """A pydantic model of a function's keyword parameters, their types and defaults."""
    hints = typing.get_type_hints(function, include_extras=True)
    fields: dict[str, Any] = {}
    for name, parameter in inspect.signature(function).parameters.items():
        if name in hints and name != "return":
            default = ... if parameter.default is inspect.Parameter.empty else parameter.default
            fields[name] = (_held(hints[name]), default)
    return pydantic.create_model(f"{function.__qualname__}Schema", __config__=STRICT, **fields)


def check_arguments(function: Callable[..., Any], arguments: Mapping[str, object]) -> None:
    """Raise a ValueError (one sentence) where an argument of ``function`` is outside its
    declared type and range (an environment's keyword arguments, given by ``gymnasium.make``
    or a caller, are checked as a configuration file is)."""
    try:
        _call_schema(function).model_validate({k: _plain(v) for k, v in arguments.items()})
    except ValidationError as exc:
        raise ValueError(sentence(first_error(exc), unknown="keyword argument")) from None


def check_table(cls: type, table: Mapping[str, object], where: str = "") -> None:
    """Raise a ValueError (one sentence) where a table of settings for dataclass ``cls`` has
    an unknown key or a value outside its field's type and range; ``where`` prefixes names."""
    try:
        _schema(cls).model_validate({key: _plain(value) for key, value in table.items()})
    except ValidationError as exc:
        raise ValueError(sentence(first_error(exc), where)) from None


def check_fields(config: Any) -> None:
    """Raise a ValueError (one sentence) where a field of dataclass ``config`` is outside its
    declared type and range."""
    check_table(type(config), {f.name: getattr(config, f.name) for f in dataclasses.fields(config)})


def check_count(name: str, value: object, most: int, why: str, least: int = 1) -> None:
    """Raise a ValueError unless ``value`` is a whole number from ``least`` to ``most``; the
    refusal names the bound and ``why`` it is there (the memory or the wait it keeps)."""
    whole = isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)
    if not (whole and least <= value <= most):  # type: ignore[operator]
        raise ValueError(
            f"{name} must be a whole number from {least:,} to {most:,} ({why}), got {value!r}"
        )


def seed_list(text: str, parameter: str = "seeds", most: int | None = None) -> list[int]:
    """Seeds given as ``0,1,2``: whole numbers of at least 0, at least one, each once (a
    seed given twice would be one run counted twice), and at most ``most`` of them."""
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
    if most is not None and len(seeds) > most:
        raise ValueError(f"{parameter} gives {len(seeds)} seeds; at most {most} are run at once")
    return seeds
