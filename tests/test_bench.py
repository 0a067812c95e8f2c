"""Every benchmark script under bench/ loads, and runs on a tiny budget.

docs/results.md and docs/performance.md quote these scripts, so a change that breaks
one (a renamed or removed function, a setting moved) fails here, not when someone
next measures. Each script's work runs under ``if __name__ == "__main__"``; loading it
under another name runs its imports and definitions only. Run as a user runs it, each
script gets options that make its work a few seconds (``TINY``; its defaults are the
documented budgets), and the scripts that read what other commands wrote (a sweep, run
directories, an adaptation study, a search's optimum) read tiny ones that hexagait
makes here, once a session.
"""

import ast
import importlib.util
import os
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "bench"
SCRIPTS = sorted(BENCH.glob("*.py"))
OPTIONAL = {"stable_baselines3": "sb3", "torch": "sb3", "ray": "ray"}
"""Third-party packages an extra brings, and the extra."""

SMALL = ["--iterations", "256", "--robots", "8"]
"""A training run's budget: seconds, not a gait."""
FOUR_MISSING = ["L1:missing", "R1:missing", "L3:missing", "R3:missing"]
"""A robot of two legs (L2, R2): nine states to search, so its search takes seconds."""
SCRIPT_TIMEOUT_S = 300
"""A script that has not ended by then hangs (each takes seconds)."""

TINY: dict[str, list[str]] = {
    "adapt_reference.py": ["{adapt_study}", "{planned_sweep}"],
    "closed_loop_tripod.py": ["--kind", "gaps", "--levels", "0.8", "--seeds", "1"],
    "curriculum_tiles.py": ["--tiles", "1"],
    "energy.py": ["{trained_run}"],
    "exploration.py": [
        *("--graph", "{tmp_path}/graph.npz", "--space", "reduced"),
        *("--fault", "L2:missing", "--fault", "R2:missing", "--seeds", "1"),
        *("--iterations", "4096"),
    ],
    "foot_slip.py": [],
    "fault_table_bound.py": ["{planned_sweep}", "--rounds", "1"],
    "free_faults.py": ["{plain_sweep}"],
    "hostile_inputs.py": ["{src}", "{tmp_path}/inputs.json", "--inputs", "3"],
    "kalman_faults.py": ["{planned_sweep}", "{kalman_sweep}"],
    "karp.py": [],
    "learning.py": ["--seeds", "0", "--iterations", "256", "--out", "{tmp_path}/seeds"],
    "optimum_reached.py": ["--optimum", "{optimum_json}", "{trained_run}"],
    "paper_loop.py": ["--iterations", "2", "--train-iterations", "256"],
    "physics.py": ["--steps", "200"],
    "physics_variations.py": ["--robots", "4", "--steps", "4", "--repeats", "1"],
    "planned_faults.py": ["{planned_sweep}"],
    "planner_speed.py": [
        *(a for f in FOUR_MISSING for a in ("--fault", f)),
        *("--transitions", "6", "--rounds", "1"),
    ],
    "planned_robustness.py": ["{plain_sweep}", "{randomised_runs}", "--variations", "4"],
    "preset_time.py": ["--iterations", "256"],
    "random_paths.py": ["--paths", "1", "--waypoints", "2", "--box-m", "0.2"],
    "reward.py": ["--batch", "1000", "--samples", "10", "--rounds", "1"],
    "sb3_compare.py": ["--budget", "2048", "--eval-every", "1024"],
    "search_ahead.py": [*(a for f in FOUR_MISSING[:3] for a in ("--fault", f)), "--sensed"],
    "search_walks.py": [*(a for f in FOUR_MISSING for a in ("--fault", f)), "--repeats", "2"],
    "servo_sensors.py": ["--rounds", "1"],
    "sim_options.py": ["--robots", "4", "--cycles", "1"],
    "sliding.py": [],
    "soak.py": ["--iterations", "2048", "--settle-s", "0"],
    "terrain.py": ["--rounds", "1", "--robots", "4"],
    "terrain_table.py": ["--draws", "2", "--transitions", "3", "--rounds", "1"],
    "throughput.py": [
        *("--robots", "4", "--rounds", "2", "--training-rounds", "1"),
        *("--training-iterations", "256"),
        *(a for f in FOUR_MISSING for a in ("--search-fault", f)),
    ],
}
"""Each script's tiny budget: ``{name}`` is the path of the input fixture ``name``
(``{tmp_path}`` the test's own folder, ``{src}`` this checkout's source tree)."""


