"""Atomic file output (symnav.io)."""

from __future__ import annotations

import pytest

from symnav.io import atomic_write, atomic_write_json


def test_an_atomic_file_has_the_mode_of_a_plainly_written_one(tmp_path):
    plain = tmp_path / "plain.json"
    plain.write_text("{}\n")
    atomic = atomic_write_json(tmp_path / "atomic.json", {})
    assert atomic.read_text() == "{}\n"
    assert atomic.stat().st_mode == plain.stat().st_mode


def test_a_failed_write_leaves_neither_the_file_nor_a_temporary_one(tmp_path):
    def fail(path):
        path.write_text("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(tmp_path / "out.json", fail)
    assert list(tmp_path.iterdir()) == []


def test_an_output_folder_is_refused_when_it_holds_another_run_and_redone_by_its_own(tmp_path):
    from symnav.io import RUN_MARKER, FolderHeld, claim_output_dir

    out = tmp_path / "out"
    with claim_output_dir(out, {"command": "explore", "seed": 0}) as folder:
        (folder / "metrics.json").write_text("{}")
    assert (out / RUN_MARKER).is_file()
    with claim_output_dir(out, {"command": "explore", "seed": 0}):  # the same run again: redone
        pass
    with pytest.raises(FolderHeld, match="holds another run \\(explore, seed 0\\)") as refused, \
            claim_output_dir(out, {"command": "explore", "seed": 1}, role="record"):
        raise AssertionError("the block of a refused folder never runs")
    assert refused.value.sentence().startswith(f"--record '{out}' holds another run")
    assert "--force" in refused.value.sentence()
    with claim_output_dir(out, {"command": "explore", "seed": 1}, force=True):
        pass
    with claim_output_dir(out, {"command": "explore", "seed": 1}):  # now that run's own folder
        pass


def test_a_folder_of_foreign_files_is_refused_and_a_failed_run_leaves_no_folder(tmp_path):
    from symnav.io import FolderHeld, claim_output_dir

    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(FolderHeld, match="files that no symnav run wrote there \\(notes.txt\\)"), \
            claim_output_dir(tmp_path / "mine", {"command": "replay"}):
        pass
    with pytest.raises(RuntimeError), claim_output_dir(tmp_path / "new", {"command": "replay"}):
        raise RuntimeError("the run failed")
    assert not (tmp_path / "new").exists()


def test_a_folder_that_a_failed_run_wrote_into_is_that_runs_own(tmp_path):
    """An interrupted ``explore --record`` keeps its bag up to the last chunk: the same command again redoes it,
    another run is refused and told whose it is."""
    from symnav.io import FolderHeld, claim_output_dir

    rec, run = tmp_path / "rec", {"command": "explore", "seed": 0}
    with pytest.raises(KeyboardInterrupt), claim_output_dir(rec, run, role="record", fresh=True) as folder:
        (folder / "rec_0.mcap").write_text("the first chunks")
        raise KeyboardInterrupt
    assert (rec / "rec_0.mcap").is_file()
    with pytest.raises(FolderHeld, match="holds another run \\(explore, seed 0\\)"), \
            claim_output_dir(rec, {"command": "explore", "seed": 1}, role="record"):
        pass
    with claim_output_dir(rec, run, role="record", fresh=True) as folder:  # the same run again: redone afresh
        assert list(folder.iterdir()) == []
