"""The software a run was made under, and how it differs from this machine's.

Walks are reproducible bit for bit only under the same Python, the same
numerical libraries and the same CPU: MuJoCo's vectorised kernels, for one,
round differently from release to release and from one instruction set to
another (docs/results.md, "Reproducibility"). A run records what it was made
under (``RUN/config.toml``'s ``[versions]`` table), and whoever reads the run
back can say when its walks may differ from the ones it recorded.
"""

from __future__ import annotations

import platform
import re
import subprocess
from collections.abc import Mapping
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

RESULT_PACKAGES = ("mujoco", "numpy", "scipy", "gymnasium", "scikit-fuzzy")
"""The libraries whose releases can change a walk or a learned table."""

COMPARED = ("python", "machine", "cpu", "hexagait", *RESULT_PACKAGES)
"""What must match for a run's walks to be expected bit for bit; the commit is recorded
but not compared (the tests hold a commit's results to its parent's where they should)."""


def _package_version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


_CPUINFO_LINE = re.compile(r"([^:]*?)\s*:\s*(.*)")
"""A ``/proc/cpuinfo`` line: its key, then its value after the colon."""
_SIMD = ("avx512f", "avx2", "avx", "sse4_2", "asimd")
"""Vector instruction sets, widest first, as Linux's ``/proc/cpuinfo`` names them."""


def cpu_model() -> str:
    """The CPU's model name and widest vector instruction set (``AMD EPYC, avx512f``), from
    Linux's ``/proc/cpuinfo``, else what ``platform`` knows: the instruction set decides
    which of MuJoCo's vectorised kernels run, and so how a walk rounds."""
    model, flags = platform.processor() or "unknown", set()
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as info:
            for line in info:
                entry = _CPUINFO_LINE.match(line)
                key, value = entry.groups() if entry else ("", "")
                if key == "model name":
                    model = value.strip()
                elif key in ("flags", "Features"):
                    flags = set(value.split())
                    break
    except OSError:
        pass
    widest = next((name for name in _SIMD if name in flags), None)
    return f"{model}, {widest}" if widest else model


def source_commit() -> str:
    """The git commit of the checkout hexagait runs from (``+dirty`` with changes in its
    tracked files), or ``unknown`` where it is not a checkout (installed from a wheel)."""
    source = Path(__file__).resolve().parent

    def git(*args: str) -> str:
        done = subprocess.run(
            ["git", "-C", str(source), *args], capture_output=True, text=True, timeout=10
        )
        if done.returncode != 0:
            raise OSError(done.stderr)
        return done.stdout.strip()

    try:
        commit = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no", "--", ".")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return commit + ("+dirty" if dirty else "")


def software_versions() -> dict[str, str]:
    """This process's Python, CPU (architecture and model), hexagait (release and commit)
    and the releases of the libraries that change results."""
    import hexagait

    return {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpu": cpu_model(),
        "hexagait": hexagait.__version__,
        "hexagait_commit": source_commit(),
        **{name: _package_version(name) for name in RESULT_PACKAGES},
    }


def version_differences(recorded: Mapping[str, object], current: Mapping[str, str]) -> list[str]:
    """What differs between a run's recorded versions and ``current``, one phrase each
    (``mujoco 4.1.0 -> 4.2.0``); a run that recorded none, in one phrase that says so."""
    if not recorded:
        return ["no versions recorded: the run predates the record"]
    return [
        f"{name} {recorded.get(name, 'unrecorded')} -> {current[name]}"
        for name in COMPARED
        if str(recorded.get(name, "unrecorded")) != current[name]
    ]
