"""Output folders written as one unit: a reader finds the old set of files or the new one.

An output folder (an export, a model) is staged whole in a hidden sibling,
``.NAME.new-XXXXXX``, and swapped with the folder in one rename (Linux's
``renameat2(RENAME_EXCHANGE)``), under a lock on the folder's parent that a
second writer waits for. A crash at any point leaves the old folder whole, and
at most a staging sibling that the next write clears.

Each folder holds a manifest, a JSON file that lists the files the writer put
there with their sha256: by it a writer tells its own files from a user's
(which it refuses to replace unless forced, and never deletes), and a reader
tells a set whose files belong together from a mixed or edited one.
"""

from __future__ import annotations

import ctypes
import errno
import fcntl
import glob
import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from hexagait.atomic import current_umask

HASHES_KEY = "sha256"
"""The manifest's table of each file it lists and its sha256."""
FILES_KEY = "files"
"""The manifest's list of the files the writer put in the folder (the manifest among them)."""

FAULT_HOOK: Callable[[str], None] | None = None
"""Called at each step of a write (``staged NAME``, ``staged``, ``swapped``): tests set it
to kill the writer there, and check that the folder is the old set or the new one."""

_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _reached(point: str) -> None:
    if FAULT_HOOK is not None:
        FAULT_HOOK(point)


