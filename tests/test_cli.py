import csv
import io

import pytest
from typer.testing import CliRunner

from hexagait.cli import app

runner = CliRunner()


def test_states_shows_one_state():
    result = runner.invoke(app, ["states", "364"])
    assert result.exit_code == 0
    assert "FFFFFF" in result.output and "stance: L1 L2 L3 R1 R2 R3 (6 legs)" in result.output
    assert "mm" in result.output


def test_states_all_csv_is_the_whole_table():
    result = runner.invoke(app, ["states", "--all", "--csv"])
    assert result.exit_code == 0
    rows = list(csv.DictReader(io.StringIO(result.output)))
    assert len(rows) == 729
    assert rows[455]["legs"] == "FBFBFB" and rows[455]["n_stance"] == "6"
    assert float(rows[0]["stability_margin_m"]) == float("-inf")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["states", "729"], "out of range"),
        (["states", "FBFBFX"], "six letters"),
        (["states"], "either a state or --all"),
        (["model", "--out", "/proc/hexagait-not-writable"], "cannot use"),
    ],
)
def test_bad_input_exits_2_with_one_sentence(args, message):
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert message in result.output
    assert "Traceback" not in result.output


def test_model_writes_the_files(tmp_path):
    result = runner.invoke(app, ["model", "--out", str(tmp_path / "m")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "m" / "scene.xml").is_file()
