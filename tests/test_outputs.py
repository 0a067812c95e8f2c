"""Output folders written as one unit: killed at any step, a folder is its old set or its new."""

import json
import os
import subprocess
import sys
import threading
import time

import pytest

from hexagait import outputs
from hexagait.outputs import check_belongs, write_folder

MANIFEST = "set.json"


def stage_of(version: str, pause_s: float = 0.0):
    """A writer of three files that all say ``version``."""

    def stage(folder):
        for name in ("a.txt", "b.txt", "c.txt"):
            (folder / name).write_text(version)
            time.sleep(pause_s)
        return {"version": version}

    return stage


def versions(out):
    """The version each file of ``out`` holds, and the manifest's."""
    found = {p.name: p.read_text() for p in out.iterdir() if p.name != MANIFEST}
    manifest = json.loads((out / MANIFEST).read_text())
    for name in found:
        check_belongs(out / name, MANIFEST)
    return set(found.values()), manifest["version"]


def test_a_folder_is_written_whole_and_its_files_recorded(tmp_path):
    out = write_folder(tmp_path / "out", stage_of("1"), MANIFEST)
    assert versions(out) == ({"1"}, "1")
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["files"] == ["a.txt", "b.txt", "c.txt", MANIFEST]
    write_folder(out, stage_of("2"), MANIFEST)
    assert versions(out) == ({"2"}, "2")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging left


def test_a_file_from_another_write_is_told_from_the_set(tmp_path):
    out = write_folder(tmp_path / "out", stage_of("1"), MANIFEST)
    (out / "b.txt").write_text("2")
    with pytest.raises(ValueError, match=r"b\.txt is not the file that .*set\.json records"):
        check_belongs(out / "b.txt", MANIFEST)


def test_a_failed_stage_leaves_the_old_set_and_no_staging(tmp_path):
    out = write_folder(tmp_path / "out", stage_of("1"), MANIFEST)

    def broken(folder):
        (folder / "a.txt").write_text("2")
        raise ValueError("cannot make b")

    with pytest.raises(ValueError, match="cannot make b"):
        write_folder(out, broken, MANIFEST)
    assert versions(out) == ({"1"}, "1")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


KILLED = """
import os, signal, sys
from hexagait import outputs
from tests.test_outputs import stage_of
point = sys.argv[2]
outputs.FAULT_HOOK = lambda at: os.kill(os.getpid(), signal.SIGKILL) if at == point else None
outputs.write_folder(sys.argv[1], stage_of("2"), "set.json")
"""


@pytest.mark.parametrize("point", ["staged a.txt", "staged c.txt", "staged", "swapped"])
def test_a_writer_killed_at_any_step_leaves_one_whole_set(tmp_path, point):
    out = write_folder(tmp_path / "out", stage_of("1"), MANIFEST)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    killed = subprocess.run(
        [sys.executable, "-c", KILLED, str(out), point], cwd=root, capture_output=True
    )
    assert killed.returncode == -9, killed.stderr.decode()
    expected = ({"2"}, "2") if point == "swapped" else ({"1"}, "1")
    assert versions(out) == expected
    write_folder(out, stage_of("3"), MANIFEST)  # the next write clears what the kill left
    assert versions(out) == ({"3"}, "3")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_writers_into_one_folder_at_once_take_turns(tmp_path):
    out = tmp_path / "out"
    errors = []

    def write(version):
        try:
            write_folder(out, stage_of(version, pause_s=0.05), MANIFEST)
        except Exception as exc:
            errors.append(exc)

    threads = [threading.Thread(target=write, args=(v,)) for v in "12"]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors
    found, version = versions(out)
    assert found == {version} and version in {"1", "2"}