def sha256_file(path: Path) -> str:
    """The hex sha256 of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def read_manifest(folder: Path, manifest: str) -> dict[str, Any] | None:
    """The manifest a writer left in ``folder``, or None where there is none (or it is not one)."""
    try:
        data = json.loads((folder / manifest).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get(FILES_KEY), list) else None


def check_belongs(path: Path, manifest: str) -> None:
    """Raise a ValueError where the manifest beside ``path`` records another sha256 for it:
    the file was edited, or comes from another write than the files beside it."""
    recorded = read_manifest(path.parent, manifest)
    hashes = (recorded or {}).get(HASHES_KEY) or {}
    expected = hashes.get(path.name)
    if expected is not None and expected != sha256_file(path):
        raise ValueError(
            f"{path} is not the file that {path.parent / manifest} records (its sha256 differs): "
            "it was edited or the folder holds files of different writes; write the folder "
            "again"
        )


def _listed(out: Path, manifest: str, own: Callable[[Path], bool]) -> set[str]:
    """The entries of ``out`` its writer put there: those its manifest lists, and those
    ``own`` recognises (an earlier release's, which no manifest lists)."""
    if not out.is_dir():
        return set()
    recorded = read_manifest(out, manifest)
    listed = set(recorded[FILES_KEY]) if recorded is not None else set()
    return listed | {entry.name for entry in out.iterdir() if own(entry)}


def _not_ours(out: Path, manifest: str, editable: frozenset[str], listed: set[str]) -> list[str]:
    """The entries of ``out`` that the writer did not put there (not among ``listed``), or
    that were edited since."""
    if not out.is_dir():
        return []
    hashes = (read_manifest(out, manifest) or {}).get(HASHES_KEY) or {}
    problems = []
    for entry in sorted(out.iterdir(), key=lambda p: p.name):
        if entry.name not in listed:
            problems.append(entry.name)
        elif (
            entry.name in hashes
            and entry.name not in editable
            and (not entry.is_file() or sha256_file(entry) != hashes[entry.name])
        ):
            problems.append(f"{entry.name} (edited)")
    return problems


@contextmanager
def _parent_lock(out: Path) -> Iterator[None]:
    """An OS lock on the folder's parent, which a second writer waits for (the kernel
    releases it when its holder dies)."""
    fd = os.open(out.parent, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one rename; False where the system cannot (then nothing moved).

    Python's ``os`` has no ``renameat2``, so it is called through the C library.
    """
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except AttributeError:
        return False
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), str(a))


def restore_aside(out: Path) -> None:
    """Move back a folder that a swap without an atomic exchange moved aside
    (``.NAME.old-PID``) and then died before it put the new one in its place."""
    for old in sorted(out.parent.glob(f".{glob.escape(out.name)}.old-*")):
        if not out.exists():
            os.rename(old, out)
        else:
            remove(old)


def remove(path: Path) -> None:
    """Delete a file, a link or a folder tree, whichever ``path`` is."""
    if path.is_symlink() or path.is_file():
        path.unlink(missing_ok=True)
    else:
        shutil.rmtree(path, ignore_errors=True)


def _clear_leftovers(out: Path) -> None:
    """Remove what a killed writer left beside ``out`` (held under the lock, so no writer is
    using them); a folder moved aside but not yet replaced is moved back."""
    restore_aside(out)
    for staged in out.parent.glob(f".{glob.escape(out.name)}.new-*"):
        remove(staged)


def swap_in(staging: Path, out: Path) -> Path:
    """Put folder ``staging`` in the place of ``out`` in one rename; return where the old
    folder now lies, for the caller to delete (where there was none, a path that does not
    exist)."""
    if not out.exists():
        os.rename(staging, out)
    elif not _exchange(staging, out):
        aside = out.parent / f".{out.name}.old-{os.getpid()}"
        os.rename(out, aside)  # a crash here: the next write moves it back
        os.rename(staging, out)
        staging = aside
    _sync(out.parent)
    return staging


def carry_over(
    out: Path, staging: Path, leave: Callable[[Path], bool] = lambda relative: False
) -> None:
    """Hard-link into ``staging`` every entry of ``out``, folder by folder, that it does not
    replace and that ``leave`` (given the entry's path within ``out``) does not name: a
    user's files, kept beside the new set."""

    def carry(folder: Path, relative: Path) -> None:
        for entry in folder.iterdir():
            inner = relative / entry.name
            target = staging / inner
            if leave(inner) or target.is_symlink():
                continue
            if entry.is_dir() and not entry.is_symlink():
                if target.exists() and not target.is_dir():
                    continue  # the new set has a file of that name
                target.mkdir(exist_ok=True)
                carry(entry, inner)
            elif target.exists():
                continue  # replaced by the new set's
            elif entry.is_symlink():
                os.symlink(os.readlink(entry), target)
            else:
                os.link(entry, target)

    carry(out, Path())


def _sync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_folder(
    out: str | os.PathLike[str],
    stage: Callable[[Path], Mapping[str, Any]],
    manifest: str,
    force: bool = False,
    editable: frozenset[str] = frozenset(),
    option: str = "--out",
    own: Callable[[Path], bool] = lambda entry: False,
) -> Path:
    """Write an output folder as one unit; return its path.

    ``stage(folder)`` writes the new files into a staging folder and returns the
    manifest's content, which gets each file's sha256 and is written last as
    ``manifest``. A folder holding entries the writer did not put there, or
    files edited since (``editable`` ones excepted), is refused unless
    ``force``: then the new files replace those of their names and every other
    entry is kept. The entries that ``own`` recognises (an earlier release's,
    written before the manifest) are the writer's too. A folder given as a link
    is written where the link points.
    """
    out = Path(out).absolute()
    if out.is_symlink():
        out = out.resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{option} {out} is a file, not a folder")
    with _parent_lock(out):
        _clear_leftovers(out)
        previous = _listed(out, manifest, own)  # the writer's own: replaced, or gone
        problems = _not_ours(out, manifest, editable, previous)
        if problems and not force:
            more = f" and {len(problems) - 4} more" if problems[4:] else ""
            shown = ", ".join(problems[:4]) + more
            raise ValueError(
                f"{option} {out} holds files that hexagait did not write there ({shown}); "
                "nothing was written: use another folder, or pass --force to write beside "
                "them (files of the same names are replaced, the others kept)"
            )
        staging = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.new-"))
        try:
            content = stage(staging)
            hashes = {}
            for path in sorted(staging.iterdir()):
                _sync(path)
                hashes[path.name] = sha256_file(path)
                _reached(f"staged {path.name}")
            listed = content.get(FILES_KEY) or sorted([*hashes, manifest])
            record = {**content, FILES_KEY: listed, HASHES_KEY: hashes}
            (staging / manifest).write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
            _sync(staging / manifest)
            os.chmod(staging, 0o777 & ~current_umask())  # mkdtemp makes it private
            _reached("staged")
            if out.exists():
                carry_over(out, staging, leave=lambda relative: str(relative) in previous)
            staging = swap_in(staging, out)
            _reached("swapped")
        finally:
            shutil.rmtree(staging, ignore_errors=True)  # the old folder, or a failed stage
    return out
