import dataclasses
import math

import numpy as np
import pytest

from hexagait.robot.command import (
    COMMAND_NAMES,
    FORWARD,
    WalkCommand,
    stroke_vectors,
    turn_radius_m,
)
from hexagait.robot.footholds import foot_targets_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.legs import LegState
from hexagait.robot.tables import ik_table
from hexagait.sim.hold import stand_check
from hexagait.viz.text import describe_stand_check


def test_translation_strokes_are_parallel_and_equal():
    for heading in (0.0, 45.0, 90.0, 200.0):
        vectors = stroke_vectors(G, WalkCommand.from_heading(heading))
        expected = [np.cos(np.radians(heading)), np.sin(np.radians(heading))]
        np.testing.assert_allclose(vectors, np.tile(expected, (6, 1)), atol=1e-12)


def test_rotation_strokes_are_tangential_and_scale_with_the_radius():
    feet = G.neutral_feet_m()[:, :2]
    vectors = stroke_vectors(G, WalkCommand.parse("turn-left"))
    np.testing.assert_allclose(np.einsum("ij,ij->i", vectors, feet), 0.0, atol=1e-12)
    # Counter-clockwise: z x p, and the farthest foot strokes a whole stroke.
    assert np.all(vectors[:, 0] * feet[:, 1] < 0)
    np.testing.assert_allclose(
        np.hypot(*vectors.T), np.hypot(*feet.T) / turn_radius_m(G), atol=1e-12
    )


def test_forward_gives_the_papers_footholds_exactly():
    neutral = G.neutral_feet_m()
    targets = foot_targets_m(G, FORWARD)
    assert np.array_equal(targets[:, LegState.FRONT, 0], neutral[:, 0] + 0.5 * G.stroke_m)
    assert np.array_equal(targets[:, LegState.BACK, 0], neutral[:, 0] - 0.5 * G.stroke_m)
    assert np.array_equal(targets[:, LegState.FRONT, 1], neutral[:, 1])
    assert np.array_equal(ik_table(G), ik_table(G, WalkCommand(1.0, 0.0, 0.0)))


@pytest.mark.parametrize("name", ["left", "forward-left", "turn-left", "arc-left"])
def test_a_mirrored_commands_table_is_the_mirror_of_the_original(name):
    from hexagait.learning.agent import mirror_states

    command = WalkCommand.parse(name)
    table = ik_table(G, command).reshape(729, 6, 3)
    mirrored = ik_table(G, command.mirrored()).reshape(729, 6, 3)
    image = table[mirror_states()][:, [3, 4, 5, 0, 1, 2]]  # legs swapped L <-> R
    image[..., 0] *= -1.0  # coxa yaw mirrored; femur and tibia pitch unchanged
    np.testing.assert_allclose(mirrored, image, atol=1e-9)


def test_every_library_commands_table_keeps_every_stable_state_standing():
    for name in COMMAND_NAMES:
        check = stand_check(min_margin_m=0.01, duration_s=0.5, command=WalkCommand.parse(name))
        assert check.checked > 400, name
        assert check.standing == check.checked, (name, describe_stand_check(check))


def test_commands_parse_and_refuse_in_one_sentence():
    assert WalkCommand.parse("heading=90") == WalkCommand.from_heading(90.0)
    assert WalkCommand.parse("vx=0.5,yaw=0.5") == WalkCommand(0.5, 0.0, 0.5)
    assert WalkCommand.parse("turn-right").name == "turn-right"
    assert WalkCommand.parse("heading=0,turn=1") == WalkCommand(0.0, 0.0, 1.0)
    assert FORWARD.mirrored() == FORWARD and FORWARD.reversed().name == "backward"
    # Its mirror image has no -0.0 (a sweep and the planner key searches by the text).
    assert [math.copysign(1.0, v) for v in dataclasses.astuple(FORWARD.mirrored())] == [1.0] * 5
    for bad, words in [
        ("sideways", "unknown walking command"),
        ("vx=0", "needs a direction"),
        ("heading=10,vx=1", "not both"),
        ("turn=2", "turn must be in"),
        ("vx=nan", "finite"),
    ]:
        with pytest.raises(ValueError, match=words):
            WalkCommand.parse(bad)


def test_a_command_range_is_parsed_checked_and_drawn_on_its_steps():
    from hexagait.robot.command import CommandRange

    spread = CommandRange.parse("heading=-90..90,turn=-0.2..0.2")
    assert spread.heading_deg == (-90.0, 90.0) and spread.turn == (-0.2, 0.2)
    assert CommandRange.parse("heading=30").heading_deg == (30.0, 30.0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        command = spread.draw(rng)
        assert -90.0 - 1e-9 <= command.heading_deg <= 90.0 + 1e-9
        assert round(command.heading_deg / 15.0, 9).is_integer()
        assert -0.2 - 1e-9 <= command.yaw <= 0.2 + 1e-9
    for bad, words in [
        ("heading=90..-90", "low <= high"),
        ("turn=-2..0", "within"),
        ("speed=1", "unknown command range"),
        ("heading=a..b", "must be numbers"),
    ]:
        with pytest.raises(ValueError, match=words):
            CommandRange.parse(bad)


def test_a_stride_shortens_every_stroke_about_its_neutral_point_and_keeps_the_goal():
    short = WalkCommand.parse("forward,stride=0.25")
    assert short == FORWARD.strided(0.25) and short.name is None
    assert WalkCommand.parse(str(short)) == short
    assert WalkCommand.parse("heading=90,stride=0.5") == WalkCommand.from_heading(90).strided(0.5)
    both = WalkCommand.parse("left,trim=0.2,stride=0.5")
    assert both == WalkCommand(0.0, 1.0, 0.0, 0.2, 0.5)
    assert WalkCommand.parse(str(both)) == both
    assert both.mirrored().stride == both.reversed().stride == both.trimmed(0.0).stride == 0.5
    neutral = G.neutral_feet_m()
    offsets = foot_targets_m(G, short) - neutral[:, None, :]
    full = foot_targets_m(G, FORWARD) - neutral[:, None, :]
    for state in (LegState.FRONT, LegState.BACK):
        np.testing.assert_allclose(offsets[:, state], 0.25 * full[:, state], atol=1e-15)
    np.testing.assert_array_equal(short.twist(G), FORWARD.twist(G))  # progress as before
    for bad in ("forward,stride=0", "forward,stride=1.5"):
        with pytest.raises(ValueError, match=r"stride must be in \(0, 1\]"):
            WalkCommand.parse(bad)


def test_a_trim_turns_the_footholds_and_not_the_goal():
    trimmed = WalkCommand.parse("forward,trim=-0.1")
    assert trimmed == FORWARD.trimmed(-0.1) and trimmed.name is None
    assert WalkCommand.parse(str(trimmed)) == trimmed
    assert WalkCommand.parse("heading=90,trim=0.2") == WalkCommand.from_heading(90).trimmed(0.2)
    # Strokes as the arc (1, 0, -0.1); progress still measured straight ahead.
    arc = WalkCommand(1.0, 0.0, -0.1)
    np.testing.assert_array_equal(stroke_vectors(G, trimmed), stroke_vectors(G, arc))
    np.testing.assert_array_equal(trimmed.twist(G), FORWARD.twist(G))
    assert trimmed.mirrored() == FORWARD.trimmed(0.1)
    for bad, words in [("forward,trim=2", r"trim must be in \[-1, 1\]"), ("forward,yaw=1", "")]:
        with pytest.raises(ValueError, match=words or "unknown walking command"):
            WalkCommand.parse(bad)
