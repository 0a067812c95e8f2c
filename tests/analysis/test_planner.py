import dataclasses
import os

import numpy as np
import pytest

from hexagait.analysis.optimum import OptimalCycle, TransitionGraph
from hexagait.analysis.planner import Candidate, choose, toward_cycle
from hexagait.learning.agent import QAgent
from hexagait.learning.config import FREE_FRAME_SIM
from hexagait.learning.planning import PlannerConfig
from hexagait.states import N_STATES
from hexagait.viz.text import plan_text
from hexagait.walk import Walk


def _graph(edges: list[tuple[int, int, int, bool]]) -> TransitionGraph:
    source, action, target, safe = (np.array(column) for column in zip(*edges, strict=True))
    zeros = np.zeros(len(edges))
    return TransitionGraph(
        source, action, target, zeros, zeros, zeros, zeros, safe.astype(bool), np.unique(source)
    )


def _cycle(states: tuple[int, ...], actions: tuple[int, ...]) -> OptimalCycle:
    zeros = (0.0,) * len(states)
    return OptimalCycle("reward", states, actions, zeros, zeros, zeros, zeros, 0.4)


def test_the_way_onto_a_cycle_is_its_actions_there_and_shortest_ways_elsewhere():
    # Cycle 10 -> 11 -> 10. 0 (s0) stands up to 5 (the belly touches: unsafe, kept),
    # 5 reaches 10 in one step or via 6; 7 reaches 10 only through an unsafe edge.
    graph = _graph(
        [
            (10, 111, 11, True),
            (11, 110, 10, True),
            (0, 105, 5, False),
            (5, 106, 6, True),
            (5, 110, 10, True),
            (6, 110, 10, True),
            (7, 110, 10, False),
        ]
    )
    policy = toward_cycle(graph, _cycle((10, 11), (111, 110)))
    assert policy == {10: 111, 11: 110, 5: 110, 6: 110, 0: 105}


def test_an_imprinted_plan_is_the_greedy_choice_and_nothing_else_changes():
    mask = np.ones((N_STATES, N_STATES), dtype=bool)
    mask[3, 4] = False
    agent = QAgent(mask, initial_q=2.0)
    agent.q[1, 7] = 5.0
    before = agent.q.copy()
    agent.imprint({1: 2, 9: 9})
    assert agent.greedy(np.array([1, 9])).tolist() == [2, 9]
    changed = np.argwhere(agent.q != before).tolist()
    assert changed == [[1, 2], [9, 9]]
    with pytest.raises(ValueError, match="not in this agent's space"):
        agent.imprint({3: 4})


def _walk(x_m: np.ndarray, y_m: np.ndarray, yaw_deg: np.ndarray, reward: float) -> Walk:
    t = len(x_m)
    zeros = np.zeros(t)
    return Walk(
        start=0,
        start_x=0.0,
        start_y=0.0,
        start_yaw_deg=0.0,
        commanded=np.zeros(t, dtype=int),
        sensed=np.zeros(t, dtype=int),
        reward=np.full(t, reward),
        x=x_m,
        y=y_m,
        yaw_deg=yaw_deg,
        tilt_deg=zeros,
        min_height=zeros,
        progress=np.diff(x_m, prepend=0.0),
        forward=np.diff(x_m, prepend=0.0),
        turn_deg=np.diff(yaw_deg, prepend=0.0),
        body_contact=np.zeros(t, dtype=bool),
        fallen=np.zeros(t, dtype=bool),
        unstable=np.zeros(t, dtype=bool),
        foot_slip_m=np.zeros((t, 6)),
        actuator_work_j=zeros,
        positive_work_j=zeros,
        electrical_energy_j=zeros,
        friction_work_j=zeros,
        transition_s=0.4,
    )


