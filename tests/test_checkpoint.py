import numpy as np
import pytest

from hexagait.checkpoint import load_checkpoint, save_checkpoint
from hexagait.learning.agent import QAgent
from hexagait.learning.spaces import action_mask
from hexagait.sim.simulator import TransitionSimulator


@pytest.fixture
def arrays():
    agent = QAgent(action_mask("reduced"), seed=1)
    agent.update(
        np.array([0]), np.array([455]), np.array([0.5]), np.array([455]), np.array([False])
    )
    return agent.state_arrays()


def test_round_trip_and_identical_bytes(tmp_path, arrays):
    first, second = tmp_path / "a.npz", tmp_path / "b.npz"
    save_checkpoint(first, arrays)
    save_checkpoint(second, arrays)
    assert first.read_bytes() == second.read_bytes()
    loaded = load_checkpoint(first)
    np.testing.assert_array_equal(loaded["q"], arrays["q"])
    restored = QAgent(action_mask("reduced"), seed=99)
    restored.load_state(loaded)
    original = QAgent(action_mask("reduced"), seed=1)
    original.load_state(arrays)
    states = np.arange(729)
    assert np.array_equal(restored.select(states), original.select(states))  # acts identically


def test_truncated_checkpoint_is_refused(tmp_path, arrays):
    path = tmp_path / "agent.npz"
    save_checkpoint(path, arrays)
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    with pytest.raises(ValueError, match="corrupt or truncated"):
        load_checkpoint(path)


def test_garbage_is_refused(tmp_path):
    path = tmp_path / "agent.npz"
    path.write_bytes(b"not a checkpoint at all")  # a text file: no talk of pickles
    with pytest.raises(ValueError, match=r"agent\.npz: not a checkpoint \(hexagait writes"):
        load_checkpoint(path)


def test_mismatched_shape_names_both_shapes(tmp_path, arrays):
    path = tmp_path / "agent.npz"
    save_checkpoint(path, {**arrays, "q": np.zeros((10, 10))})
    agent = QAgent(action_mask("reduced"))
    with pytest.raises(ValueError, match=r"q has shape \(10, 10\), expected \(729, 729\)"):
        agent.load_state(load_checkpoint(path))


def test_missing_file_and_wrong_robot_count(tmp_path, arrays):
    with pytest.raises(ValueError, match="no checkpoint there"):
        load_checkpoint(tmp_path / "absent.npz")
    path = tmp_path / "agent.npz"
    save_checkpoint(path, {**arrays, "robot_physics": np.zeros((4, 50))})
    with pytest.raises(ValueError, match="checkpoint has 4 robots, the run has 8"):
        TransitionSimulator(8).load_state(load_checkpoint(path))


def test_each_part_names_what_it_lacks_and_a_mask_from_another_space(tmp_path, arrays):
    path = tmp_path / "agent.npz"
    save_checkpoint(path, arrays)
    with pytest.raises(ValueError, match="lacks robot_commanded, robot_physics, robot_sensed"):
        TransitionSimulator(2).load_state(load_checkpoint(path))
    with pytest.raises(ValueError, match="mask differs"):
        QAgent(action_mask("full")).load_state(load_checkpoint(path))