def test_a_folder_of_other_files_is_refused_and_forcing_keeps_them(tmp_path):
    out = tmp_path / "robot"
    (out / "photos").mkdir(parents=True)
    (out / "photos" / "leg.jpg").write_bytes(b"\xff\xd8")
    (out / "a.txt").write_text("mine")
    with pytest.raises(ValueError) as refused:
        write_folder(out, stage_of("1"), MANIFEST)
    assert "holds files that hexagait did not write there (a.txt, photos)" in str(refused.value)
    assert "--force" in str(refused.value) and (out / "a.txt").read_text() == "mine"
    write_folder(out, stage_of("1"), MANIFEST, force=True)
    assert (out / "a.txt").read_text() == "1"  # forced: the file of its name replaced
    assert (out / "photos" / "leg.jpg").read_bytes() == b"\xff\xd8"  # the others kept
    with pytest.raises(ValueError, match=r"\(photos\)"):  # still not the writer's
        write_folder(out, stage_of("2"), MANIFEST)


def test_an_edited_file_is_refused_unless_it_is_one_a_user_edits(tmp_path):
    out = write_folder(tmp_path / "out", stage_of("1"), MANIFEST)
    (out / "b.txt").write_text("edited")
    with pytest.raises(ValueError, match=r"b\.txt \(edited\)"):
        write_folder(out, stage_of("2"), MANIFEST)
    write_folder(out, stage_of("2"), MANIFEST, editable=frozenset({"b.txt"}))
    assert versions(out) == ({"2"}, "2")


def test_without_an_atomic_exchange_the_folder_is_moved_aside_and_back(tmp_path, monkeypatch):
    monkeypatch.setattr(outputs, "_exchange", lambda a, b: False)
    out = write_folder(tmp_path / "out", stage_of("1"), MANIFEST)
    write_folder(out, stage_of("2"), MANIFEST)
    assert versions(out) == ({"2"}, "2")
    # A writer killed between the two renames leaves the old folder aside: the next
    # write moves it back before it looks at the folder.
    os.rename(out, tmp_path / ".out.old-123")
    (tmp_path / ".out.new-abc").mkdir()
    write_folder(out, stage_of("3"), MANIFEST)
    assert versions(out) == ({"3"}, "3")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_file_where_the_folder_should_be_is_refused(tmp_path):
    (tmp_path / "out").write_text("x")
    with pytest.raises(ValueError, match="is a file, not a folder"):
        write_folder(tmp_path / "out", stage_of("1"), MANIFEST)


def test_a_file_the_writer_no_longer_writes_is_not_kept_as_a_users(tmp_path):
    def two(folder):
        (folder / "a.txt").write_text("1")
        (folder / "b.txt").write_text("1")
        return {"version": "1"}

    out = write_folder(tmp_path / "out", two, MANIFEST)
    write_folder(out, lambda folder: (folder / "a.txt").write_text("2") and {}, MANIFEST)
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", MANIFEST]  # b was the writer's
    write_folder(out, stage_of("3"), MANIFEST)  # and nothing is left to refuse


def test_a_folder_of_an_earlier_release_is_the_writers_by_its_file_names(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("old")

    def own(entry):
        return entry.name in {"a.txt", "b.txt", "c.txt"}

    write_folder(out, stage_of("1"), MANIFEST, own=own)
    assert versions(out) == ({"1"}, "1")


def test_a_folder_given_as_a_link_is_written_where_it_points(tmp_path):
    real = write_folder(tmp_path / "real", stage_of("1"), MANIFEST)
    (tmp_path / "link").symlink_to(real)
    write_folder(tmp_path / "link", stage_of("2"), MANIFEST)
    assert (tmp_path / "link").is_symlink() and versions(real) == ({"2"}, "2")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]


def test_a_name_with_glob_characters_leaves_other_folders_alone(tmp_path):
    (tmp_path / ".ab.new-123").mkdir()  # another folder's write in progress
    write_folder(tmp_path / "a*", stage_of("1"), MANIFEST)
    assert (tmp_path / ".ab.new-123").is_dir()