def test_the_planner_keeps_the_straight_walk_over_a_better_rewarded_spiral_or_crawl():
    steps = np.arange(1, 121)
    straight = _walk(0.03 * steps, 0.0 * steps, 0.01 * steps, reward=-0.05)
    # A spiral: 1 deg a transition, 3 cm a transition (0.29 m radius)...
    heading = np.radians(steps)
    spiral = _walk(
        np.cumsum(0.03 * np.cos(heading)), np.cumsum(0.03 * np.sin(heading)), steps * 1.0, -0.03
    )
    # ...and a crawl that turns 3 deg going 6 cm (1.1 m radius).
    crawl = _walk(0.0005 * steps, 0.0 * steps, 0.025 * steps, reward=-0.04)
    candidates = [
        Candidate("spiral", spiral, {}),
        Candidate("crawl", crawl, {}),
        Candidate("straight", straight, {1: 2}),
    ]
    assert [c.straight for c in candidates] == [False, False, True]
    assert choose(candidates).name == "straight"
    # Among straight walks the fastest, however rewarded: the fault issue's yardstick.
    slower = _walk(0.02 * steps, 0.0 * steps, 0.0 * steps, reward=0.2)
    assert choose([Candidate("slower", slower, {}), *candidates]).name == "straight"
    # A wide turn is still not straight past 5 deg over the walk (6 deg over 3.6 m).
    wide = _walk(0.03 * steps, 0.0 * steps, 0.05 * steps, reward=-0.05)
    assert Candidate("wide", wide, {}).summary.turning_radius_m > 5.0
    assert not Candidate("wide", wide, {}).straight
    # Where nothing walks straight, the learner's own objective decides.
    assert choose(candidates[:2]).name == "spiral"
    fallen = dataclasses.replace(straight, fallen=np.r_[True, np.zeros(119, dtype=bool)])
    assert not Candidate("fell", fallen, {}).straight


def test_a_robot_is_searched_once_for_all_its_seeds(monkeypatch):
    from hexagait.analysis import planner
    from hexagait.learning.config import preset_config
    from hexagait.scenario import Scenario

    searched = []

    def graph_of(space, reward, scenario, sim):
        searched.append(scenario.fault_strings)
        return _graph([(1, 2, 2, True), (2, 1, 1, True)])

    monkeypatch.setattr(planner, "_searched", {})  # the fakes must not outlive the test
    monkeypatch.setattr(planner, "transition_graph", graph_of)
    monkeypatch.setattr(planner, "refined_best", lambda *args, **kwargs: None)
    broken = Scenario.build(["L2:missing"])
    for seed in (0, 1, 2):
        planner._search(preset_config("default", seed=seed, scenario=broken))
    assert searched == [("L2:missing",)]
    planner._search(preset_config("default", seed=0))
    assert searched == [("L2:missing",), ()]


def test_the_searches_ahead_run_in_worker_processes_into_the_cache(monkeypatch):
    # Real worker processes (spawned), with the key as the search: each robot not searched
    # yet is searched once, a seed of a robot searched is not, and the cache keeps order.
    from hexagait.analysis import planner
    from hexagait.learning.config import preset_config
    from hexagait.scenario import Scenario

    robots = [Scenario.build(faults) for faults in (["L2:missing"], ["L3:missing"], [])]
    configs = [preset_config("default", seed=s, scenario=r) for s, r in enumerate(robots)]
    keys = [planner._search_key(c) for c in configs]
    monkeypatch.setattr(planner, "_searched", {keys[2]: "searched before"})
    monkeypatch.setenv(planner.SEARCH_WORKERS_VARIABLE, "2")
    again = dataclasses.replace(configs[0], seed=7)
    planner._search_ahead([*configs, again], search=planner._search_key)
    assert planner._searched == {keys[2]: "searched before", keys[0]: keys[0], keys[1]: keys[1]}


def test_a_runs_search_workers_are_what_the_environment_says_one_where_unsaid(monkeypatch):
    from hexagait.analysis import planner

    monkeypatch.delenv(planner.SEARCH_WORKERS_VARIABLE)
    assert planner.search_workers() == 1  # a script's own process: no worker imports it
    monkeypatch.setenv(planner.SEARCH_WORKERS_VARIABLE, "3")
    assert planner.search_workers() == 3
    for bad in ("0", "two", "-1"):
        monkeypatch.setenv(planner.SEARCH_WORKERS_VARIABLE, bad)
        with pytest.raises(ValueError, match="HEXAGAIT_SEARCH_WORKERS must be a count"):
            planner.search_workers()
    monkeypatch.setenv(planner.SEARCH_WORKERS_VARIABLE, "3")
    with planner.searching_alone():  # a sweep's task: one core
        assert planner.search_workers() == 1
    assert planner.search_workers() == 3
    monkeypatch.delenv(planner.SEARCH_WORKERS_VARIABLE)
    with planner.searching_alone():
        pass
    assert planner.SEARCH_WORKERS_VARIABLE not in os.environ


