import numpy as np
import pytest

from hexagait import states as st
from hexagait.analysis.terrain import _foot_world_z
from hexagait.facts import FOOTHOLD_SHARES, GAP_FOOT_DEPTH_M
from hexagait.gaits import tripod_from_s0
from hexagait.robot.footholds import candidate_footholds_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.legs import LegState
from hexagait.scenario import Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.ground import Ground, choose_footholds, held_off_holes, sense_ground
from hexagait.sim.simulator import TransitionSimulator
from hexagait.terrain import Terrain

L1, FRONT = 0, LegState.FRONT
UPRIGHT = np.array([[0.0, 0.0, G.body_height_m, 1.0, 0.0, 0.0, 0.0]])
LEVEL = np.zeros((1, 3))  # the ground stood on: z = 0
STAND, L1_LIFTED = st.parse_state("FBFBFB"), st.parse_state("LBFBFB")


def front_candidates():
    """Every leg's FRONT footholds from an upright body at the origin, (1, 6, K, 3)."""
    return candidate_footholds_m(G)[None, :, FRONT]


def sensed_upright(terrain, noise=None, rng=None):
    """The ground under every FRONT foothold of an upright body at the origin, (1, 6, K)."""
    commands = [Scenario().command]
    return sense_ground([terrain], UPRIGHT, front_candidates(), LEVEL, G, commands, noise, rng)


def test_candidate_footholds_lie_along_the_stroke_the_paper_s_first():
    candidates = candidate_footholds_m(G)
    assert candidates.shape == (6, 3, len(FOOTHOLD_SHARES), 3)
    front, back = candidates[:, LegState.FRONT, 0], candidates[:, LegState.BACK, 0]
    stroke = front - back
    for choice, share in enumerate(FOOTHOLD_SHARES):
        np.testing.assert_allclose(candidates[:, FRONT, choice], front + share * stroke)
    assert np.all(candidates[:, LegState.LIFTED] == candidates[:, LegState.LIFTED, :1])


def test_a_hole_under_a_foothold_is_sensed_as_a_hole_and_flat_ground_as_support(crafted_ground):
    x, y = front_candidates()[0, L1, 0, :2]
    # a hole 3 cm along x under L1's own foothold, deeper than the leg reaches
    scenario = crafted_ground((x - 0.015, x + 0.015, y - 0.05, y + 0.05, -0.2))
    ground = sensed_upright(scenario.terrain)
    assert ground[0, L1, 0] == Ground.HOLE
    # the farthest choice, 2.7 cm ahead, is off the hole; every other leg stands on support
    assert ground[0, L1, FOOTHOLD_SHARES.index(0.45)] == Ground.SUPPORT
    assert np.all(ground[0, 1:] == Ground.SUPPORT)
    assert choose_footholds(ground)[0, L1] == FOOTHOLD_SHARES.index(0.45)
    assert np.all(sensed_upright(Terrain()) == Ground.SUPPORT)


def test_ground_higher_than_a_lifted_foot_clears_is_sensed_as_high(crafted_ground):
    x, y = front_candidates()[0, L1, 0, :2]
    scenario = crafted_ground((x - 0.1, x + 0.1, y - 0.05, y + 0.05, 0.06))  # a 6 cm block
    ground = sensed_upright(scenario.terrain)
    assert np.all(ground[0, L1] == Ground.HIGH)
    assert choose_footholds(ground)[0, L1] == 0  # none is support: the paper's foothold


def test_noisy_heights_are_the_same_for_the_same_seed_and_keep_flat_ground_support(crafted_ground):
    scenario = crafted_ground()
    noise = np.array([0.005])

    def sensed(seed):
        return sensed_upright(scenario.terrain, noise, np.random.default_rng(seed))

    np.testing.assert_array_equal(sensed(3), sensed(3))
    assert np.all(sensed(3) == Ground.SUPPORT)  # 5 mm of noise against 5 cm margins
    with pytest.raises(ValueError, match="generator"):
        sensed_upright(scenario.terrain, noise)


def test_the_simulator_senses_the_ground_ahead_the_same_for_the_same_seed(crafted_ground):
    x, y = front_candidates()[0, L1, 0, :2]
    scenario = crafted_ground((x - 0.015, x + 0.015, y - 0.05, y + 0.05, -0.2))
    noisy = scenario.with_physics(Physics(height_noise_m=0.004))
    ahead = []
    for _ in range(2):
        simulator = TransitionSimulator(1, SimConfig(footholds="chosen"), noisy, seed=5)
        simulator.reset(np.array([0]), np.array([L1_LIFTED]))
        ahead.append(simulator.ground_ahead(np.array([STAND])))
        simulator.close()
    np.testing.assert_array_equal(ahead[0], ahead[1])
    assert ahead[0][0, L1, 0] == Ground.HOLE


def test_a_masked_command_never_puts_a_foot_on_a_sensed_hole():
    commanded = np.array([L1_LIFTED, L1_LIFTED])
    targets = np.array([STAND, STAND])
    ground = np.zeros((2, 6, len(FOOTHOLD_SHARES)), dtype=np.int8)
    ground[0, L1] = Ground.HOLE  # robot 0: no foothold of L1 is support
    ground[1, L1, 0] = Ground.HOLE  # robot 1: the paper's is not, the others are
    held = held_off_holes(commanded, targets, ground)
    assert st.state_string(held[0]) == "LBFBFB"  # L1 stays lifted, the rest as commanded
    assert held[1] == STAND
    assert choose_footholds(ground)[1, L1] == 1


