"""dragcore.files: a writer that fails or is killed leaves no file that looks complete."""
import os

import pytest

from dragcore.files import atomic_path, write_if_changed


def test_atomic_path_replaces_only_when_the_block_ends(tmp_path):
    path = str(tmp_path / "summary.csv")
    with open(path, "w") as fh:
        fh.write("old\n")
    with atomic_path(path) as tmp:
        assert tmp.endswith(".csv") and tmp != path      # the extension kept (matplotlib reads it)
        with open(tmp, "w") as fh:
            fh.write("new\n")
        assert open(path).read() == "old\n"               # nothing replaced mid-write
    assert open(path).read() == "new\n"
    assert os.listdir(tmp_path) == ["summary.csv"]


def test_atomic_path_a_failed_writer_keeps_the_old_file_and_no_temporary(tmp_path):
    path = str(tmp_path / "figure3.png")
    with open(path, "w") as fh:
        fh.write("old")
    with pytest.raises(RuntimeError):
        with atomic_path(path) as tmp:
            with open(tmp, "w") as fh:
                fh.write("half")
            raise RuntimeError("killed mid-write")
    assert open(path).read() == "old"
    assert os.listdir(tmp_path) == ["figure3.png"]
    with pytest.raises(RuntimeError):                     # and with no old file: none at all
        with atomic_path(str(tmp_path / "new.png")):
            raise RuntimeError("failed before writing")
    assert sorted(os.listdir(tmp_path)) == ["figure3.png"]


def test_write_if_changed_keeps_the_timestamp_of_an_unchanged_file(tmp_path):
    path = str(tmp_path / "config.json")
    write_if_changed(path, "{}")
    os.utime(path, (1, 1))
    write_if_changed(path, "{}")
    assert os.stat(path).st_mtime == 1
    write_if_changed(path, '{"a": 1}')
    assert open(path).read() == '{"a": 1}' and os.stat(path).st_mtime > 1
