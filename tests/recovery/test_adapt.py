"""Adaptation after a leg fails: diagnosis on the onboard model, a plan, a walk; seeded."""

import dataclasses

import numpy as np
import pytest

from hexagait import facts
from hexagait.gaits import GAITS, cycle_states
from hexagait.learning.config import preset_config
from hexagait.learning.trainer import Trainer
from hexagait.recovery import adapt as ad
from hexagait.robot.command import FORWARD
from hexagait.scenario import Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.states import parse_state

TRIPOD = cycle_states(GAITS["tripod"])


@pytest.fixture(scope="module")
def tripod_run(tmp_path_factory):
    """A run whose greedy policy is the tripod from s0, built without training."""
    run = tmp_path_factory.mktemp("adapt") / "run"
    trainer = Trainer.create(preset_config("default", robots=2, iterations=2), run)
    q = np.where(trainer.agent.mask, 0.0, -np.inf)
    before = [0, TRIPOD[-1], *TRIPOD[:-1]]
    for state, action in zip(before, [TRIPOD[-1], *TRIPOD], strict=True):
        q[state, action] = 1.0
    trainer.agent.q = q
    trainer.checkpoint()
    trainer.release()
    return run


def test_the_unknown_physics_is_seeded_and_within_what_the_robot_believes_possible():
    drawn = [ad.unknown_physics(seed) for seed in range(20)]
    assert ad.unknown_physics(3) == drawn[3]
    for physics in drawn:
        for name, (low, high) in facts.ADAPT_BELIEF.items():
            assert low <= getattr(physics, name) <= high
    assert set(facts.ADAPT_BELIEF) == {"friction", "mass", "strength", "latency_s"}
    assert len({p.friction for p in drawn}) == len({p.latency_s for p in drawn}) == 20
    assert min(p.friction for p in drawn) < 0.7 < 1.3 < max(p.friction for p in drawn)


def test_the_diagnosis_names_the_broken_leg_under_unknown_physics():
    config = SimConfig()
    commanded = [TRIPOD[-1], *TRIPOD, *TRIPOD][:9]
    damaged = Scenario.build(["R1:missing"]).with_physics(ad.unknown_physics(1))
    sensed, forward = ad._replay(damaged, commanded, config)
    belief, agreement, onboard, _ = ad.diagnose(commanded, sensed, forward, config)[-1]
    assert onboard.faults[0].leg == "R1"
    assert belief in ("R1:missing", "R1:stuck:L") and agreement > 0.8
    healthy_sensed, healthy_forward = ad._replay(Scenario(), commanded, config)
    assert ad.diagnose(commanded, healthy_sensed, healthy_forward, config)[-1][0] == "healthy"
    assert len(ad.hypotheses()) == 1 + 6 * 5 + 15  # healthy, one leg broken, two missing
    both = Scenario.build(["L2:missing", "R2:missing"]).with_physics(ad.unknown_physics(1))
    sensed, forward = ad._replay(both, commanded, config)
    belief = ad.diagnose(commanded, sensed, forward, config)[-1][0]
    assert {"L2", "R2"} <= set(belief.replace(":", " ").split())


def test_a_damaged_robot_walks_its_plan_and_does_so_again_for_the_same_seed(tripod_run):
    first = ad.adapt(tripod_run, "L2:missing", budget=60, seed=0)
    again = ad.adapt(tripod_run, "L2:missing", budget=60, seed=0)
    assert first.steps == again.steps and first.plan == again.plan
    assert first.believed in ("L2:missing", "L2:stuck:L")
    assert [s.phase for s in first.steps].count("diagnose") == facts.DIAGNOSIS_TRANSITIONS
    assert len(first.steps) == first.transitions <= 60
    # Walking the plan, the robot moves on: over the plan's walk at least a quarter of
    # the healthy tripod's speed (the plan is a five-legged gait, about 0.4).
    walk = [s for s in first.steps if s.phase == "walk"]
    assert first.speed_m_s(window=len(walk)) > 0.25 * first.healthy_tripod_m_s
    assert all(s.sensed[1] == "L" for s in walk[-10:])  # L2 never carries
    # It holds the heading it stood in (the diagnosis walks straight ahead): each
    # command of its last plan turns the footholds against the error of its mean heading
    # over the stride before (the plan's cycle), not against the sway within it, outside
    # the deadband; and it ends within 5 deg of that heading.
    assert {s.command for s in first.steps if s.phase == "diagnose"} == {"forward"}
    stride = len(first.plan)
    assert facts.DIAGNOSIS_TRANSITIONS <= first.plan_started < len(first.steps)
    assert first.plan_started >= stride
    for t in range(first.plan_started, len(first.steps)):
        yaw = [s.yaw_deg for s in first.steps[t - stride : t]]
        error_deg = first.start_yaw_deg - float(np.mean(yaw))
        turns = first.steps[t].command != "forward"
        assert turns == (abs(error_deg) > facts.HOLD_DEADBAND_DEG), (error_deg, t)
    assert abs(first.heading_drift_deg) <= 5.0
    checked = first.plan_started + (facts.ENTERING_CYCLES + 2) * stride + 1
    assert first.settled_at == min(checked, first.transitions)
    assert first.as_dict()["settled_at"] == first.settled_at
    speed_m_s, drift_deg = first.from_s0  # measured as the planner measures a gait
    assert speed_m_s > 0.25 * first.healthy_tripod_m_s and abs(drift_deg) <= 5.0
    with pytest.raises(ValueError, match="must exceed the diagnosis"):
        ad.adapt(tripod_run, "L2:missing", budget=10)