def test_where_the_fastest_walk_turns_the_planner_trims_against_its_drift(monkeypatch):
    from hexagait.analysis import planner
    from hexagait.learning.config import preset_config
    from hexagait.scenario import Scenario

    steps = np.arange(1, 121)
    # Untrimmed the robot turns 40 deg left; trimmed it walks (m a transition, deg):
    walks = {0.0: (0.03, 40.0), -0.06: (0.02, 4.0), -0.11: (0.03, -1.0), -0.17: (0.03, -30.0)}
    trims = []

    def walked(agent, config, policy):
        trim = config.scenario.command.trim
        trims.append(trim)
        step_m, drift_deg = walks[trim]
        walk = _walk(step_m * steps, 0.0 * steps, drift_deg * steps / 120, reward=0.1)
        return dataclasses.replace(walk, command=config.scenario.command)

    graph = _graph([(1, 2, 2, True), (2, 1, 1, True)])
    monkeypatch.setattr(planner, "_search", lambda config: (graph, {}, graph.edges))
    monkeypatch.setattr(planner, "_walk", walked)
    config = preset_config("default", scenario=Scenario.build(["L1:stuck:F"]))
    agent = QAgent(np.ones((N_STATES, N_STATES), bool))
    chosen, candidates, _ = planner.plan(agent, config)
    # Around the cancelling trim (40 / 360), smallest first, past the first straight walk
    # to a faster one, and no further than where everything turns the other way.
    assert planner.trims(40.0, 120) == [-0.06, -0.11, -0.17]
    assert trims == [0.0, -0.06, -0.11]
    assert chosen.name == "learned, trim -0.11" and chosen.trim == -0.11 and chosen.straight
    assert [c.straight for c in candidates] == [False, True, True]
    # A robot whose fastest walk is straight is not trimmed; nor one turning too little.
    walks[0.0] = (0.03, 4.0)
    trims.clear()
    assert planner.plan(agent, config)[0].trim == 0.0 and trims == [0.0]
    assert planner.trims(-10.0, 120) == [0.01, 0.03, 0.04]
    assert planner.trims(0.5, 120) == [] and planner.trims(-400.0, 60) == [1.0]
    # The run's [planner] table sets the ladder: coarser steps, other shares.
    coarse = PlannerConfig(trim_step=0.05, trim_shares=(1.0, 2.0))
    assert planner.trims(40.0, 120, coarse) == [-0.1, -0.2]


def test_a_lopsided_robot_also_weighs_its_mirror_images_search_mirrored(monkeypatch):
    from hexagait.analysis import planner
    from hexagait.analysis.optimum import Found
    from hexagait.learning.agent import mirror_states
    from hexagait.learning.config import preset_config
    from hexagait.scenario import Scenario
    from hexagait.states import parse_state

    a, b = parse_state("FBLBFB"), parse_state("BFBFBL")
    searched = []

    def search(config):
        searched.append((*config.scenario.fault_strings, config.sim.state))
        found = Found(_cycle((a, b), (b, a)), None, 1, True)
        graph = _graph([(a, b, b, True), (b, a, a, True)])
        return graph, {"reward": found}, graph.edges

    imprinted = []

    def walked(agent, config, policy):
        imprinted.append((dict(policy), config.sim.state))
        steps = np.arange(1, 121)
        return _walk(0.03 * steps, 0.0 * steps, 0.0 * steps, reward=0.1)

    monkeypatch.setattr(planner, "_search", search)
    monkeypatch.setattr(planner, "_walk", walked)
    config = preset_config("default", scenario=Scenario.build(["L1:stuck:L"]))
    agent = QAgent(np.ones((N_STATES, N_STATES), bool))
    _, candidates, _ = planner.plan(agent, config)
    # The robot and its image, as sensed, then both in the free gait's frame.
    assert searched == [
        ("L1:stuck:L", "sensed"),
        ("R1:stuck:L", "sensed"),
        ("L1:stuck:L", "commanded"),
        ("R1:stuck:L", "commanded"),
    ]
    assert [c.name for c in candidates] == [
        "learned",
        "search, most reward",
        "search, most reward, mirrored",
        "search, most reward, free frame",
        "search, most reward, free frame, mirrored",
    ]
    m = mirror_states()
    mirrored = {int(m[a]): int(m[b]), int(m[b]): int(m[a])}
    assert imprinted[2] == (mirrored, "sensed") and imprinted[4] == (mirrored, "commanded")
    assert [c.sim for c in candidates[3:]] == [FREE_FRAME_SIM, FREE_FRAME_SIM]
    # A robot that is its own mirror image is searched once a frame; none in the free
    # frame where the planner does not weigh it, or the run is in it already.
    searched.clear()
    planner.plan(agent, preset_config("default"))
    assert searched == [("sensed",), ("commanded",)]
    searched.clear()
    planner.plan(agent, preset_config("default", planner=PlannerConfig(kind="search")))
    framed = PlannerConfig(kind="search", free_frame=True)
    planner.plan(agent, preset_config("free", planner=framed))
    assert searched == [("sensed",), ("commanded",)]


