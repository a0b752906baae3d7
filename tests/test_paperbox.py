"""The paper-box study's machinery on ci: the study validated before any work, the base bed
tiled, LIGGGHTS runs kept as files (a rerun runs nothing), the summary, and --keep's copy with its
provenance. The physics is `make paperbox`'s, not this test's."""
import json
import os
import subprocess
import sys

import pandas as pd
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

STUDY = """name: ci_sphere
profile: ci
overrides: {drag.settle_damping: 0.0, drag.settle_steps: 200, drag.travel_D: 0.3, drag.window_D: [0.1, 0.3]}
tiles: [2, 1]
law: matched_damped
velocities: [1.0]
realisations: {shifts_x_dp: [0.0, 3.0]}
ranks: 1
bed_threads: 1
restart_every_D: 0.1
"""


def ref(tmp_path, *extra, study=STUDY):
    (tmp_path / "study.yaml").write_text(study)
    return subprocess.run([sys.executable, "-m", "studies.paperbox", "--study", str(tmp_path / "study.yaml"),
                           "--out", str(tmp_path / "ref"), "--kept", str(tmp_path / "kept" / "ci_sphere"), *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=3600)


@pytest.mark.parametrize("old,new,msg", [("tiles: [2, 1]", "tiles: [0, 1]", "tiles[0] = 0 is out of range: allowed >= 1"),
                                         ("law: matched_damped", "law: soft",
                                          "law = 'soft': allowed values are matched, matched_damped, hertz, hooke, cohfrict, mindlin"),
                                         ("law: matched_damped", "law: cohfrict",
                                          "law = 'cohfrict' is not a liggghts law "
                                          "(allowed with solver liggghts: matched, matched_damped, hertz, hooke)"),
                                         ("law: matched_damped", "law: matched_damped\nsolver: yade\nthreads: 1",
                                          "law = 'matched_damped' is not a yade law "
                                          "(allowed with solver yade: matched, cohfrict, mindlin)"),
                                         ("law: matched_damped", "law: matched\nsolver: yade", "missing key 'threads'"),
                                         ("law: matched_damped", "law: matched\nsolver: lammps", "solver = 'lammps'"),
                                         ("ranks: 1", "ranks: 0", "ranks = 0"),
                                         ("drag.travel_D: 0.3", "drag.travel_D: -1", "drag.travel_D"),
                                         ("restart_every_D: 0.1", "restart_every_D: -0.1", "restart_every_D = -0.1"),
                                         ("law: matched_damped", "law: matched_damped\nshape: df2.6_xx", "shape name 'df2.6_xx'"),
                                         ("shifts_x_dp: [0.0, 3.0]}", "shifts_x_dp: [0.0, 3.0], velocities: [3.0]}",
                                          "realisations.velocities[0] = 3.0 m/s is not one of the study's velocities (allowed: 1)")])
def test_bad_study_is_refused_before_any_work(tmp_path, old, new, msg):
    p = ref(tmp_path, "--keep", study=STUDY.replace(old, new))
    assert p.returncode != 0 and msg in p.stdout + p.stderr
    assert not (tmp_path / "ref" / "runs").exists() and not (tmp_path / "kept").exists()


def test_every_paperbox_study_file_is_valid():
    """The study files the project ships load and resolve (no run): a shape of the grid's names,
    the profile with the overrides."""
    import glob

    from studies.paperbox import load_study
    files = sorted(glob.glob(os.path.join(ROOT, "configs", "studies", "paperbox*.yaml")))
    assert any(f.endswith("paperbox-norolldamp-rough.yaml") for f in files)
    for f in files:
        s = load_study(f)
        assert s["shape"] in ("sphere", "df2.6_rr0.2_s1"), f


def test_a_yade_study_runs_drag_py_on_the_same_bed_with_the_single_contact(tmp_path):
    """solver: yade: one drag.py run per velocity and realisation on the study's tiled bed, the facet
    intruder through the single contact, the study's law and threads (the validation's command);
    a kept run is copied in only when it is of the study's solver (LIGGGHTS' runs name their version)."""
    from studies import paperbox as r
    (tmp_path / "y.yaml").write_text(STUDY.replace("law: matched_damped", "law: matched\nsolver: yade\nthreads: 2"))
    study = r.load_study(str(tmp_path / "y.yaml"))
    cfg, p = r.prepare(study, str(tmp_path / "ref"), str(tmp_path / "beds"))
    tasks = r.tasks(study, cfg, p, "sphere.stl")
    assert len(tasks) == 2 and [t[2] for t in tasks] == [r.run_dir(p, 1.0, 0.0), r.run_dir(p, 1.0, 3.0)]
    cmd = tasks[1][1]
    i = cmd.index("yade_scripts/drag.py")
    assert cmd[i - 1] == "-j2" and cmd[i + 1:i + 6] == [p["config"], p["bed"], "sphere.stl", "1.0", r.run_dir(p, 1.0, 3.0)]
    assert cmd[i + 6:] == ["--contact", "single", "--law", "matched", "--shift-dp", "3.0"]
    assert r.run_solver({"provenance": {"liggghts": "3.8.0"}}) == "liggghts"
    assert r.run_solver({"provenance": {"yade": "2023.02a"}}) == "yade"


def test_later_realisations_run_only_at_their_velocities(tmp_path):
    """realisations.velocities: the first shift runs every velocity, the later shifts only those
    listed (a second realisation where it is affordable), realisation-major; without it every shift
    runs every velocity."""
    from studies import paperbox as r
    (tmp_path / "s.yaml").write_text(STUDY.replace("velocities: [1.0]", "velocities: [5.0, 3.0, 1.0]")
                                     .replace("shifts_x_dp: [0.0, 3.0]}", "shifts_x_dp: [0.0, 3.0, 4.5], velocities: [3.0]}"))
    study = r.load_study(str(tmp_path / "s.yaml"))
    assert r.points(study) == [(0.0, 5.0), (0.0, 3.0), (0.0, 1.0), (3.0, 3.0), (4.5, 3.0)]
    cfg, p = r.prepare(study, str(tmp_path / "ref"), str(tmp_path / "beds"))
    assert [t[2] for t in r.tasks(study, cfg, p, "sphere.stl")] == [r.run_dir(p, v, sx) for sx, v in r.points(study)]
    assert [t[2] for t in r.tasks(study, cfg, p, "sphere.stl", only=[3.0])] == [r.run_dir(p, 3.0, sx) for sx in (0.0, 3.0, 4.5)]
    del study["realisations"]["velocities"]
    assert len(r.points(study)) == 9 and r.points(study)[3:6] == [(3.0, 5.0), (3.0, 3.0), (3.0, 1.0)]


def test_velocities_outside_the_study_are_refused(tmp_path):
    p = ref(tmp_path, "--velocities", "1.0", "2.0")
    assert p.returncode != 0 and "--velocities 2 m/s is not one of the study's velocities (allowed: 1)" in p.stderr
    assert not (tmp_path / "ref" / "runs").exists()


def test_keep_refuses_to_drop_a_kept_run_the_study_has_not_redone(tmp_path, capsys):
    """A kept run missing from this study's finished runs (a kept run of another config not rerun
    yet, or a point outside --velocities) is not lost by rewriting the kept folder: nothing is kept, and why is said."""
    from studies import paperbox as r
    base, kept = tmp_path / "ref", tmp_path / "kept"
    base.mkdir()
    (base / "runs.csv").write_text("run\nv3_x0\n")
    for run in ("v3_x0", "v1_x0"):
        (kept / "ci_sphere" / "runs" / run).mkdir(parents=True)
        (kept / "ci_sphere" / "runs" / run / "meta.json").write_text("{}")
    before = sorted(str(q.relative_to(kept)) for q in kept.rglob("*"))
    assert r.keep({"name": "ci_sphere"}, "study.yaml", {}, {}, str(base), str(kept / "ci_sphere")) is False
    assert "holds runs this study has not finished (v1_x0)" in capsys.readouterr().out
    assert sorted(str(q.relative_to(kept)) for q in kept.rglob("*")) == before


def test_report_without_runs_is_an_error(tmp_path):
    p = ref(tmp_path, "--report-only")
    assert p.returncode != 0 and "nothing to report" in p.stderr
    assert not (tmp_path / "ref" / "summary.csv").exists()


@pytest.mark.yade
@pytest.mark.liggghts
def test_paperbox_runs_resumes_and_keeps(ci_inputs, tmp_path):
    p = ref(tmp_path, "--keep")
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    runs = pd.read_csv(tmp_path / "ref" / "runs.csv")
    assert len(runs) == 2 and set(runs.law) == {"matched_damped"}
    from dragcore import bedfile
    (Lx, Ly, z0, z1), sph = bedfile.read_bed(ci_inputs[1])
    tiled_path, = (tmp_path / "ref" / "beds").glob("*/tiled_2x1/bed.txt")   # the study's own bed cache (--out)
    (tx, ty, t0, t1), tiled = bedfile.read_bed(str(tiled_path))
    base = len(sph)
    assert len(tiled) == 2 * base and (tx, ty, t0, t1) == pytest.approx((2 * Lx, Ly, z0, z1))
    assert (runs.particles + runs.removed == 2 * base).all()
    s = pd.read_csv(tmp_path / "ref" / "summary.csv")
    assert len(s) == 1 and s.n.iloc[0] == 2 and s.se_kind.iloc[0] == "realisations"
    assert s.F_d.iloc[0] == pytest.approx(runs.F_d.mean())
    # kept: the summary, each run's force history and its provenance
    kept = tmp_path / "kept" / "ci_sphere"
    key = (kept / "bed_key").read_text().strip()
    assert bedfile.read_bed(str(tmp_path / "kept" / "beds" / key / "bed.txt"))[1] == sph   # the base bed, kept once
    assert pd.read_csv(kept / "summary.csv").F_d.iloc[0] == pytest.approx(s.F_d.iloc[0])
    for run in runs.run:
        meta = json.load(open(kept / "runs" / run / "meta.json"))
        assert meta["provenance"]["liggghts"] and meta["law"] == "matched_damped"
        rows = round(0.3 / meta["config"]["drag"]["record_interval_D"])   # 0.3 D of travel
        assert len(pd.read_csv(kept / "runs" / run / "force.csv")) == rows
    from studies.paperbox import load_kept
    assert load_kept("ci_sphere", str(tmp_path / "kept")).F_d.iloc[0] == pytest.approx(s.F_d.iloc[0])
    p = ref(tmp_path)
    assert p.returncode == 0 and "0 to run" in p.stdout
    # a new machine: what is kept is copied in, not recomputed; a kept run of another config is rerun
    import shutil
    shutil.rmtree(tmp_path / "ref")
    other = kept / "runs" / runs.run.iloc[1] / "meta.json"
    meta = json.load(open(other))
    meta["config"]["drag"]["travel_D"] = 0.25
    other.write_text(json.dumps(meta))
    p = ref(tmp_path)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert p.stdout.count("(kept, not rerun)") == 1 and "is of another config: rerun" in p.stdout
    assert "1 to run" in p.stdout
    again = pd.read_csv(tmp_path / "ref" / "runs.csv")
    assert again.F_d.iloc[0] == pytest.approx(runs.F_d.iloc[0], rel=1e-12)