def _cycle(name):
    from hexagait.analysis.optimum import OptimalCycle

    states = tuple(cycle_states(GAITS[name]))
    zeros = (0.0,) * len(states)
    return OptimalCycle(name, states, states[1:] + states[:1], zeros, zeros, zeros, zeros, 0.4)


def test_the_physics_are_identified_from_the_transitions_already_walked():
    config = SimConfig()
    commanded = [TRIPOD[-1], *TRIPOD, *TRIPOD][:9]
    candidates = ad.physics_candidates()
    assert candidates[0] == Physics() and len(candidates) == 1 + facts.IDENTIFY_DRAWS
    onboard = Scenario.build(["R1:missing"])
    for true in (candidates[7], candidates[0]):
        record = ad._RobotRecord(commanded=commanded, commands=[FORWARD] * len(commanded))
        record.sensed, record.forward = ad._replay(onboard.with_physics(true), commanded, config)
        kept, error_m = ad.identify(onboard, record, config)
        assert kept[0] == true and len(kept) == facts.IDENTIFY_KEPT == len(set(kept))
        assert error_m == pytest.approx(0.0, abs=1e-12)  # its own replay


def test_the_fault_believed_is_the_one_whose_identified_physics_match_the_record():
    # The default run's gait on L2 and R2 missing, on slippery ground: it commands the
    # same state again, sensing one state throughout. Under its best-matching physics L2
    # stuck lifted misses no more of them than the pair; only the pair stands as still.
    config = SimConfig()
    commanded = [parse_state("BFBFBF"), *[parse_state("BFBFLF")] * 11]
    both = Scenario.build(["L2:missing", "R2:missing"]).with_physics(ad.unknown_physics(1))
    record = ad._RobotRecord(commanded=commanded, commands=[FORWARD] * len(commanded))
    record.sensed, record.forward = ad._replay(both, commanded, config)
    (label, _, believed, _), physics = ad.identified_belief(record, config, [])
    assert believed.fault_strings == both.fault_strings, label
    assert physics[0] == ad.identify(believed, record, config)[0][0]


def test_a_walk_that_identifies_other_physics_takes_their_better_plan(monkeypatch):
    from hexagait.analysis.optimum import Found
    from hexagait.learning.config import TrainConfig

    config = TrainConfig()
    onboard, candidates = Scenario(), ad.physics_candidates()
    walking = ad._Plan(Found(_cycle("tripod"), None, 1, True), (Physics(),), 0.07)
    record = ad._RobotRecord(commanded=[TRIPOD[-1], *TRIPOD, *TRIPOD][:9])
    record.commands = [FORWARD] * len(record.commanded)
    record.sensed, record.forward = ad._replay(
        onboard.with_physics(candidates[7]), record.commanded, config.sim
    )
    other = ad._Plan(Found(_cycle("wave"), None, 1, True), (candidates[7],), 0.0)

    def planned_for(expected_m_s):
        def plan(scenario, kept, space, reward, sim):
            assert kept[0] == candidates[7] and scenario == onboard  # the walk's physics
            return dataclasses.replace(other, physics=kept, expected_m_s=expected_m_s)

        return plan

    # Under the physics its walk identifies, the tripod walks about 0.07 m/s: a plan
    # expected to walk 1 m/s replaces it; beside one expected to walk 0.05 it is kept,
    # expecting what it walks under them.
    monkeypatch.setattr(ad, "_plan", planned_for(1.0))
    assert ad._replanned(record, onboard, walking, config).found == other.found
    monkeypatch.setattr(ad, "_plan", planned_for(0.05))
    kept = ad._replanned(record, onboard, walking, config)
    assert ad._same_walk(kept, walking) and kept.physics[0] == candidates[7]
    assert (
        kept.expected_m_s
        == ad._judged(walking, onboard, kept.physics, config.reward, config.sim)[1]
    )
    assert 0.05 < kept.expected_m_s < 0.1
    # Where their plan is the one walking, the walk it was just judged by is its
    # expectation: it is not walked again.
    monkeypatch.setattr(ad, "_plan", lambda *_: dataclasses.replace(kept, expected_m_s=0.06))
    monkeypatch.setattr(ad, "_judged", None)
    same = ad._replanned(record, onboard, walking, config)
    assert ad._same_walk(same, walking) and same.expected_m_s == 0.06
    assert same.physics == kept.physics
    # Where the walk identifies the physics the plan was made for, nothing is planned.
    monkeypatch.setattr(ad, "_plan", None)
    identified = dataclasses.replace(walking, physics=kept.physics)
    assert ad._replanned(record, onboard, identified, config) is None


