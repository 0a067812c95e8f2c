import json

import pytest

from hexagait.steering.library import LIBRARY_FILE, train_library
from hexagait.viz.library_report import COLUMNS, write_library_report
from hexagait.viz.text import describe_row


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    out = tmp_path_factory.mktemp("library")
    train_library(out, iterations=1024, names=("forward", "backward"))
    return out


def test_library_rows_carry_the_playback_and_the_held_walks(library):
    rows = json.loads((library / LIBRARY_FILE).read_text())["gaits"]
    assert [r["command"] for r in rows] == ["forward", "backward"]
    backward = rows[1]
    assert backward["reused_from"] == "forward" and backward["symmetry"] == "reverse"
    text = [describe_row(row, rows[0]["speed_m_s"]) for row in rows]
    for row, line in zip(rows, text, strict=True):
        assert row["held"]["transition_s"] == pytest.approx(0.4)
        assert row["held_playback"]["transition_s"] < 0.3
        if row["cycle"]:  # a cycle to play back
            assert row["playback"]["transition_s"] < 0.3 and "played back (" in line
        else:
            assert row["playback"] is None


def test_library_report_shows_every_gait_and_the_paths_at_servo_speed(library):
    page = write_library_report(library).read_text()
    assert page.count("<tr>") == 1 + 2  # header and two gaits
    assert all(column in page for column in COLUMNS)
    assert page.count("data:image/png;base64,") == 1 + 2 + 2  # tracks, paths, diagrams
    for name in ("square", "figure-eight"):
        walked = json.loads((library / "follow" / name / "path.json").read_text())
        assert walked["transitions"] > 0
        assert f"<h3>{name}</h3>" in page
