"""kept/seed.py: kept runs are copied into a profile only when they are its runs (no YADE)."""
import copy
import csv
import json
import os
import subprocess
import sys

from conftest import ROOT

from analysis.config import resolve, run_list, same_run_config

BED = {"particles": 6294, "phi_interior": 0.5955, "max_overlap_dp": 1.9e-4, "height_dp": 20.1, "cell": [0.08, 0.056], "fixed": 1166}


def kept_run(root, cfg, shape, v, sx, rid):
    d = os.path.join(root, "runs", rid)
    os.makedirs(d)
    open(os.path.join(d, "force.csv"), "w").write("step,x\n1,0.0\n")
    json.dump({"config": cfg, "shape": {"name": shape}, "velocity": v, "shift_dp": sx, "shift_y_dp": 0.0,
               "provenance": {"git_commit": "abc", "host": "vm"}}, open(os.path.join(d, "meta.json"), "w"))


def setup(tmp_path, kept_cfg, bed=True, kept_bed=BED):
    """quick's runs kept under kept/, quick-r2's results folder (config, and its bed when `bed`)."""
    kept, res = str(tmp_path / "kept"), str(tmp_path / "res")
    for shape, v, sx, sy, rid in run_list(resolve("quick")):
        kept_run(kept, kept_cfg, shape, v, sx, rid)
    json.dump(kept_bed, open(os.path.join(kept, "bed_summary.json"), "w"))
    os.makedirs(os.path.join(res, "bed"))
    json.dump(resolve("quick-r2"), open(os.path.join(res, "config.json"), "w"))
    if bed:
        open(os.path.join(res, "bed", "bed.txt"), "w").write("bed\n")
        json.dump(BED, open(os.path.join(res, "bed", "bed_summary.json"), "w"))
    return kept, res


def seed(kept, res):
    return subprocess.run([sys.executable, "-m", "kept.seed", "--config", os.path.join(res, "config.json"),
                           "--results", res, "--from", kept], cwd=ROOT, capture_output=True, text=True)


def test_run_keys_decide_not_the_profile():
    q, r2 = resolve("quick"), resolve("quick-r2")
    assert not same_run_config(q, r2)                 # other profile, other realisations
    assert same_run_config(q, r2, stage="runs")       # but the same run
    other = copy.deepcopy(q)
    other["drag"]["travel_D"] = 0.8
    assert not same_run_config(other, r2, stage="runs")


def test_the_kept_realisation_is_copied_and_the_new_one_is_left_to_make(tmp_path):
    kept, res = setup(tmp_path, resolve("quick"))
    p = seed(kept, res)
    assert p.returncode == 0, p.stderr
    runs = run_list(resolve("quick-r2"))
    x0 = [rid for _, _, sx, _, rid in runs if sx == 0.0]
    x10 = [rid for _, _, sx, _, rid in runs if sx == 10.0]
    assert len(x0) == len(x10) == 18
    assert all(os.path.isfile(os.path.join(res, "runs", r, "meta.json")) for r in x0)
    assert not any(os.path.exists(os.path.join(res, "runs", r)) for r in x10)
    log = list(csv.DictReader(open(os.path.join(res, "runs", "seeded.csv"))))
    assert sorted(row["run"] for row in log) == sorted(x0)
    assert {row["bed"] for row in log} == {"this bed"} and {row["source_commit"] for row in log} == {"abc"}
    again = seed(kept, res)                           # a second call copies nothing and keeps the log
    assert "0 run(s) copied" in again.stdout
    assert len(list(csv.DictReader(open(os.path.join(res, "runs", "seeded.csv"))))) == 18


def test_another_bed_build_is_said(tmp_path):
    kept, res = setup(tmp_path, resolve("quick"), kept_bed=dict(BED, phi_interior=0.5961))
    p = seed(kept, res)
    assert p.returncode == 0, p.stderr
    assert "another build of this bed config" in p.stdout


def test_a_kept_run_of_another_config_is_not_copied(tmp_path):
    other = resolve("quick")
    other["material"]["young"] = 1.0e9
    kept, res = setup(tmp_path, other)
    p = seed(kept, res)
    assert p.returncode == 0, p.stderr
    assert "kept run of another config: rerun" in p.stdout
    assert not os.path.exists(os.path.join(res, "runs", "seeded.csv"))
    assert not os.path.exists(os.path.join(res, "runs", "sphere"))


def test_no_bed_yet_is_refused_before_copying(tmp_path):
    kept, res = setup(tmp_path, resolve("quick"), bed=False)
    p = seed(kept, res)
    assert p.returncode != 0 and "bed.txt does not exist" in p.stderr
    assert not os.path.exists(os.path.join(res, "runs"))


def test_two_kept_folders_fill_the_two_realisations(tmp_path):
    kept, res = setup(tmp_path, resolve("quick"))
    second = str(tmp_path / "kept2")
    r2 = resolve("quick-r2")
    for shape, v, sx, sy, rid in run_list(r2):
        if sx == 10.0:
            kept_run(second, r2, shape, v, sx, rid)
    json.dump(dict(BED, phi_interior=0.5959), open(os.path.join(second, "bed_summary.json"), "w"))
    p = subprocess.run([sys.executable, "-m", "kept.seed", "--config", os.path.join(res, "config.json"),
                        "--results", res, "--from", kept, second], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "36 run(s) copied" in p.stdout and "not copied (" not in p.stdout
    log = {row["run"]: row["bed"] for row in csv.DictReader(open(os.path.join(res, "runs", "seeded.csv")))}
    assert len(log) == 36
    assert log["sphere/v1/x0_y0"] == "this bed" and log["sphere/v1/x10_y0"] == "another build of this bed config"


def test_the_identity_check_names_what_differs():
    """kept.identity: the one check of a kept run against the run a config would make."""
    from kept.identity import differs, fields_differ
    cfg = resolve("quick")
    meta = {"config": copy.deepcopy(cfg), "velocity": 2, "shift_dp": 0.0, "shape": {"name": "sphere"}, "law": "hertz"}
    assert differs(meta, cfg, velocity=2.0, shift_dp=0, shape__name="sphere", law="hertz") is None   # 2 is 2.0
    assert differs(meta, cfg, velocity=3.0) == "another velocity (2, not 3.0)"
    assert differs(meta, cfg, shape__name="df2.6_rr0.2_s1") == "another shape.name ('sphere', not 'df2.6_rr0.2_s1')"
    assert differs(meta, cfg, contact="sphere") == "another contact (None, not 'sphere')"   # not recorded: not the same
    other = copy.deepcopy(cfg)
    other["material"]["young"] *= 10
    assert differs(meta, other, velocity=2.0) == "another config"
    # only the keys a stage reads: the profile's name is not one of them
    renamed = copy.deepcopy(cfg)
    renamed["profile"] = "quick-r2"
    assert differs(meta, renamed, stage="runs") is None and differs(meta, renamed) == "another config"
    assert fields_differ({"tiles": [2, 2], "bed_of": None}, tiles=[2, 2], bed_of=None) is None
    assert fields_differ({"tiles": [2, 2]}, tiles=[1, 1]) == "another tiles ([2, 2], not [1, 1])"
