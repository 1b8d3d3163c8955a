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
