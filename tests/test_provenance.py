import mujoco
import numpy as np

from hexagait.provenance import COMPARED, software_versions, source_commit, version_differences


def test_the_versions_are_this_process_s():
    versions = software_versions()
    assert versions["mujoco"] == mujoco.__version__
    assert versions["numpy"] == np.__version__
    assert set(COMPARED) <= set(versions)
    commit = versions["hexagait_commit"]
    assert commit == source_commit()
    assert commit == "unknown" or len(commit.removesuffix("+dirty")) == 40


def test_differences_name_what_changed_and_pass_over_the_commit():
    now = software_versions()
    assert version_differences(now, now) == []
    older = now | {"mujoco": "4.1.0-old", "hexagait_commit": "0" * 40}
    assert version_differences(older, now) == [f"mujoco 4.1.0-old -> {now['mujoco']}"]
    missing = {k: v for k, v in now.items() if k != "numpy"}
    assert version_differences(missing, now) == [f"numpy unrecorded -> {now['numpy']}"]
    assert version_differences({}, now) == ["no versions recorded: the run predates the record"]
