"""``agent.npz``: one self-describing, atomically written, byte-reproducible checkpoint.

It holds the agent (q, visits, mask, iteration, generator state, Dyna model),
the robots' physics so that a resumed run continues exactly where it stopped,
the trainer's convergence state, and a format version with the library version.
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np

import hexagait
from hexagait.atomic import atomic_write
from hexagait.states import N_STATES

FORMAT_VERSION = 1
_FIXED_TIME = (1980, 1, 1, 0, 0, 0)  # zip entries carry no wall-clock time: same run, same bytes

AGENT_SHAPES: dict[str, tuple[int, ...]] = {
    "q": (N_STATES, N_STATES),
    "visits": (N_STATES, N_STATES),
    "mask": (N_STATES, N_STATES),
    "iteration": (),
    "generator_state": (),
    "model_reward_sum": (N_STATES, N_STATES),
    "model_count": (N_STATES, N_STATES),
    "model_next": (N_STATES, N_STATES),
    "model_terminal": (N_STATES, N_STATES),
}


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


def load_checkpoint(path: str | Path, robots: int | None = None) -> dict[str, np.ndarray]:
    """Read and check a checkpoint; a ValueError names what is wrong or differs."""
    path = Path(path)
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
    missing = sorted(set(AGENT_SHAPES) - arrays.keys())
    if missing:
        raise ValueError(f"{path}: checkpoint lacks {', '.join(missing)}")
    for name, shape in AGENT_SHAPES.items():
        if arrays[name].shape != shape:
            raise ValueError(f"{path}: {name} has shape {arrays[name].shape}, expected {shape}")
    if robots is not None and "robot_physics" in arrays and len(arrays["robot_physics"]) != robots:
        raise ValueError(
            f"{path}: checkpoint has {len(arrays['robot_physics'])} robots, the run has {robots}"
        )
    try:
        json.loads(str(arrays["generator_state"]))
    except json.JSONDecodeError:
        raise ValueError(f"{path}: generator_state is not readable") from None
    return arrays
