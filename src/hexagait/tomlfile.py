"""Read a text or TOML file a user gave: one sentence naming the file for anything wrong."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

MAX_BYTES = 1_000_000
"""Larger files are refused: a rule base or configuration is a few kilobytes."""


def read_text_file(path: str | Path, what: str, max_bytes: int = MAX_BYTES) -> str:
    """The UTF-8 text of ``path`` (a byte-order mark is allowed); ``what`` names it in errors.

    Every error is a ValueError naming the file: unreadable, too large, or not
    UTF-8 text.
    """
    try:
        with open(path, "rb") as handle:
            data = handle.read(max_bytes + 1)
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the {what} ({exc.strerror})") from None
    if len(data) > max_bytes:
        raise ValueError(f"{path}: the {what} is over {max_bytes:,} bytes; is it the right file?")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(
            f"{path}: the {what} is not UTF-8 text (byte {exc.start} is {data[exc.start]:#04x})"
        ) from None


def read_toml_file(path: str | Path, what: str, max_bytes: int = MAX_BYTES) -> dict[str, Any]:
    """Parse ``path`` as UTF-8 TOML (:func:`read_text_file`); malformed TOML is a ValueError
    naming the file too."""
    text = read_text_file(path, what, max_bytes)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: malformed TOML in the {what}: {exc}") from None


def is_finite_number(value: object) -> bool:
    """A TOML number (not a boolean) that is neither NaN nor infinite."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