def test_landing_feet_of_a_masked_walk_go_only_where_support_was_sensed():
    """Random commands on broken ground: every foot put down lands on a foothold sensed
    as support just before (or is held up)."""
    scenario = Scenario.build(terrain="stones:0.8:1")
    simulator = TransitionSimulator(4, SimConfig(footholds="masked"), scenario, seed=2)
    rng = np.random.default_rng(0)
    robots = np.arange(4)
    simulator.reset(robots, np.full(4, STAND))
    legs = st.state_legs_table()
    landed = 0
    try:
        for _ in range(12):
            actions = rng.integers(0, 729, size=4)
            before = legs[simulator.commanded].copy()
            ground = simulator.ground_ahead(actions)
            simulator.step(actions)
            after = legs[simulator.commanded]
            placed = (before == LegState.LIFTED) & (after != LegState.LIFTED)
            chosen = simulator.reflex.foothold
            sensed = np.take_along_axis(ground, chosen[..., None].astype(np.int64), axis=2)[..., 0]
            assert np.all(sensed[placed] == Ground.SUPPORT)
            landed += int(placed.sum())
    finally:
        simulator.close()
    assert landed > 10  # the walk did put feet down


def walk_tripod(footholds: str, terrain: Terrain, transitions: int) -> tuple[float, int]:
    """The scripted tripod from s0: how far it got, and how many times a foot commanded to
    the ground ended a transition in a gap."""
    simulator = TransitionSimulator(1, SimConfig(footholds=footholds), Scenario(terrain=terrain))
    sensed = simulator.reset(np.array([0]), np.array([0]))
    policy, in_gap = tripod_from_s0(), 0
    legs = st.state_legs_table()
    try:
        for _ in range(transitions):
            m = simulator.step(np.array([policy(int(sensed[0]))]))
            sensed = m.sensed_state
            feet_z = _foot_world_z(
                simulator.physics, simulator.last_sensordata[:, -1], simulator.layout.foot_position
            )
            down = legs[simulator.commanded] != LegState.LIFTED
            in_gap += int(((feet_z < -GAP_FOOT_DEPTH_M) & down).sum())
    finally:
        simulator.close()
    return float(m.x[0]), in_gap


def test_the_masked_tripod_crosses_a_10_cm_gap_that_the_blind_tripod_steps_into():
    gap = Terrain("gaps", 0.625, 0)  # 10 cm gaps, the first from 0.43 to 0.53 m
    _, in_gap_blind = walk_tripod("fixed", gap, 40)
    x_masked, in_gap_masked = walk_tripod("masked", gap, 40)
    assert in_gap_blind > 0
    assert in_gap_masked == 0
    assert x_masked > 0.53 + 0.21  # its hind feet, 0.21 m behind its centre, are past it


def test_a_checkpoint_keeps_each_foot_on_its_foothold_and_an_older_one_stands_on_the_papers():
    scenario = Scenario.build(terrain="rough:0.2:3")
    config = SimConfig(footholds="chosen")
    robots = np.arange(2)

    def simulator():
        made = TransitionSimulator(2, config, scenario, seed=1)
        made.reset(robots, np.full(2, STAND))
        return made

    first = simulator()
    first.step(np.full(2, L1_LIFTED))
    first.step(np.full(2, STAND), footholds=np.array([[3, 0, 0, 0, 0, 0], [4, 0, 0, 0, 0, 0]]))
    arrays = first.state_arrays()
    assert arrays["reflex_foothold"][:, L1].tolist() == [3, 4]
    restored = simulator()
    restored.load_state(arrays)
    for walker in (first, restored):
        walker.step(np.full(2, st.parse_state("BFBFBF")))  # L1 strokes on its chosen foothold
    np.testing.assert_array_equal(first.physics, restored.physics)
    older = simulator()
    older.load_state({k: v for k, v in arrays.items() if k != "reflex_foothold"})
    assert not older.reflex.foothold.any()
    for made in (first, restored, older):
        made.close()


def test_noisy_heights_on_flat_ground_move_no_foot_and_mask_none():
    """Without the reflex (flat ground) the feet land where the paper puts them, however
    the noise makes the ground look."""
    noisy = Scenario(physics=Physics(height_noise_m=0.05))
    simulator = TransitionSimulator(1, SimConfig(footholds="masked"), noisy, seed=4)
    simulator.reset(np.array([0]), np.array([STAND]))
    try:
        for target in ("BLBLBL", "BFBFBF", "LBLBLB", "FBFBFB") * 2:
            simulator.step(np.array([st.parse_state(target)]))
            assert st.state_string(int(simulator.commanded[0])) == target
    finally:
        simulator.close()
    assert simulator.reflex is None


def test_a_landing_held_up_is_the_reflexs_own_and_the_state_stays_the_target_told():
    config = SimConfig(footholds="masked", state="commanded")
    simulator = TransitionSimulator(1, config, Scenario(terrain=Terrain("gaps", 0.625, 0)))
    observed = simulator.reset(np.array([0]), np.array([0]))
    policy, held = tripod_from_s0(), 0
    try:
        for _ in range(30):
            action = policy(int(observed[0]))
            simulator.step(np.array([action]))
            observed = simulator.observed
            assert observed[0] == action
            held += int(simulator.commanded[0] != action)  # the servos: the leg held up
    finally:
        simulator.close()
    assert held > 0