def needed_extra(path: Path) -> str | None:
    """The extra a script imports from (anywhere in it) where it is not installed."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module]
            for name in names:
                top = (name or "").split(".")[0]
                if top in OPTIONAL and importlib.util.find_spec(top) is None:
                    return OPTIONAL[top]
    return None


def hexagait(*args: str) -> None:
    """Run the command line as a user does; a failure shows what it printed."""
    done = subprocess.run(
        [sys.executable, "-m", "hexagait", *args], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, f"hexagait {' '.join(args)}:\n{done.stdout}\n{done.stderr}"


def sweep(out: Path, faults: list[str], *options: str) -> Path:
    """A sweep of one run (seed 0) of the default preset on the robot with ``faults``."""
    hexagait(
        *("sweep", "--out", str(out), "--seeds", "0", *SMALL, "--workers", "1"),
        *("--fault", ",".join(faults), *options),
    )
    return out


@pytest.fixture(scope="session")
def inputs(tmp_path_factory) -> Path:
    """The folder the session's tiny inputs are made in."""
    return tmp_path_factory.mktemp("bench-inputs")


@pytest.fixture(scope="session")
def trained_run(inputs) -> Path:
    """A healthy robot's run of the default preset."""
    hexagait("train", "--preset", "default", *SMALL, "--out", str(inputs / "run"))
    return inputs / "run"


@pytest.fixture(scope="session")
def plain_sweep(inputs) -> Path:
    """The learner alone, on the robot with L3 missing."""
    return sweep(inputs / "plain-sweep", ["L3:missing"], "--planner", "none")


@pytest.fixture(scope="session")
def kalman_sweep(inputs) -> Path:
    """Kalman-filtered learning alone, on the two-legged robot."""
    return sweep(inputs / "kalman-sweep", FOUR_MISSING, "--kalman", "--planner", "none")


@pytest.fixture(scope="session")
def planned_sweep(inputs) -> Path:
    """Learning, then the search's planner, on the two-legged robot."""
    return sweep(inputs / "planned-sweep", FOUR_MISSING, "--planner", "search")


@pytest.fixture(scope="session")
def randomised_runs(inputs) -> Path:
    """A folder of runs trained under drawn physics: the robot with L3 missing."""
    run = inputs / "randomised" / "L3-missing"
    hexagait(
        *("train", "--preset", "default", "--fault", "L3:missing", "--randomize-physics"),
        *("--planner", "none", *SMALL, "--out", str(run)),
    )
    return run.parent


@pytest.fixture(scope="session")
def adapt_study(inputs, trained_run) -> Path:
    """The healthy run's robot losing L3, one seed of unknown physics, a short budget (its
    plan, on the robot it believes in, is most of the half minute: L3 takes the least)."""
    out = inputs / "adapt"
    hexagait(
        *("adapt", str(trained_run), "--fault", "L3:missing", "--seeds", "0"),
        *("--budget", "60", "--out", str(out)),
    )
    return out


@pytest.fixture(scope="session")
def optimum_json(inputs) -> Path:
    """A search's optimum of the reduced space, fuzzy reward: the runs' own.

    The script walks the optimum's cycles on the healthy robot, whose search takes a
    minute; the robot with L2 missing and kept lifted (``--fault-aware``) is searched in
    seconds, and the healthy robot walks its cycles (L2 lifted) as the cycles say.
    """
    out = inputs / "optimum.json"
    hexagait(
        *("optimum", "--space", "reduced", "--fault", "L2:missing", "--fault-aware"),
        *("--repeats", "2", "--out", str(out)),
    )
    return out


class _Fixtures(dict):
    """``str.format_map``'s mapping: each name a fixture's value, made when first read."""

    def __init__(self, request: pytest.FixtureRequest) -> None:
        super().__init__(src=ROOT / "src")
        self.request = request

    def __missing__(self, name: str) -> object:
        self[name] = self.request.getfixturevalue(name)
        return self[name]


@pytest.fixture
def tiny_args(request, path) -> list[str]:
    """The script's tiny budget, its inputs made (in the test's setup, not its call)."""
    if extra := needed_extra(path):
        pytest.skip(f"needs the {extra} extra")
    fixtures = _Fixtures(request)
    return [arg.format_map(fixtures) for arg in TINY[path.name]]


def test_there_are_scripts_and_each_guards_its_work():
    assert len(SCRIPTS) >= 20
    for path in SCRIPTS:
        text = path.read_text()
        assert '__name__ == "__main__"' in text, f"{path.name} runs its work when loaded"
        assert "\ndef main(" in text, f"{path.name} has no main()"


def test_every_script_has_a_tiny_budget():
    assert sorted(TINY) == [path.name for path in SCRIPTS]


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.name)
def test_a_bench_script_loads(path):
    if extra := needed_extra(path):
        pytest.skip(f"needs the {extra} extra")
    namespace = runpy.run_path(str(path), run_name="bench_smoke")
    assert callable(namespace["main"])  # every script's entry point


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.name)
def test_a_bench_script_runs_on_a_tiny_budget(path, tiny_args, tmp_path):
    done = subprocess.run(
        [sys.executable, str(path), *tiny_args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "TMPDIR": str(tmp_path)},  # its temporary folders in the test's
        timeout=SCRIPT_TIMEOUT_S,
    )
    assert done.returncode == 0, f"{path.name} {' '.join(tiny_args)}:\n{done.stdout}\n{done.stderr}"
    assert done.stdout.strip(), f"{path.name} printed nothing"
