import numpy as np
import pytest

import hexagait.terrain as terrain_module
from hexagait.analysis.robustness import scripted_gait
from hexagait.analysis.terrain import terrain_table, walk_terrain, walk_terrains
from hexagait.terrain import Terrain
from hexagait.viz.text import describe_terrain_table


def test_a_step_higher_than_a_leg_lifts_stops_the_robot_without_a_fall(monkeypatch):
    wall_x_m = 0.45

    def heights(terrain, body_height_m):
        x, y = terrain_module.cell_centres_m()
        xx, _ = np.meshgrid(x, y)
        return np.where(xx >= wall_x_m, 0.10, 0.0)  # higher than the 0.07 m lift

    monkeypatch.setattr(terrain_module, "_heights", heights)
    (outcome,) = walk_terrain(Terrain("steps", 1.0), [scripted_gait("tripod")], transitions=60)
    assert not outcome["success"]
    assert outcome["reason"] in ("blocked", "stuck on its belly")  # stopped, not fallen
    assert outcome["x_m"] < wall_x_m


def test_the_table_walks_flat_ground_once_and_every_kind_at_every_level():
    result = terrain_table(
        [scripted_gait("tripod")], kinds=("rough",), levels=(0.2,), seeds=1, transitions=80
    )
    cells = [(r["kind"], r["difficulty"]) for r in result["rows"]]
    assert cells == [("flat", 0.0), ("rough", 0.2)]
    flat = result["rows"][0]
    assert flat["success_rate"] == 1.0 and flat["walks"][0]["transitions_to_goal"] <= 80
    assert "| rough | 0.2 | 100%" in "\n".join(describe_terrain_table(result))


def test_bad_levels_are_refused_before_anything_is_walked():
    with pytest.raises(ValueError, match="difficulty must be in"):
        terrain_table([scripted_gait("tripod")], kinds=("rough",), levels=(1.5,), seeds=1)


def test_a_gait_played_back_walks_in_its_own_simulator_beside_the_others():
    from hexagait.analysis.robustness import played_gait

    ground = Terrain("rough", 0.2, 3)
    played = played_gait("tripod")
    assert played.sim.settle_s == 0.0 and played.start_state != 0  # standing, no settle
    both = walk_terrain(ground, [scripted_gait("tripod"), played], transitions=30)
    alone = walk_terrain(ground, [played], transitions=30)
    assert both[1] == alone[0] and both[0]["gait"] == "scripted tripod"
    # At servo speed a transition takes 0.18 s, not 0.4, and the playback starts standing.
    assert both[1]["speed_m_s"] > 2.0 * both[0]["speed_m_s"]
    assert both[1]["reason"] != "fell"


def test_draws_walked_at_once_are_walked_as_each_alone():
    # Each robot on its own ground in one simulator: the outcome of a draw does not
    # depend on which draws walk beside it.
    draws = [Terrain("gaps", 0.6, seed) for seed in (0, 1, 2)]
    gaits = [scripted_gait("tripod"), scripted_gait("wave")]
    together = walk_terrains(draws, gaits, transitions=12)
    assert together == [walk_terrain(d, gaits, transitions=12) for d in draws]
    assert len({w[0]["x_m"] for w in together}) > 1  # the draws differ: each walked its own


def test_a_robot_of_another_standing_height_is_refused():
    import dataclasses

    from hexagait.scenario import Scenario

    tall = Scenario(geometry=dataclasses.replace(Scenario().geometry, body_height_m=0.1))
    gait = dataclasses.replace(scripted_gait("tripod"), scenario=tall)
    with pytest.raises(ValueError, match="default standing height"):
        terrain_table([gait], kinds=("rough",), levels=(0.2,), seeds=1)
