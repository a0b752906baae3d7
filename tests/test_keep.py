"""kept/keep.py: a sweep's own runs kept with their provenance, seeded ones left where they came
from, and never mixed with another bed build or run config (no YADE)."""
import json
import os
import subprocess
import sys

from conftest import ROOT
from test_seed import BED, kept_run, seed

from analysis.config import resolve, run_list


def keep(res, to):
    return subprocess.run([sys.executable, "-m", "kept.keep", "--results", res, "--to", to],
                          cwd=ROOT, capture_output=True, text=True)


def sweep(tmp_path, name="res", bed=BED, cfg=None, only_x=None):
    """A finished quick-r2 sweep: its config, bed, a figure and every run (or those at shift only_x)."""
    cfg = cfg or resolve("quick-r2")
    res = str(tmp_path / name)
    os.makedirs(os.path.join(res, "bed"))
    os.makedirs(os.path.join(res, "figures"))
    json.dump(cfg, open(os.path.join(res, "config.json"), "w"))
    open(os.path.join(res, "bed", "bed.txt"), "w").write("bed\n")
    json.dump(bed, open(os.path.join(res, "bed", "bed_summary.json"), "w"))
    open(os.path.join(res, "figures", "figure3.png"), "w").write("png")
    open(os.path.join(res, "figures", "runs.csv"), "w").write("shape,v\n")
    for shape, v, sx, sy, rid in run_list(cfg):
        if only_x is None or sx == only_x:
            kept_run(res, cfg, shape, v, sx, rid)
    return res


def test_keep_then_seed_round_trip(tmp_path):
    res = sweep(tmp_path)
    to = str(tmp_path / "kept")
    p = keep(res, to)
    assert p.returncode == 0, p.stderr
    info = json.load(open(os.path.join(to, "keep.json")))
    assert len(info["computed_here"]) == 36 and info["missing"] == [] and info["runs_ran_at_commits"] == ["abc"]
    assert all(os.path.isfile(os.path.join(to, f)) for f in ("figure3.png", "runs.csv", "config.json", "bed_summary.json"))
    assert not os.path.exists(to + ".part")
    # a new checkout of the same profile and bed config copies them all back
    new = str(tmp_path / "new")
    os.makedirs(os.path.join(new, "bed"))
    json.dump(resolve("quick-r2"), open(os.path.join(new, "config.json"), "w"))
    open(os.path.join(new, "bed", "bed.txt"), "w").write("bed\n")
    json.dump(BED, open(os.path.join(new, "bed", "bed_summary.json"), "w"))
    p = seed(to, new)
    assert p.returncode == 0, p.stderr
    assert all(os.path.isfile(os.path.join(new, "runs", rid, "meta.json")) for *_, rid in run_list(resolve("quick-r2")))


def test_seeded_runs_are_not_kept_again_and_a_readme_stays(tmp_path):
    res = sweep(tmp_path)
    with open(os.path.join(res, "runs", "seeded.csv"), "w") as fh:
        fh.write("run,source,source_commit,source_host,bed\n")
        for _, _, sx, _, rid in run_list(resolve("quick-r2")):
            if sx == 0.0:
                fh.write(f"{rid},reference/quick_figure3/runs/{rid},abc,vm,another build of this bed config\n")
    to = str(tmp_path / "kept")
    os.makedirs(to)
    open(os.path.join(to, "README.md"), "w").write("by hand\n")
    assert keep(res, to).returncode == 0
    info = json.load(open(os.path.join(to, "keep.json")))
    assert len(info["computed_here"]) == 18 and len(info["seeded_not_copied"]) == 18
    assert all("x10" in r for r in info["runs_in_folder"]) and len(info["runs_in_folder"]) == 18
    assert open(os.path.join(to, "README.md")).read() == "by hand\n"


def test_runs_are_added_to_the_same_build_and_refused_for_another(tmp_path):
    to = str(tmp_path / "kept")
    assert keep(sweep(tmp_path, "a", only_x=0.0), to).returncode == 0
    p = keep(sweep(tmp_path, "b", only_x=10.0), to)                # same build, the other realisation
    assert p.returncode == 0, p.stderr
    assert len(json.load(open(os.path.join(to, "keep.json")))["runs_in_folder"]) == 36
    before = sorted(os.listdir(to))
    p = keep(sweep(tmp_path, "c", bed=dict(BED, phi_interior=0.5959)), to)
    assert p.returncode != 0 and "another build of the bed" in p.stderr
    other = resolve("quick-r2", overrides={"drag.travel_D": 0.8, "drag.window_D": [0.4, 0.8]})
    p = keep(sweep(tmp_path, "d", cfg=other), to)
    assert p.returncode != 0 and "another run config" in p.stderr
    assert sorted(os.listdir(to)) == before                          # nothing written by a refused keep


def test_nothing_to_keep_is_an_error(tmp_path):
    res = sweep(tmp_path, only_x=99.0)                               # no run at all
    p = keep(res, str(tmp_path / "kept"))
    assert p.returncode != 0 and "nothing to keep" in p.stderr and not os.path.exists(tmp_path / "kept")
