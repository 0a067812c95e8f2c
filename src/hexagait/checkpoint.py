"""``agent.npz``: one self-describing, atomically written, byte-reproducible checkpoint.

The file format only: a flat set of named arrays, a format version and the
library version. Each component of a run saves and checks its own arrays
(``state_arrays`` / ``load_state``): the agent (``q``, ``visits``, ``mask``,
``iteration``, generator state, Dyna model), the simulator (``robot_*``), the
environment's counters, the convergence monitor. Their names are unique
across components, so the file stays flat and readable with ``np.load``.
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Protocol

import numpy as np

import hexagait
from hexagait.atomic import atomic_write

FORMAT_VERSION = 1
_FIXED_TIME = (1980, 1, 1, 0, 0, 0)  # zip entries carry no wall-clock time: same run, same bytes


class Checkpointed(Protocol):
    """A component that saves and restores its own part of a checkpoint."""

    def state_arrays(self) -> dict[str, np.ndarray]:
        """Its state as named arrays."""
        ...

    def load_state(self, arrays: Mapping[str, np.ndarray], source: str = "checkpoint") -> None:
        """Check its arrays in ``arrays`` (a ValueError names what differs), then take them."""
        ...


def gather(parts: list[Checkpointed]) -> dict[str, np.ndarray]:
    """The arrays of every part, refusing two parts that use the same name."""
    arrays: dict[str, np.ndarray] = {}
    for part in parts:
        own = part.state_arrays()
        clash = arrays.keys() & own.keys()
        if clash:
            raise ValueError(f"two checkpoint parts both save {', '.join(sorted(clash))}")
        arrays.update(own)
    return arrays


def check_arrays(
    arrays: Mapping[str, np.ndarray],
    shapes: Mapping[str, tuple[int, ...] | None],
    source: str = "checkpoint",
) -> None:
    """Refuse missing arrays or shapes that differ (None: any shape), naming both sides."""
    missing = sorted(set(shapes) - arrays.keys())
    if missing:
        raise ValueError(f"{source}: checkpoint lacks {', '.join(missing)}")
    for name, shape in shapes.items():
        if shape is not None and arrays[name].shape != shape:
            raise ValueError(f"{source}: {name} has shape {arrays[name].shape}, expected {shape}")


def save_checkpoint(path: str | Path, arrays: dict[str, np.ndarray]) -> Path:
    """Write ``arrays`` plus format and library versions to ``path`` (temporary file, rename).

    Written by hand with ``zipfile`` rather than ``np.savez``, which stamps each
    entry with the current time and so never writes the same bytes twice.
    """
    payload = dict(arrays)
    payload["format_version"] = np.array(FORMAT_VERSION)
    payload["hexagait_version"] = np.array(hexagait.__version__)
    buffer = io.BytesIO()
    # Level 1: most of the size gain of deflate at a fraction of its time (saved mid-training).
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name in sorted(payload):
            array_bytes = io.BytesIO()
            np.lib.format.write_array(array_bytes, np.asarray(payload[name]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_FIXED_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, array_bytes.getvalue(), compresslevel=1)
    return atomic_write(path, lambda handle: handle.write(buffer.getvalue()))


_ZIP_MAGIC = b"PK\x03\x04"
"""The first bytes of an .npz archive (a zip file)."""


def load_checkpoint(path: str | Path) -> dict[str, np.ndarray]:
    """Read a checkpoint and check its format; each part checks its own arrays on restore."""
    path = Path(path)
    try:
        with open(path, "rb") as handle:
            is_archive = handle.read(4) == _ZIP_MAGIC
    except FileNotFoundError:
        raise ValueError(f"{path}: no checkpoint there") from None
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the checkpoint ({exc.strerror})") from None
    if not is_archive:
        raise ValueError(f"{path}: not a checkpoint (hexagait writes them as .npz archives)")
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {name: archive[name] for name in archive.files}
    except FileNotFoundError:
        raise ValueError(f"{path}: no checkpoint there") from None
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as exc:
        raise ValueError(f"{path}: corrupt or truncated checkpoint ({exc})") from None
    version = arrays.get("format_version")
    if version is None or int(version) != FORMAT_VERSION:
        raise ValueError(
            f"{path}: checkpoint format {None if version is None else int(version)}, "
            f"this hexagait reads format {FORMAT_VERSION}"
        )
    return arrays
