"""Atomic writing (chuteline.io)."""

import pytest

from chuteline.errors import ChutelineError
from chuteline.io import atomic_path


def test_atomic_path_replaces_on_success_and_leaves_target_on_error(tmp_path):
    target = tmp_path / "sub" / "f.txt"
    with atomic_path(target) as tmp:
        assert tmp.parent == target.parent and tmp != target
        tmp.write_text("first")
    assert target.read_text() == "first"
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("failed mid-write")
    assert target.read_text() == "first"
    assert sorted(p.name for p in target.parent.iterdir()) == ["f.txt"]  # no temporary left


def test_atomic_path_unwritable_place_is_one_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ChutelineError, match="cannot write there"), atomic_path(blocker / "f.nc"):
        pass


def test_atomic_write_text_and_bytes_whole(tmp_path):
    from chuteline.io import atomic_write

    target = tmp_path / "a" / "x.json"
    assert atomic_write(target, '{"a": 1}') == target
    assert target.read_text() == '{"a": 1}'
    atomic_write(target, b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in target.parent.iterdir()) == ["x.json"]
    with pytest.raises(ChutelineError, match="is a folder"):
        atomic_write(tmp_path / "a", "x")
