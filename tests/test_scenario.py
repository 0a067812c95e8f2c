import dataclasses

import numpy as np
import pytest

from hexagait.robot.geometry import DEFAULT_GEOMETRY
from hexagait.scenario import LegFault, Scenario


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        (["L4:missing"], "unknown leg 'L4'"),
        (["L2:broken"], "unknown fault 'broken'"),
        (["L2"], "a fault is LEG:KIND"),
        (["L2:weak:2"], r"must be in \(0, 1\]"),
        (["L2:missing", "L2:stuck"], "two faults"),
        (["L2:missing:0.5"], "only a weak fault takes a fraction"),
        (["L2:missing,R2:missing"], "a fault is one LEG:KIND.*each broken leg"),
        (["L2:stuck:X"], "a stuck leg's state is L, F or B"),
        (["L2:weak:F"], "torque fraction must be a number"),
        ([f"{leg}:missing" for leg in ("L1", "L2", "L3", "R1", "R2", "R3")], "no leg to stand on"),
        (
            ["L1:stuck:L", "L2:missing", "L3:missing", "R1:missing", "R2:stuck:L", "R3:missing"],
            "no leg to stand on",
        ),
    ],
)
def test_bad_fault_specifications(spec, message):
    with pytest.raises(ValueError, match=message):
        Scenario.build(spec)


def test_fault_strings_round_trip():
    scenario = Scenario.build(["R3:weak:0.5", "L2:missing"])
    assert scenario.fault_strings == ("L2:missing", "R3:weak:0.5")
    assert Scenario.build(scenario.fault_strings) == scenario
    assert Scenario.from_dict(scenario.to_dict()) == scenario


def test_a_leg_stuck_in_a_state_round_trips_and_pins_that_leg():
    from hexagait import states as st
    from hexagait.robot.legs import LegState

    scenario = Scenario.build(["L1:stuck:F", "R3:stuck:b"])
    assert scenario.fault_strings == ("L1:stuck:F", "R3:stuck:B")
    assert Scenario.from_dict(scenario.to_dict()) == scenario
    assert scenario.pinned_legs == {0: LegState.FRONT, 5: LegState.BACK}
    pinned = scenario.pin(np.array([st.parse_state("LBLBLB"), st.parse_state("BFBFBF")]))
    assert [st.state_string(s) for s in pinned] == ["FBLBLB", "FFBFBB"]
    assert Scenario.build(["L1:stuck"]).pinned_legs == {}
    with pytest.raises(ValueError, match="only a stuck fault takes a leg state"):
        LegFault("L1", "weak", state=LegState.FRONT)
    assert Scenario.build(["L1:stuck:F", "R1:stuck:F"]).left_right_symmetric
    assert not Scenario.build(["L1:stuck:F", "R1:stuck:B"]).left_right_symmetric


def test_left_right_symmetry_needs_each_fault_on_its_partner_too():
    assert Scenario.build(None).left_right_symmetric
    assert Scenario.build(["L1:stuck", "R1:stuck"]).left_right_symmetric
    assert not Scenario.build(["L2:missing"]).left_right_symmetric
    assert not Scenario.build(["L1:stuck", "R1:missing"]).left_right_symmetric
    assert not Scenario.build(["L1:weak:0.3", "R1:weak"]).left_right_symmetric


def test_a_scenario_holds_legfaults_in_leg_order_and_refuses_anything_else():
    scenario = Scenario.build({"R1": "stuck", "L3": "weak:0.5"})
    assert scenario.faults == (LegFault("L3", "weak", 0.5), LegFault("R1", "stuck"))
    assert scenario.legs_with("stuck") == ("R1",) and scenario.fault("L1") is None
    assert scenario.healthy() == Scenario()
    with pytest.raises(ValueError, match="holds LegFault objects"):
        Scenario(faults=("L2:missing",))


def test_faults_joined_by_commas_are_one_robot_as_a_sweep_names_it():
    both = Scenario.build("L2:missing, R2:missing")
    assert both == Scenario.build(["L2:missing", "R2:missing"])
    with pytest.raises(ValueError, match="leg L1 has two faults"):
        Scenario.build("L1:missing,L1:weak")


def test_a_trim_survives_config_toml_and_the_healthy_reference_has_none():
    from hexagait.robot.command import FORWARD

    trimmed = Scenario.build(["L1:stuck:F"], command="forward,trim=-0.1")
    assert Scenario.from_dict(trimmed.to_dict()) == trimmed
    assert "trim" not in Scenario().to_dict()["command"]  # as before trims
    assert "stride" not in Scenario().to_dict()["command"]  # as before strides
    strided = Scenario.build(command="left,stride=0.4")
    assert Scenario.from_dict(strided.to_dict()) == strided
    assert trimmed.healthy() == Scenario(command=FORWARD)


def test_a_changed_geometry_survives_config_toml():
    longer = dataclasses.replace(DEFAULT_GEOMETRY, tibia_length_m=0.14)
    scenario = Scenario.build(["L2:missing"], longer)
    assert Scenario.from_dict(scenario.to_dict()) == scenario
    with pytest.raises(ValueError, match=r"unknown setting scenario\.geometry\.wheels"):
        Scenario.from_dict({"geometry": {"wheels": 4}})
    with pytest.raises(ValueError, match=r"unknown setting scenario\.weather"):
        Scenario.from_dict({"weather": "rain"})
    with pytest.raises(ValueError, match=r"scenario\.terrain is a table"):
        Scenario.from_dict({"terrain": "rough"})


def test_one_leg_that_can_reach_the_ground_is_a_robot():
    five = ["L1:missing", "L2:missing", "L3:missing", "R1:missing", "R2:stuck:L"]
    assert len(Scenario.build([*five, "R3:stuck:F"]).faults) == 6
    assert len(Scenario.build([*five, "R3:weak"]).faults) == 6
