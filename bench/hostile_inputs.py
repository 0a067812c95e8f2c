"""Hostile and careless inputs a new user might give, each run as the user runs it: the exit
code and the last line it prints, one row an input (the safety table in the notes).

    python bench/hostile_inputs.py [SRC] [OUT.json] [--inputs N]

SRC is a source tree to run (``src`` by default; another checkout's ``src`` gives the
table before a change), OUT.json where the rows are written. Each input runs in a
subprocess of its own, in a temporary folder; nothing outside it is touched. With
``--inputs N`` only the first N inputs run (after the small run they export from).
"""

import argparse
import contextlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

PY = sys.executable
SRC = "src"
WORK = Path()
ENV: dict[str, str] = {}
"""The source tree run, the scratch folder and the environment: set by ``main``."""
SMALL = ["--iterations", "64", "--robots", "8"]


def cli(*args, timeout=120):
    try:
        done = subprocess.run(
            [PY, "-m", "hexagait", *args],
            capture_output=True,
            text=True,
            env=ENV,
            timeout=timeout,
            cwd=WORK,
        )
    except subprocess.TimeoutExpired:
        return "timeout", f"still running after {timeout} s"
    text = (done.stderr.strip() or done.stdout.strip()).splitlines()
    lines = [line for line in text if line.strip()]
    last = lines[-1] if lines else ""
    if "Traceback" in done.stderr:
        last = "TRACEBACK: " + last
    return done.returncode, last[:220]


def py(code, timeout=120):
    try:
        done = subprocess.run(
            [PY, "-c", code], capture_output=True, text=True, env=ENV, timeout=timeout, cwd=WORK
        )
    except subprocess.TimeoutExpired:
        return "timeout", ""
    out = (done.stdout.strip() + " " + (done.stderr.strip().splitlines() or [""])[-1]).strip()
    return done.returncode, out[:220]


def config(name, text):
    path = WORK / f"{name}.toml"
    path.write_text(text)
    return str(path)


def user_file_kept(folder, name, text, *args):
    """``args`` run with ``--out`` a folder holding a user's file ``name``: the exit code and
    the last line, and whether the file was kept."""
    (WORK / folder).mkdir()
    (WORK / folder / name).write_text(text)
    code, msg = cli(*args, "--out", str(WORK / folder))
    kept = (WORK / folder / name).read_text() == text
    return code, msg[:120] + (" [kept]" if kept else " [REPLACED]")


rows = []
LIMIT: int | None = None
"""How many inputs run (``--inputs``; None: all)."""


class _AllAskedRanError(Exception):
    """The inputs ``--inputs`` asked for have run."""


def row(label, result):
    rows.append((label, *result))
    print(f"{label}\t{result[0]}\t{result[1]}", flush=True)
    if LIMIT is not None and len(rows) >= LIMIT:
        raise _AllAskedRanError


def main() -> None:
    """Run every input; print and (with OUT.json) save the rows."""
    global SRC, WORK, ENV, LIMIT
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("src", nargs="?", default="src", help="the source tree run")
    parser.add_argument("out", nargs="?", type=Path, help="where the rows are written")
    parser.add_argument("--inputs", type=int, default=None, help="only the first N inputs")
    args = parser.parse_args()
    SRC = str(Path(args.src).absolute())
    LIMIT = args.inputs
    WORK = Path(tempfile.mkdtemp(prefix="inputs-"))
    ENV = {**os.environ, "PYTHONPATH": SRC}
    # a small trained run to export from
    cli("train", "--out", str(WORK / "run"), *SMALL)
    cli("export", str(WORK / "run"), "--cycles", "1")
    with contextlib.suppress(_AllAskedRanError):
        run_inputs(WORK / "run" / "export")
    if args.out is not None:
        args.out.write_text(json.dumps(rows, indent=1))