def test_a_turning_candidate_faster_than_every_straight_one_is_steered_by_secant(monkeypatch):
    from hexagait.analysis import planner
    from hexagait.learning.config import preset_config
    from hexagait.scenario import Scenario

    steps = np.arange(1, 121)
    # The policy turns -20 deg at trim 0 and 800 deg more per unit of trim (steeper than
    # the planner's 360), a little slower the more it is trimmed.
    walked = []

    def walk_at(trim, step_m=None, drift_deg=None):
        step_m = 0.03 - 0.05 * abs(trim) if step_m is None else step_m
        drift_deg = -20.0 + 800.0 * trim if drift_deg is None else drift_deg
        return _walk(step_m * steps, 0.0 * steps, drift_deg * steps / 120, reward=0.1)

    def walk(agent, config, policy):
        trim = config.scenario.command.trim
        walked.append((trim, dict(policy)))
        return dataclasses.replace(walk_at(trim), command=config.scenario.command)

    monkeypatch.setattr(planner, "_walk", walk)
    config = preset_config("default", scenario=Scenario.build(["L3:stuck:L"]))
    agent = QAgent(np.ones((N_STATES, N_STATES), bool))
    turning = Candidate("search, most reward", walk_at(0.0), {1: 2})
    straight = Candidate("search, fastest straight", walk_at(0.0, 0.02, 1.0), {3: 4})
    slower = Candidate("learned", walk_at(0.0, 0.015, 30.0), {})
    steered = planner._steered(agent, config, [slower, straight, turning])
    # 20 / 360 = 0.06 on the step turns it +28 deg; the secant's root of (0, -20) and
    # (0.06, +28) is 0.025, on the step 0.02, where it walks straight (-4 deg).
    assert walked == [(0.06, {1: 2}), (0.02, {1: 2})]
    assert [c.name for c in steered] == [
        "search, most reward, steered to +0.06",
        "search, most reward, steered to +0.02",
    ]
    assert [c.trim for c in steered] == [0.06, 0.02]
    assert steered[-1].straight and steered[-1].policy == {1: 2}
    assert steered[-1].summary.speed_m_s > straight.summary.speed_m_s
    assert planner.choose([slower, straight, turning, *steered]) is steered[-1]
    # Nothing is steered where the straight walk is the fastest, nor a walk that fell.
    walked.clear()
    assert planner._steered(agent, config, [straight, slower]) == []
    fell = dataclasses.replace(walk_at(0.0), fallen=np.ones(120, dtype=bool))
    assert planner._steered(agent, config, [straight, Candidate("x", fell, {})]) == []
    assert walked == []


