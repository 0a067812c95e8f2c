import re
import shutil
import subprocess

import numpy as np
import pytest
import yaml

from hexagait.gaits import GAITS, cycle_states
from hexagait.hardware import formats
from hexagait.hardware.trajectory import gait_trajectory
from hexagait.robot import names

CYCLE = cycle_states(GAITS["tripod"])


def test_csv_round_trip(tmp_path, tripod, calibration):
    path = tmp_path / "gait.csv"
    formats.write_csv(path, tripod, calibration)
    rate, angles, ticks, speeds = formats.read_csv(path)
    assert rate == pytest.approx(50.0)
    assert np.allclose(angles, tripod.angles_rad, atol=1e-6)
    assert np.array_equal(ticks, calibration.ticks(tripod.angles_rad))
    assert np.all((speeds >= 1) & (speeds <= 1023))
    # the register asks for at least the speed each frame's move needs
    need = np.degrees(tripod.speeds_rad_s())
    assert np.all(calibration.speed_deg_s(speeds)[1:] >= need[1:] - 1e-9)


def test_csv_that_is_not_an_export_is_refused(tmp_path, tripod, calibration):
    path = tmp_path / "gait.csv"
    formats.write_csv(path, tripod, calibration)
    lines = path.read_text().splitlines()
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join([lines[0].replace("time_s", "t"), *lines[1:]]))
    with pytest.raises(ValueError, match="header differs"):
        formats.read_csv(bad)
    uneven = [*lines[:3], lines[3].replace("0.040000", "0.050000", 1), *lines[4:]]
    bad.write_text("\n".join(uneven))
    with pytest.raises(ValueError, match="not evenly spaced"):
        formats.read_csv(bad)


def test_ticks_and_angles_no_servo_reaches_are_refused(tmp_path, tripod, calibration):
    from hexagait.hardware.export import read_trajectory

    path = tmp_path / "gait.csv"
    formats.write_csv(path, tripod, calibration)
    header, first, *rest = path.read_text().splitlines()
    cells = first.split(",")
    for column, value, message in (
        (19, "99999", r"frame 0, L1_coxa: goal position 99999 is beyond the AX-12A's 0\.\.1023"),
        (19, "-5", "whole numbers of at least 0"),
        (1, "1e9", "frame 0, L1_coxa at 1e\\+09 rad is beyond half a turn"),
    ):
        bad = [*cells[:column], value, *cells[column + 1 :]]
        path.write_text("\n".join([header, ",".join(bad), *rest]))
        with pytest.raises(ValueError, match=message):
            read_trajectory(path, calibration)
    formats.write_yaml(tmp_path / "gait.yaml", tripod)
    message = yaml.safe_load((tmp_path / "gait.yaml").read_text())
    message["points"][1]["positions"][4] = 1e9
    (tmp_path / "gait.yaml").write_text(yaml.safe_dump(message))
    with pytest.raises(ValueError, match="frame 1, L2_femur at 1e\\+09 rad"):
        formats.read_yaml(tmp_path / "gait.yaml")


def test_yaml_is_a_joint_trajectory_message(tmp_path, tripod):
    path = tmp_path / "gait.yaml"
    formats.write_yaml(path, tripod)
    message = yaml.safe_load(path.read_text())
    assert list(message) == ["header", "joint_names", "points"]
    assert message["joint_names"] == list(names.JOINTS)
    point = message["points"][3]
    assert point["time_from_start"] == {"sec": 0, "nanosec": 60_000_000}
    assert len(point["positions"]) == len(point["velocities"]) == 18
    assert message["points"][-1]["time_from_start"]["sec"] == int(tripod.duration_s)
    back = formats.read_yaml(path)
    assert back.rate_hz == pytest.approx(50.0)
    assert np.allclose(back.angles_rad, tripod.angles_rad, atol=1e-6)


def test_pose_header_holds_ticks_in_servo_id_order(tmp_path, calibration):
    trajectory = gait_trajectory([CYCLE[-1]], CYCLE, 1, 30.0)
    path = tmp_path / "gait_poses.h"
    formats.write_pose_header(path, trajectory, calibration, "test")
    text = path.read_text()
    poses = {
        int(m[1]): [int(v) for v in m[2].split(",")]
        for m in re.finditer(r"hexagait_pose_(\d+)\[\] = \{(.*?)\};", text)
    }
    order = np.argsort(calibration.ids)
    ticks = calibration.ticks(trajectory.angles_rad)
    for frame, values in poses.items():
        assert values[0] == 18
        assert values[1:] == ticks[frame][order].tolist()
    sequences = dict(re.findall(r"transition_t (hexagait_\w+)\[\] = \{\{0, (\d+)\}", text))
    assert set(sequences) == {"hexagait_standup", "hexagait_cycle"}
    times = [int(t) for t in re.findall(r"hexagait_pose_\d+, (\d+)\}", text)]
    # stand-up (1 s to the first pose, then one transition) and one cycle: 1 s + 5 x 0.4 s
    assert sum(times) == 1000 + 5 * 400


@pytest.mark.skipif(shutil.which("g++") is None, reason="no C++ compiler on this machine")
def test_pose_header_compiles(tmp_path, calibration):
    formats.write_pose_header(
        tmp_path / "gait_poses.h", gait_trajectory([CYCLE[-1]], CYCLE, 1, 30.0), calibration, "t"
    )
    (tmp_path / "avr").mkdir()
    (tmp_path / "avr" / "pgmspace.h").write_text("#define PROGMEM\n")
    (tmp_path / "main.cpp").write_text(
        "#include <stdint.h>\n"
        "typedef struct { unsigned int * pose; int time; } transition_t;  // BioloidController.h\n"
        '#include "gait_poses.h"\n'
        "int main() { return hexagait_cycle[0].time > 0 ? 0 : 1; }\n"
    )
    subprocess.run(
        ["g++", "-fsyntax-only", "-I", str(tmp_path), str(tmp_path / "main.cpp")], check=True
    )


def test_yaml_of_another_robot_or_not_yaml_is_refused(tmp_path, tripod):
    path = tmp_path / "gait.yaml"
    formats.write_yaml(path, tripod)
    other = tmp_path / "other.yaml"
    other.write_text(path.read_text().replace("L1_coxa", "lf_coxa_joint", 1))
    with pytest.raises(ValueError, match="not a JointTrajectory of hexagait's 18 joints"):
        formats.read_yaml(other)
    other.write_text("points: [unclosed")
    with pytest.raises(ValueError, match="malformed YAML"):
        formats.read_yaml(other)
