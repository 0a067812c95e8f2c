"""Random paths of waypoints followed closed loop: each waypoint's error within its own visit.

Each path is ``--waypoints`` points drawn uniformly in a ``--box-m`` square
around the start (seeds 0 to ``--paths`` - 1, the first point the start
itself), followed by ``hexagait follow``'s pure pursuit with a gait library
(the scripted tripod without one), at the paper's pace and played back at
servo speed. A line a path and pace: its waypoints' mean and max error, the
end's distance from the goal, and whether every waypoint came within 5 cm.

    python bench/random_paths.py [--library library] [--paths 10] [--waypoints 6]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import numpy as np

from hexagait.sim.playback import Playback
from hexagait.steering.library import library_gaits
from hexagait.viz.steering import walk_path

TARGET_M = 0.05
"""The waypoint error every waypoint should stay within."""


def random_path(seed: int, waypoints: int, box_m: float) -> np.ndarray:
    """The start, then ``waypoints - 1`` points drawn in a ``box_m`` square centred on it."""
    rng = np.random.default_rng(seed)
    drawn = rng.uniform(-box_m / 2, box_m / 2, size=(waypoints - 1, 2))
    return np.concatenate([[[0.0, 0.0]], drawn])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--library", type=Path, default=None)
    parser.add_argument("--paths", type=int, default=10)
    parser.add_argument("--waypoints", type=int, default=6)
    parser.add_argument("--box-m", type=float, default=1.5)
    parser.add_argument("--max-transitions", type=int, default=1200)
    args = parser.parse_args()
    gaits = library_gaits(args.library) if args.library else None
    print("| path seed | pace | reached | waypoint errors cm (each) | mean cm | max cm | end cm |")
    print("|---|---|---|---|---|---|---|")
    summary: dict[str, list[tuple[float, float]]] = {"paper's pace": [], "servo speed": []}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(args.paths):
            csv = Path(tmp) / f"path{seed}.csv"
            points = random_path(seed, args.waypoints, args.box_m)
            csv.write_text("".join(f"{x:.6f},{y:.6f}\n" for x, y in points), encoding="utf-8")
            for pace, playback in (("paper's pace", None), ("servo speed", Playback())):
                walk, _ = walk_path(
                    str(csv), Path(tmp) / f"out{seed}", gaits, args.max_transitions, playback
                )
                s = walk.summary()
                errors = [e * 100 for e in s["waypoint_errors_m"]]  # type: ignore[union-attr]
                summary[pace].append((s["mean_waypoint_error_m"], s["max_waypoint_error_m"]))  # type: ignore[arg-type]
                print(
                    f"| {seed} | {pace} | {'yes' if s['reached_goal'] else 'NO'} | "
                    f"{', '.join(f'{e:.1f}' for e in errors)} | {statistics.mean(errors):.2f} | "
                    f"{max(errors):.2f} | {s['end_error_m'] * 100:.2f} |",  # type: ignore[operator]
                    flush=True,
                )
    for pace, rows in summary.items():
        within = sum(worst <= TARGET_M for _, worst in rows)
        mean = statistics.mean(m for m, _ in rows) * 100
        print(
            f"{pace}: every waypoint within 5 cm on {within} of {len(rows)} paths; "
            f"the paths' mean waypoint errors averaged {mean:.2f} cm"
        )


if __name__ == "__main__":
    main()
