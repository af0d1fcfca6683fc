"""Files written whole or not at all (``outputs.written_whole``): a reader or an interrupted
writer never finds part of a file at the path."""

from __future__ import annotations

import os

import pytest

from subsim_ctrl.outputs import partial_path, written_whole


def test_the_file_appears_only_when_complete(tmp_path):
    path = tmp_path / "run.rrd"
    with written_whole(path) as part:
        assert part == partial_path(path) and part.name.startswith(".run.partial-")
        part.write_bytes(b"half")
        assert not path.exists()                     # nothing at the path while it is written
        with open(part, "ab") as f:
            f.write(b" and half")
    assert path.read_bytes() == b"half and half"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.rrd"]


@pytest.mark.parametrize("error", [RuntimeError, KeyboardInterrupt])
def test_an_interrupted_write_keeps_the_earlier_file_and_leaves_no_partial(tmp_path, error):
    path = tmp_path / "run.rrd"
    path.write_bytes(b"earlier")
    with pytest.raises(error):
        with written_whole(path) as part:
            part.write_bytes(b"par")
            raise error()
    assert path.read_bytes() == b"earlier"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.rrd"]


def test_a_symlink_gets_its_target_rewritten_and_a_files_mode_is_kept(tmp_path):
    target = tmp_path / "logs" / "run.rrd"
    target.parent.mkdir()
    target.write_bytes(b"old")
    os.chmod(target, 0o640)
    link = tmp_path / "latest.rrd"
    link.symlink_to(target)
    with written_whole(link) as part:
        part.write_bytes(b"new")
    assert link.is_symlink() and target.read_bytes() == b"new"
    assert (target.stat().st_mode & 0o777) == 0o640
