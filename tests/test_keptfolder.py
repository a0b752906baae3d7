"""The kept-result protocol (kept/folder.py): a failed or killed keep leaves the kept folder as it
was, a swap cut short between its renames is finished by the next keep, a copied run is done only
once its marker is there."""
import os

import pytest

from kept import folder


def _tree(root):
    return {os.path.relpath(os.path.join(d, f), root): open(os.path.join(d, f)).read()
            for d, _, files in os.walk(root) for f in files}


def test_a_failed_keep_leaves_the_old_folder_and_no_part(tmp_path):
    dest = tmp_path / "kept"
    (dest / "runs" / "a").mkdir(parents=True)
    (dest / "runs" / "a" / "meta.json").write_text("old")
    (dest / "report.md").write_text("old report")
    before = _tree(dest)
    with pytest.raises(SystemExit):
        with folder.rewritten(str(dest), carry=("runs",)) as tmp:
            open(os.path.join(tmp, "report.md"), "w").write("new report")
            raise SystemExit("error: a run lacks its bed summary")
    assert _tree(dest) == before and not os.path.exists(str(dest) + ".part")


def test_a_keep_carries_only_what_it_is_told_and_replaces_the_rest(tmp_path):
    dest = tmp_path / "kept"
    (dest / "runs" / "a").mkdir(parents=True)
    (dest / "runs" / "a" / "meta.json").write_text("kept run")
    (dest / "stale.md").write_text("an old report's name")
    with folder.rewritten(str(dest), carry=("runs",)) as tmp:
        open(os.path.join(tmp, "report.md"), "w").write("new")
    assert _tree(dest) == {"runs/a/meta.json": "kept run", "report.md": "new"}
    with folder.rewritten(str(dest), carry="*") as tmp:
        open(os.path.join(tmp, "keep.json"), "w").write("{}")
    assert set(_tree(dest)) == {"runs/a/meta.json", "report.md", "keep.json"}
    assert not os.path.exists(str(dest) + ".old")


def test_a_swap_cut_between_its_renames_is_finished(tmp_path):
    dest = tmp_path / "kept"
    old = tmp_path / "kept.old"          # killed after moving the old folder aside, before the new one came in
    (old / "runs").mkdir(parents=True)
    (old / "runs" / "meta.json").write_text("old run")
    with folder.rewritten(str(dest), carry=("runs",)) as tmp:
        assert _tree(tmp) == {"runs/meta.json": "old run"}   # the old runs are carried, not lost
    assert _tree(dest) == {"runs/meta.json": "old run"} and not old.exists()


def test_copy_run_writes_the_marker_last(tmp_path, monkeypatch):
    src, dst = tmp_path / "src", tmp_path / "dst"
    src.mkdir()
    for f in ("meta.json", "force.csv", "bed_summary.json"):
        (src / f).write_text(f)
    order = []
    real = folder.copy_atomic
    monkeypatch.setattr(folder, "copy_atomic", lambda a, b: (order.append(os.path.basename(b)), real(a, b)))
    folder.copy_run(str(src), str(dst), ("meta.json", "force.csv", "bed_summary.json"))
    assert order[-1] == "meta.json" and sorted(order) == ["bed_summary.json", "force.csv", "meta.json"]
    order.clear()
    folder.copy_run(str(src), str(tmp_path / "bed"), ("force.csv", "meta.json"), last="force.csv")
    assert order == ["meta.json", "force.csv"]
