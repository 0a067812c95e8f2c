import numpy as np

from hexagait.learning.spaces import action_mask
from hexagait.viz.figures import (
    MASKED_RGBA,
    UNEXPLORED_RGBA,
    cycle_pairs,
    plot_q_table,
    q_table_rgba,
)


def test_the_q_table_keeps_masked_unexplored_and_explored_pairs_apart(tmp_path):
    mask = action_mask("reduced")
    q = np.where(mask, 2.0, -np.inf)  # optimistic initial values, as the default preset's
    visits = np.zeros(mask.shape, dtype=int)
    allowed = np.argwhere(mask)
    (s1, a1), (s2, a2) = allowed[0], allowed[1]
    q[s1, a1], q[s2, a2] = 0.5, -0.4
    visits[s1, a1] = visits[s2, a2] = 3
    rgba = q_table_rgba(q, visits, mask)
    masked = np.argwhere(~mask)[0]
    unexplored = allowed[2]
    assert tuple(rgba[tuple(masked)]) == MASKED_RGBA
    assert tuple(rgba[tuple(unexplored)]) == UNEXPLORED_RGBA
    explored = {tuple(rgba[s1, a1]), tuple(rgba[s2, a2])}
    assert explored.isdisjoint({MASKED_RGBA, UNEXPLORED_RGBA}) and len(explored) == 2
    # High values yellow, low ones purple.
    assert rgba[s1, a1][0] > rgba[s1, a1][2] and rgba[s2, a2][2] > rgba[s2, a2][0]
    path = plot_q_table(q, visits, mask, tmp_path / "q.png", [(int(s1), int(a1))])
    from matplotlib.image import imread

    assert imread(path).shape[1] >= 2 * 729  # at least one pixel a pair in each table


def test_the_cycle_pairs_are_the_commands_given_in_each_cycle_state():
    evaluation = {
        "learned": {
            "cycle": ["BLBLBL", "FBFBFB"],
            "trajectory": {
                "sensed": ["FBFBFB", "BLBLBL", "FBFBFB"],
                "commanded": ["FBFBFB", "BLBLBL", "FBFBFB"],
            },
        }
    }
    from hexagait.states import parse_state

    assert cycle_pairs(evaluation) == [
        (parse_state("BLBLBL"), parse_state("FBFBFB")),
        (parse_state("FBFBFB"), parse_state("BLBLBL")),
    ]


def test_the_terrain_figure_has_a_column_a_kind(tmp_path):
    from hexagait.analysis.robustness import scripted_gait
    from hexagait.analysis.terrain import terrain_table
    from hexagait.viz.terrain import plot_terrain_table

    result = terrain_table(
        [scripted_gait("tripod")], kinds=("gaps", "rough"), levels=(0.4,), seeds=1, transitions=6
    )
    path = plot_terrain_table(result, tmp_path / "terrain.png")
    assert path.stat().st_size > 10_000


def test_many_gaits_robustness_is_a_grid_a_row_a_gait_named_without_their_folders(tmp_path):
    import matplotlib.image

    from hexagait.facts import PHYSICS_RANGES
    from hexagait.viz.robustness import MAX_LINES, _short_names, plot_robustness

    rng = np.random.default_rng(0)
    draws = 40
    factors = {n: rng.uniform(r.low, r.high, draws).tolist() for n, r in PHYSICS_RANGES.items()}
    ranges = {n: {"low": r.low, "high": r.high} for n, r in PHYSICS_RANGES.items()}

    def result(count: int) -> dict:
        gaits = []
        for k in range(count):
            success = rng.random(draws) < k / count
            gaits.append(
                {
                    "gait": f"L{k}:missing (runs/x/{k})",
                    "success": success.tolist(),
                    "success_rate": float(success.mean()),
                }
            )
        return {
            "variations": draws,
            "success": {"speed_ratio": 0.8, "heading_drift_deg": 10},
            "factors": factors,
            "ranges": ranges,
            "gaits": gaits,
        }

    lines = matplotlib.image.imread(plot_robustness(result(MAX_LINES), tmp_path / "a.png"))
    grid = matplotlib.image.imread(plot_robustness(result(30), tmp_path / "b.png"))
    # Lines: five panels side by side (wide); the grid grows a row a gait (tall).
    assert lines.shape[1] > 3 * lines.shape[0] and grid.shape[0] > 0.5 * grid.shape[1]
    assert _short_names(["a (runs/1)", "b (runs/2)"]) == ["a", "b"]
    same = ["default preset (runs/1)", "default preset (runs/2)"]
    assert _short_names(same) == same  # where only the folders tell them apart
