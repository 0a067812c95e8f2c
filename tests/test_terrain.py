import dataclasses

import numpy as np
import pytest

from hexagait.facts import PLATFORM_HALF_M
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.mjcf import load_model, scene_xml
from hexagait.scenario import Scenario
from hexagait.terrain import TERRAIN_KINDS, Terrain, cell_centres_m, level_figures, scale

DRAWN = [k for k in TERRAIN_KINDS if k != "flat"]


@pytest.mark.parametrize("kind", DRAWN)
def test_a_terrain_is_the_same_for_a_seed_and_differs_across_seeds(kind):
    one = Terrain(kind, 0.6, 3).heights_m(G.body_height_m)
    again = Terrain(kind, 0.6, 3).heights_m(G.body_height_m)
    other = Terrain(kind, 0.6, 4).heights_m(G.body_height_m)
    np.testing.assert_array_equal(one, again)
    assert not np.array_equal(one, other)
    assert np.ptp(one) > 0.005  # ground that is not flat


@pytest.mark.parametrize("kind", DRAWN)
def test_every_terrain_starts_on_a_flat_platform_and_grows_with_difficulty(kind):
    x, y = cell_centres_m()
    on_platform = np.ix_(np.abs(y) <= PLATFORM_HALF_M, np.abs(x) <= PLATFORM_HALF_M)
    easy = Terrain(kind, 0.2, 1).heights_m(G.body_height_m)
    hard = Terrain(kind, 1.0, 1).heights_m(G.body_height_m)
    assert np.all(easy[on_platform] == 0.0) and np.all(hard[on_platform] == 0.0)
    if kind != "stones":  # stones shrink (the pit between them is as deep at every level)
        assert np.ptp(hard) >= np.ptp(easy)


def test_the_levels_are_legged_gyms_scaled_by_standing_height():
    s = scale(G.body_height_m)
    assert s == pytest.approx(0.08 / 0.5)
    assert level_figures("steps", 1.0, G.body_height_m)["height_m"] == pytest.approx(0.23 * s)
    assert level_figures("slope", 1.0, G.body_height_m)["angle_deg"] == pytest.approx(22.92, 0.01)
    assert level_figures("gaps", 0.5, G.body_height_m)["width_m"] == pytest.approx(0.5 * s)


def test_flat_ground_is_todays_scene_and_a_terrain_adds_a_heightfield():
    assert scene_xml(G, terrain=Terrain()) == scene_xml(G)
    assert load_model(G, terrain=Terrain()).nhfield == 0
    model = load_model(G, terrain=Terrain("rough", 0.5, 2))
    assert model.nhfield == 1 and model.hfield_nrow[0] * model.hfield_ncol[0] > 10_000


def test_terrain_text_and_config_tables_round_trip():
    terrain = Terrain.parse("gaps:0.4:7")
    assert terrain == Terrain("gaps", 0.4, 7) and str(terrain) == "gaps:0.4:7"
    scenario = Scenario.build(["L1:missing"], terrain="gaps:0.4:7")
    assert Scenario.from_dict(scenario.to_dict()) == scenario
    assert "terrain" not in Scenario().to_dict()  # flat runs' config.toml as before
    for bad, says in [
        ("lava:1", "unknown terrain"),
        ("rough:2", "difficulty must be in"),
        ("rough:x", "difficulty is a number"),
        ("rough:0.5:1:2", "KIND"),
    ]:
        with pytest.raises(ValueError, match=says):
            Terrain.parse(bad)
    assert dataclasses.replace(scenario, terrain=Terrain()).terrain.flat


def test_a_curriculum_moves_a_robot_up_at_the_success_pace_and_down_under_half():
    from hexagait.facts import SUCCESS_DISTANCE_M, SUCCESS_TRANSITIONS
    from hexagait.terrain import TerrainCurriculum

    curriculum = TerrainCurriculum(("rough",))
    pace_m = SUCCESS_DISTANCE_M / SUCCESS_TRANSITIONS * 40  # 0.67 m in 40 transitions
    rng = np.random.default_rng(0)
    assert curriculum.next_level(2, pace_m, 40, rng) == 3
    assert curriculum.next_level(2, pace_m * 0.6, 40, rng) == 2  # holds
    assert curriculum.next_level(2, pace_m * 0.4, 40, rng) == 1
    assert curriculum.next_level(0, 0.0, 40, rng) == 0
    tops = {curriculum.next_level(5, pace_m, 40, rng) for _ in range(50)}
    assert tops <= set(range(6)) and len(tops) > 2  # past the top: a level at random
    assert curriculum.levels == (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)


def test_a_held_curriculum_keeps_every_robot_at_its_difficulty():
    from hexagait.facts import SUCCESS_DISTANCE_M
    from hexagait.terrain import TerrainCurriculum

    held = TerrainCurriculum.parse("steps,gaps@0.8")
    assert held.levels == (0.8,) and str(held) == "steps,gaps@0.8"
    assert TerrainCurriculum.parse(str(held)) == held
    rng = np.random.default_rng(0)
    assert {held.next_level(0, walked, 40, rng) for walked in (0.0, SUCCESS_DISTANCE_M)} == {0}
    tile = held.tile(1, 0, 3, 0)
    assert (tile.kind, tile.difficulty) == ("gaps", 0.8)
    for bad, why in [("steps@hard", "a number in"), ("steps@1.5", "in \\[0, 1\\]")]:
        with pytest.raises(ValueError, match=why):
            TerrainCurriculum.parse(bad)


def test_curriculum_tiles_are_never_evaluation_draws_and_depend_on_the_run_seed():
    from hexagait.terrain import TerrainCurriculum

    curriculum = TerrainCurriculum.parse("rough, gaps")
    assert [curriculum.kind_of(r) for r in range(4)] == ["rough", "gaps", "rough", "gaps"]
    tiles = {curriculum.tile(r, 3, d, s) for r in range(2) for d in range(10) for s in range(3)}
    assert len(tiles) == 2 * 10 * 3 and min(t.seed for t in tiles) >= 1000  # table: 0 to 19
    assert {t.difficulty for t in tiles} == {0.6}
    assert TerrainCurriculum.parse("all").kinds == tuple(DRAWN)
    for bad, why in [("flat", "not one of"), ("", "at least one kind"), ("ice", "not one of")]:
        with pytest.raises(ValueError, match=why):
            TerrainCurriculum.parse(bad)