def run_inputs(exp: Path) -> None:
    """Each input in turn, a row each (``exp``: the small run's export)."""
    for name, text in [
        ('mirror = "false"', '[train]\nmirror = "false"\n'),
        ('robots = "many"', '[train]\nrobots = "many"\n'),
        ('alpha = "half"', '[train]\nalpha = "half"\n'),
        ("seed = 1.5", "[train]\nseed = 1.5\n"),
        ("seed = true", "[train]\nseed = true\n"),
        ("eval_every = 0", "[train]\neval_every = 0\n"),
        ("[sim] move_s = 1e9", "[sim]\nmove_s = 1e9\n"),
        ("[sim] fall_tilt_deg = nan", "[sim]\nfall_tilt_deg = nan\n"),
        ("[sim] solver_iterations = 0", "[sim]\nsolver_iterations = 0\n"),
        ("[scenario.geometry] femur_mass_kg = 0", "[scenario.geometry]\nfemur_mass_kg = 0.0\n"),
    ]:
        out = WORK / ("cfg-" + str(len(rows)))
        row(
            f"train --config ({name})",
            cli("train", "--out", str(out), "--config", config(f"c{len(rows)}", text), *SMALL),
        )
    row(
        "train --neighbour-optimism inf",
        cli("train", "--out", str(WORK / "inf"), "--neighbour-optimism", "inf", *SMALL),
    )
    row("train --seed -1", cli("train", "--out", str(WORK / "neg"), "--seed", "-1", *SMALL))
    row(
        "train --command heading=inf",
        cli("train", "--out", str(WORK / "hinf"), "--command", "heading=inf", *SMALL),
    )
    row(
        "train --physics friction=0.5,friction=0.9",
        cli("train", "--out", str(WORK / "rep"), "--physics", "friction=0.5,friction=0.9", *SMALL),
    )
    six = [a for leg in ("L1", "L2", "L3", "R1", "R2", "R3") for a in ("--fault", f"{leg}:missing")]
    row("train, all six legs missing", cli("train", "--out", str(WORK / "six"), *six, *SMALL))
    row(
        "adapt --seeds ''",
        cli(
            "adapt",
            str(WORK / "run"),
            "--fault",
            "L1:missing",
            "--seeds",
            "",
            "--out",
            str(WORK / "ad"),
        ),
    )
    row(
        "sweep --seeds 0,0",
        cli(
            "sweep",
            "--out",
            str(WORK / "sw"),
            "--seeds",
            "0,0",
            "--iterations",
            "64",
            "--robots",
            "8",
            timeout=300,
        ),
    )
    # calibration with unknown tables
    cal = (Path(SRC) / "hexagait/hardware/phantomx.toml").read_text()
    row(
        "replay --calibration ([legs.L4])",
        cli(
            "replay",
            str(exp / "gait.csv"),
            "--calibration",
            config("l4", cal + "\n[legs.L4]\nids = [30, 31, 32]\nside_sign = 1\n"),
        ),
    )
    row(
        "replay --calibration ([joints.knee])",
        cli(
            "replay",
            str(exp / "gait.csv"),
            "--calibration",
            config("knee", cal + "\n[joints.knee]\ndirection = 1.0\n"),
        ),
    )
    # replay of bad ticks / positions
    lines = (exp / "gait.csv").read_text().splitlines()
    for label, col, value in [("ticks 99999", 19, "99999"), ("ticks -5", 19, "-5")]:
        cells = lines[1].split(",")
        cells[col] = value
        bad = WORK / f"bad{col}{value}" / "gait.csv"
        bad.parent.mkdir()
        bad.write_text("\n".join([lines[0], ",".join(cells), *lines[2:]]))
        row(f"replay gait.csv with {label}", cli("replay", str(bad)))
    import yaml

    message = yaml.safe_load((exp / "gait.yaml").read_text())
    message["points"][1]["positions"][4] = 1e9
    (WORK / "y").mkdir()
    (WORK / "y" / "gait.yaml").write_text(yaml.safe_dump(message))
    row("replay gait.yaml with a position of 1e9 rad", cli("replay", str(WORK / "y" / "gait.yaml")))
    # mixed export set
    (WORK / "mix").mkdir()
    cli("export", str(WORK / "run"), "--cycles", "2", "--out", str(WORK / "mix"))
    (WORK / "mix" / "gait.csv").write_text((exp / "gait.csv").read_text())
    row("replay a gait.csv of another export", cli("replay", str(WORK / "mix" / "gait.csv")))
    # edited calibration kept
    copy = exp / "calibration.toml"
    copy.write_text(copy.read_text().replace("offset_deg = 0.0", "offset_deg = 2.0", 1))
    code, msg = cli("export", str(WORK / "run"), "--cycles", "1")
    kept = "offset_deg = 2.0" in copy.read_text()
    row(
        "export over an edited calibration.toml",
        (code, f"edits {'kept' if kept else 'LOST'}; " + msg),
    )
    # export --out and model --out a folder of a user's files
    row(
        "export --out a folder holding a user's gait.csv",
        user_file_kept(
            "mine", "gait.csv", "my own trajectory", "export", str(WORK / "run"), "--cycles", "1"
        ),
    )
    row(
        "model --out a folder holding a user's scene.xml",
        user_file_kept("mm", "scene.xml", "<mujoco/>", "model"),
    )
    # refused train leaves no .lock
    (WORK / "u").mkdir()
    (WORK / "u" / "metrics.csv").write_text("mine\n")
    code, msg = cli("train", "--out", str(WORK / "u"), *SMALL)
    row(
        "train --out a folder with a user's metrics.csv",
        (code, msg[:120] + f" [left: {sorted(p.name for p in (WORK / 'u').iterdir())}]"),
    )
    # text file as agent.npz
    (WORK / "t").mkdir()
    (WORK / "t" / "config.toml").write_text((WORK / "run" / "config.toml").read_text())
    (WORK / "t" / "agent.npz").write_text("hello")
    row("evaluate a run whose agent.npz is a text file", cli("evaluate", str(WORK / "t")))
    bad_csv = WORK / "p.csv"
    bad_csv.write_bytes(b"x,y\n\xff\xfe,1\n")
    row(
        "follow a non-UTF-8 path CSV",
        cli("follow", str(bad_csv), "--out", str(WORK / "fo"), "--no-video"),
    )
    row(
        "robustness --variations 100000000",
        cli("robustness", "--variations", "100000000", timeout=20),
    )
    row(
        "gait tripod --cycles 100000000", cli("gait", "tripod", "--cycles", "100000000", timeout=20)
    )
    row(
        "export --cycles 100000000",
        cli(
            "export",
            str(WORK / "run"),
            "--cycles",
            "100000000",
            "--out",
            str(WORK / "e8"),
            timeout=30,
        ),
    )
    row(
        "gymnasium.make(..., faults=['L3:missing'])",
        py(
            "import gymnasium, hexagait; "
            "e = gymnasium.make('hexagait/HexapodGait-v0', faults=['L3:missing']); "
            "print('ok', e.unwrapped.scenario.faults[0])"
        ),
    )
    row(
        "HexapodGaitVectorEnv(2, randomize_physics='no')",
        py(
            "from hexagait.env import HexapodGaitVectorEnv as V; "
            "V(2, randomize_physics='no'); print('accepted')"
        ),
    )


if __name__ == "__main__":
    main()