def test_the_heading_drift_is_the_last_strides_mean_and_the_sway_about_it():
    yaw_deg = [30.0, 10.0, 12.0, 8.0, 13.0, 7.0]  # the last stride of 4 sways about +10
    steps = tuple(
        ad.Step(t + 1, "walk", "b", 1.0, "", "", 0.0, 0.0, y) for t, y in enumerate(yaw_deg)
    )
    adapted = ad.Adaptation(
        **{f.name: None for f in dataclasses.fields(ad.Adaptation)}
        | {"plan": ("a", "b", "c", "d"), "steps": steps, "start_yaw_deg": 0.0}
    )
    assert adapted.heading_drift_deg == pytest.approx(10.0)
    assert adapted.heading_sway_deg == pytest.approx(3.0)
    wrapped = dataclasses.replace(adapted, start_yaw_deg=-350.0)  # the same heading
    assert wrapped.heading_drift_deg == pytest.approx(0.0)


def _walked(speeds_m_s, transition_s=0.4):
    """Steps whose x advances at each of ``speeds_m_s`` in turn."""
    x = np.cumsum(np.asarray(speeds_m_s) * transition_s)
    return [ad.Step(t + 1, "walk", "b", 1.0, "", "", float(v), 0.0, 0.0) for t, v in enumerate(x)]


def test_a_plan_is_dropped_when_slow_and_ends_the_adaptation_when_as_fast_as_expected():
    from hexagait.analysis.optimum import Found

    cycle = _cycle("tripod")  # 4 states, predicted 0.4 m/s on the nominal model
    cycle = dataclasses.replace(cycle, forward_m=(0.16,) * len(cycle.states))
    assert cycle.speed_m_s == pytest.approx(0.4)
    planned = ad._Plan(Found(cycle, None, 1, True), (Physics(),), expected_m_s=0.3)
    config = SimConfig()
    # Checked at each cycle's first transition once the cycle it enters by and two more
    # were walked (13, 17, ...), on the last two: a slow first cycle does not count.
    assert facts.ENTERING_CYCLES == 1
    assert ad._check(_walked([0.1] * 9), 9, planned, 0, config) == ""
    assert ad._check(_walked([0.1] * 12), 12, planned, 0, config) == ""
    assert ad._check(_walked([0.1] * 13), 13, planned, 0, config) == "slow"  # < 0.5 of 0.3
    assert ad._check(_walked([0.0] * 5 + [0.28] * 8), 13, planned, 0, config) == "good"
    # The one-step prediction (0.4) is not the measure: half of it is not slow.
    assert ad._check(_walked([0.18] * 13), 13, planned, 0, config) == ""
    falls = dataclasses.replace(planned, expected_m_s=0.0)  # expected to fall: dropped
    assert ad._check(_walked([0.28] * 13), 13, falls, 0, config) == "slow"
    assert ad._check(_walked([0.1] * 13), 13, planned, facts.MAX_REVISIONS, config) == ""
    assert ad._check(_walked([0.25] * 13), 13, planned, 0, config) == ""  # < 0.9 of 0.3
    assert ad._check(_walked([0.28] * 13), 13, planned, 0, config) == "good"
    assert ad._check(_walked([0.28] * 14), 14, planned, 0, config) == ""  # not at a check


def test_a_damaged_robot_under_given_physics(tripod_run):
    # The same robot as above (its searches on nominal physics are cached), on a
    # slippery floor with a frame of latency that the seed would not draw.
    physics = Physics.parse("friction=0.5,latency_s=0.03")
    adapted = ad.adapt(tripod_run, "L2:missing", budget=40, seed=3, physics=physics)
    assert adapted.physics == str(physics) and adapted.fault == "L2:missing"
    assert adapted.physics != str(ad.unknown_physics(3))
    assert adapted.transitions <= 40 and adapted.as_dict()["transitions"] == adapted.transitions
    assert adapted.identified in {str(p) for p in ad.physics_candidates()}
    walk = [s for s in adapted.steps if s.phase == "walk"]
    assert walk[-1].x > walk[0].x  # it walks on under physics it was not told


def test_a_study_keeps_a_robot_and_its_mirror_image_on_one_worker_where_it_can():
    faults = ["L1:missing", "R1:missing", "L2:missing,R2:missing"]
    jobs = [("run", fault, seed, 300, None, None) for fault in faults for seed in (0, 1)]
    assert ad._batches(jobs, 2) == [[0, 1, 2, 3], [4, 5]]  # L1 and R1 together
    assert ad._batches(jobs, 4) == [[i] for i in range(6)]  # too few pairs: a job each
    with pytest.raises(ValueError, match="must exceed the diagnosis"):
        ad.adaptation_study("run", faults, [0], budget=facts.DIAGNOSIS_TRANSITIONS, workers=2)
