from hexagait.analysis.rollout import scripted_policy


def test_a_scripted_policy_plays_its_prefix_once_then_loops_whatever_it_senses():
    policy = scripted_policy([5, 6, 7], prefix=[1])
    assert [policy(sensed) for sensed in range(8)] == [1, 5, 6, 7, 5, 6, 7, 5]
    assert [scripted_policy([3, 4])(0) for _ in range(2)] == [3, 3]  # each policy counts alone