def test_a_domain_randomised_run_keeps_the_straight_walk_that_holds_up_under_drawn_physics(
    monkeypatch,
):
    from hexagait.analysis import planner
    from hexagait.analysis.optimum import Found
    from hexagait.learning.config import preset_config
    from hexagait.states import parse_state

    a, b = parse_state("FBLBFB"), parse_state("BFBFBL")
    graph = _graph([(a, b, b, True), (b, a, a, True)])
    found = Found(_cycle((a, b), (b, a)), None, 1, True)
    monkeypatch.setattr(planner, "_search", lambda config: (graph, {"reward": found}, 10))
    steps = np.arange(1, 121)

    def walked(agent, config, policy):  # the search's gait is the faster on the nominal robot
        step_m = 0.03 if policy else 0.02
        return _walk(step_m * steps, 0.0 * steps, 0.0 * steps, reward=0.1)

    expected = []

    def under_drawn_physics(gait, variations, transitions):
        expected.append((gait.name, len(variations), transitions))
        return 0.01 if gait.name == "search, most reward" else 0.04  # ...and stalls there

    monkeypatch.setattr(planner, "_walk", walked)
    monkeypatch.setattr(planner, "expected_speed_m_s", under_drawn_physics)
    agent = QAgent(np.ones((N_STATES, N_STATES), bool))
    config = preset_config("default", planner=PlannerConfig(kind="search"))  # as sensed alone
    chosen, candidates, simulated = planner.plan(agent, config)
    assert chosen.name == "search, most reward" and expected == []
    assert "drawn physics" not in plan_text(
        {"planning_transitions": 1, "chosen": "x", "candidates": [c.record() for c in candidates]}
    )
    randomised = config.replaced(randomize_physics=True)
    chosen, candidates, simulated_dr = planner.plan(agent, randomised)
    assert chosen.name == "learned" and chosen.expected_speed_m_s == 0.04
    assert expected == [("learned", 16, 120), ("search, most reward", 16, 120)]
    assert simulated_dr == simulated + 2 * 17 * 120
    records = [c.record() for c in candidates]
    assert [r["expected_speed_m_s"] for r in records] == [0.04, 0.01]
    text = plan_text({"planning_transitions": 1, "chosen": "learned", "candidates": records})
    assert "0.0100 m/s under drawn physics" in text
    # A walk that is not straight is not walked again: nothing ranks it by speed.
    spiral = Candidate("spiral", _walk(0.03 * steps, 0.0 * steps, 1.0 * steps, 0.1), {})
    assert planner._expected(agent, randomised, [spiral]) == ([spiral], 0)


def test_the_speed_expected_under_drawn_physics_is_measured_under_them():
    from hexagait.analysis import planner
    from hexagait.gaits import GAITS, cycle_states
    from hexagait.learning.config import preset_config
    from hexagait.states import parse_state

    config = preset_config("default").replaced(randomize_physics=True)
    cycle = cycle_states(GAITS["tripod"])
    policy = dict(zip(cycle, [*cycle[1:], cycle[0]], strict=True)) | {0: parse_state("FBFBFB")}
    agent = QAgent(np.ones((N_STATES, N_STATES), bool))
    tripod = Candidate("tripod", planner._walk(agent, config, policy), policy)
    assert tripod.straight
    (measured,), cost = planner._expected(agent, config, [tripod])
    # A policy that knows only the tripod's four states walks on from wherever other
    # physics leave it at random (6 of 16 draws here): it can expect less than it walks
    # on the nominal robot, where it never leaves them.
    assert 0.5 < measured.expected_speed_m_s / tripod.summary.speed_m_s < 0.9
    assert cost == 17 * 120


def test_the_plan_says_why_it_kept_its_gait():
    from hexagait.viz.text import choice_reason

    learned = {"name": "learned", "straight": False}
    search = {"name": "search, straight", "straight": True}
    assert choice_reason({"candidates": [learned, search]}) == (
        "the fastest straight walk from s0 (1 of 2 walk straight)"
    )
    drawn = [{**c, "expected_speed_m_s": 0.01} for c in (learned, search)]
    assert "under drawn physics" in choice_reason({"candidates": drawn})
    assert choice_reason({"candidates": [learned]}).startswith("no candidate walks straight")


