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


def test_a_run_already_in_a_library_folder_is_refused_and_kept(tmp_path):
    from typer.testing import CliRunner

    from hexagait.cli import app
    from hexagait.learning.config import preset_config
    from hexagait.learning.trainer import Trainer

    trained = tmp_path / "lib" / "forward"
    small = preset_config("default", robots=8, iterations=256, eval_every=256)
    Trainer.create(small, trained).run()
    before = {p.name: p.read_bytes() for p in trained.iterdir()}
    args = ["library", "--out", str(tmp_path / "lib"), "--command", "forward"]
    result = CliRunner().invoke(app, [*args, "--iterations", "256"])
    assert result.exit_code == 2, result.output
    assert f"{trained} already holds a run" in result.output and "--force" in result.output
    assert len(result.output.strip().splitlines()) == 1  # refused before the bar
    assert {p.name: p.read_bytes() for p in trained.iterdir()} == before
    assert not (tmp_path / "lib" / "library.json").exists()
