import numpy as np
import pytest

from hexagait.gaits import GAITS, cycle_states
from hexagait.learning.spaces import SPACES, action_mask, removal_report
from hexagait.states import N_STATES, parse_state


@pytest.mark.parametrize("space", list(SPACES))
def test_no_state_is_a_dead_end(space):
    mask = action_mask(space)
    assert mask.shape == (N_STATES, N_STATES)
    assert mask.any(axis=1).all()
    assert not mask.flags.writeable


def test_full_space_is_the_papers_literal_table():
    assert action_mask("full").all()


def test_reduced_space_keeps_the_tripod_and_lets_s0_stand_up():
    mask = action_mask("reduced")
    cycle = cycle_states(GAITS["tripod"])
    for before, after in zip([cycle[-1], *cycle[:-1]], cycle, strict=True):
        assert mask[before, after]
    assert mask[0, parse_state("FBFBFB")] and mask[0].sum() == 64  # stand up on six feet
    assert not mask[parse_state("FBFBFB"), parse_state("FFFFFF")]  # drags three feet forward
    assert not mask[parse_state("BLBLBL"), parse_state("LFLFLF")]  # no feet carry the body


def test_removal_shares_are_reported():
    rows = dict(removal_report("reduced"))
    # One of the 9 (from, to) moves of a leg is a drag: pairs with none keep (8/9)^6.
    assert rows["no_drag"] == pytest.approx(1 - (8 / 9) ** 6, abs=1e-12)
    assert 0.9 < rows["reduced (all together)"] < 1.0
    assert np.isclose(
        dict(removal_report("stable"))["stable (all together)"], rows["stable_target"]
    )


def test_unknown_space_is_refused():
    with pytest.raises(ValueError, match="unknown space 'tiny'"):
        action_mask("tiny")


def test_a_trim_leaves_the_space_as_its_untrimmed_commands():
    from hexagait.robot.command import FORWARD

    trimmed = action_mask("reduced", command=FORWARD.trimmed(-0.1))
    assert np.array_equal(trimmed, action_mask("reduced"))