def test_the_free_frames_gait_is_its_orbit_from_s0_walked_as_its_learner_walks_it():
    """In the free gait's frame the state is the target last commanded: the greedy orbit
    from s0, imprinted into the run's table, walks as the free learner's own table does."""
    from hexagait.analysis import planner
    from hexagait.env import HexapodGaitEnv
    from hexagait.gaits import tripod_from_s0
    from hexagait.learning.agent import greedy_policy, make_agent, mirror_states
    from hexagait.learning.config import FREE_FRAME_SIM, preset_config
    from hexagait.scenario import Scenario
    from hexagait.states import state_string
    from hexagait.walk import walk_policy

    config = preset_config("default", scenario=Scenario.build(["L1:missing"]))
    tripod, orbit, state = tripod_from_s0(), {}, 0
    while state not in orbit:
        orbit[state] = state = tripod(state)
    free, run = make_agent(config), make_agent(config)
    free.imprint(orbit)
    candidate = planner._free_frame(run, config, free)
    assert candidate.policy == orbit and candidate.name == "learned, free frame"
    assert candidate.sim == FREE_FRAME_SIM and candidate.record()["sim"] == FREE_FRAME_SIM
    framed = config.in_free_frame()
    env = HexapodGaitEnv(config.reward, framed.sim, config.scenario)
    own = walk_policy(env, greedy_policy(free, config.seed), planner.EVALUATION_TRANSITIONS)
    env.close()
    assert np.array_equal(own.commanded, candidate.walk.commanded)
    assert np.array_equal(own.x, candidate.walk.x)
    assert np.array_equal(own.yaw_deg, candidate.walk.yaw_deg)
    # It acts on the target last commanded; the feet say L1's never touches.
    feet = [state_string(int(s)) for s in candidate.walk.feet]
    acted_on = [state_string(int(s)) for s in candidate.walk.sensed]
    assert all(f[0] == "L" for f in feet) and any(a[0] != "L" for a in acted_on)
    # The mirror image's learner's gait, mirrored onto the robot.
    m = mirror_states()
    image = planner._free_frame(run, config, free, mirrored=True)
    assert image.name == "learned, free frame, mirrored"
    assert image.policy == {int(m[s]): int(m[a]) for s, a in orbit.items()}


def test_the_free_frames_gait_joins_after_the_others_and_is_steered_in_its_frame(monkeypatch):
    from hexagait.analysis import planner
    from hexagait.learning.config import preset_config
    from hexagait.scenario import Scenario

    steps = np.arange(1, 121)
    walked = []

    def walk(agent, config, policy):
        trim, state = config.scenario.command.trim, config.sim.state
        walked.append((state, trim))
        # The run's gaits walk straight at 0.02 m a transition; the free frame's turns
        # 800 deg a unit of trim from -20 deg, at 0.03.
        step_m, drift_deg = (0.03, -20.0 + 800.0 * trim) if state == "commanded" else (0.02, 1.0)
        return dataclasses.replace(
            _walk(step_m * steps, 0.0 * steps, drift_deg * steps / 120, reward=0.1),
            command=config.scenario.command,
        )

    monkeypatch.setattr(planner, "_search", lambda config: (_graph([(1, 2, 2, True)]), {}, 1))
    monkeypatch.setattr(planner, "_walk", walk)
    config = preset_config("default", scenario=Scenario.build(["L2:missing"]))
    agent = QAgent(np.ones((N_STATES, N_STATES), bool))
    free = QAgent(np.ones((N_STATES, N_STATES), bool))
    free.iteration = 4096
    chosen, candidates, simulated = planner.plan(agent, config, [(free, False)])
    assert [c.name for c in candidates] == [
        "learned",
        "learned, free frame",
        "learned, free frame, steered to +0.06",
        "learned, free frame, steered to +0.02",
    ]
    assert walked == [("sensed", 0.0), ("commanded", 0.0), ("commanded", 0.06), ("commanded", 0.02)]
    assert chosen is candidates[-1] and chosen.sim == candidates[1].sim
    record = {"planning_transitions": 1, "chosen": chosen.name, "sim": dict(chosen.sim)}
    text = plan_text(record | {"candidates": [c.record() for c in candidates]})
    assert "steered to +0.02 (sim: state commanded, footholds masked): the fastest" in text
    # The robot's and its mirror image's searches, sensed and in the free frame (no
    # cycle found), the free learner, four walks.
    assert simulated == 4 + 4096 + 4 * planner.EVALUATION_TRANSITIONS
    # Without it the others are as they were.
    walked.clear()
    assert [c.name for c in planner.plan(agent, config)[1]] == ["learned"]
