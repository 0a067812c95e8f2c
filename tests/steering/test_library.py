import numpy as np

from hexagait.learning.agent import mirror_states
from hexagait.robot.command import WalkCommand
from hexagait.steering.library import PLAN, reused_table


def test_every_reused_gait_is_a_symmetry_of_its_source():
    for name, source, how in PLAN:
        if source is None:
            continue
        command, origin = WalkCommand.parse(name), WalkCommand.parse(source)
        expected = origin.mirrored() if how == "mirror" else origin.reversed()
        assert np.allclose(
            [command.vx, command.vy, command.yaw], [expected.vx, expected.vy, expected.yaw]
        ), name


def test_a_mirrored_table_values_each_pair_as_its_mirror_image():
    rng = np.random.default_rng(0)
    q = rng.standard_normal((729, 729))
    mirrored = reused_table(q, "mirror")
    m = mirror_states()
    s, a = 455, 546
    assert mirrored[m[s], m[a]] == q[s, a]
    assert np.array_equal(reused_table(mirrored, "mirror"), q)
    assert np.array_equal(reused_table(q, "reverse"), q)
