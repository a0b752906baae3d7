"""Profiles: paper is Table 1 exactly; children override only what they change; bad values are refused."""
import json
import subprocess
import sys

import pytest
import yaml

from analysis import config as C
from dragcore.names import ShapeNameError, parse_shape_name


def test_paper_is_table1():
    cfg = C.resolve("paper")
    m, b, i, d = cfg["material"], cfg["bed"], cfg["intruder"], cfg["drag"]
    assert (m["young"], m["friction"], m["rolling_friction"], m["restitution"], m["density"]) == (1e10, 0.5, 0.01, 0.9, 2460)
    assert cfg["gravity"] == 9.81
    assert (b["d_p"], b["psd_halfwidth"], b["size_dp"], b["phi"], b["pressure"]) == (0.004, 0.05, [60, 50, 30], 0.59, 1000.0)
    assert (i["diameter_dp"], i["mesh_dp"]) == (5.0, 0.1)
    assert d["dt"] == 1e-7 and cfg["derived"]["dt"] == 1e-7
    assert d["velocities"] == [0.01, 0.1, 0.2, 0.3, 0.5, 0.7, 1, 2, 3, 5, 7, 10]


@pytest.mark.parametrize("name", ["quick", "ci"])
def test_children_override_only_what_they_state(name, root):
    with open(f"{root}/configs/{name}.yaml") as fh:
        own = yaml.safe_load(fh)
    parent = C.resolve(own["inherits"])
    child = C.resolve(name)
    flat_p, flat_c, flat_own = C._flatten(parent), C._flatten(child), C._flatten(own)
    changed = {k for k in flat_c if not k.startswith("derived.") and flat_c[k] != flat_p.get(k)}
    assert changed <= set(flat_own), changed - set(flat_own)


def _write(tmp_path, over):
    base = C.load_raw("paper")
    cfg = C._merge(base, over)
    cfg["profile"] = "bad"
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(cfg))
    return tmp_path


@pytest.mark.parametrize("over, words", [
    ({"bed": {"phi": 0.7}}, ["bed.phi", "0.7", "0.64"]),
    ({"bed": {"phi": 0.4}}, ["bed.phi", "0.4", "0.52"]),
    ({"drag": {"velocities": [1.0, -2.0]}}, ["drag.velocities[1]", "-2.0", "> 0"]),
    ({"drag": {"velocities": [0.0]}}, ["drag.velocities[0]", "> 0"]),
    ({"bed": {"size_dp": [8, 50, 30]}}, ["bed.size_dp x", "8", ">= 9"]),
    ({"bed": {"size_dp": [60, 50, 12]}}, ["bed.size_dp z", "12", ">= 13"]),
    ({"bed": {"d_p": -0.004}}, ["bed.d_p", "-0.004", "> 0"]),
    ({"material": {"young": "1.0e10"}}, ["material.young", "'1.0e10'", "number"]),
    ({"material": {"yuong": 1e10}}, ["unknown key", "material.yuong"]),
    ({"drag": {"law": "hertz"}}, ["drag.law", "hertz", "cohfrict"]),
    ({"drag": {"dt": 1e-5}}, ["drag.dt", "stability limit"]),
    ({"drag": {"window_D": [2.0, 4.0]}}, ["drag.window_D", "travel_D"]),
    ({"intruder": {"grid": {"df": [3.0]}}}, ["intruder.grid.df[0]", "(2, 3)"]),
    ({"drag": {"shifts_x_dp": [0.0, 60.0]}}, ["drag.shifts_x_dp[1]", "60.0", "< bed.size_dp x = 60"]),
    ({"drag": {"shifts_y_dp": [3.0, 3.0]}}, ["drag.shifts_y_dp", "twice"]),
    ({"drag": {"shifts_x_dp": []}}, ["drag.shifts_x_dp", "at least one"]),
    ({"drag": {"ramp_D": 1.5}}, ["drag.ramp_D", "1.5", "drag.window_D[0] = 1.0"]),
    ({"drag": {"ramp_D": -0.1}}, ["drag.ramp_D", "-0.1"]),
    ({"drag": {"start_dz_dp": -9.0}}, ["drag.start_dz_dp", "-9.0", "-8.5 <= start_dz_dp <= 8.5"]),
    ({"drag": {"travel_D": 1.205, "window_D": [0.4, 1.2]}}, ["drag.travel_D = 1.205", "record_interval_D = 0.01"]),
])
def test_bad_values_are_refused_by_name(tmp_path, over, words):
    d = _write(tmp_path, over)
    with pytest.raises(C.ConfigError) as e:
        C.validate(C.load_raw("bad", str(d))) and C.derived(C.load_raw("bad", str(d)))
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_cli_exits_nonzero_and_writes_nothing(tmp_path, root):
    d = _write(tmp_path, {"bed": {"phi": 0.75}})
    out = tmp_path / "out" / "config.json"
    p = subprocess.run([sys.executable, "-m", "analysis.config", "--profile", "bad", "--config-dir", str(d),
                        "--out", str(out)], cwd=root, capture_output=True, text=True)
    assert p.returncode == 2
    assert "bed.phi" in p.stderr and "0.75" in p.stderr
    assert not out.exists()


def test_make_refuses_bad_profile(tmp_path, root):
    """The Makefile's config step stops before any work with the loader's message."""
    import shutil
    confs = tmp_path / "configs"
    shutil.copytree(f"{root}/configs", confs)          # the profiles it inherits from, beside it
    cfg = C._merge(C.load_raw("ci"), {"drag": {"velocities": [-1.0]}})
    cfg["profile"] = "zz_badtest"
    (confs / "zz_badtest.yaml").write_text(yaml.safe_dump(cfg))
    p = subprocess.run(["make", "--no-print-directory", "PROFILE=zz_badtest", f"CONFIG_DIR={confs}",
                        f"RESULTS={tmp_path / 'results'}", "config"], cwd=root, capture_output=True, text=True)
    assert p.returncode != 0
    assert "drag.velocities[0]" in p.stderr and "-1.0" in p.stderr
    assert not (tmp_path / "results" / "zz_badtest" / "config.json").exists()


def test_validate_refuses_bad_command_line_values_through_the_validator(tmp_path, root):
    """studies.validate's --velocities and --shifts are profile overrides: the loader's message names
    the key, the value and the range, and nothing is written."""
    for flag, val, key in (("--velocities", "-1", "validation.velocities[0]"), ("--shifts", "2000", "validation.shifts_dp[0]")):
        p = subprocess.run([sys.executable, "-m", "studies.validate", "--profile", "ci", flag, val,
                            "--out", str(tmp_path / "v")], cwd=root, capture_output=True, text=True)
        assert p.returncode != 0 and key in p.stderr + p.stdout and "out of range" in p.stderr + p.stdout
        assert not (tmp_path / "v").exists()


def test_shape_names_round_trip():
    cfg = C.resolve("paper")
    names = cfg["derived"]["shapes"]
    assert names[0] == "sphere" and len(names) == 10
    g = cfg["intruder"]["grid"]
    # parsed back, the names are exactly the grid's (D_f, R_r, seed) triples, each once
    parsed = [parse_shape_name(n) for n in names[1:]]
    assert sorted(parsed) == sorted((df, rr, s) for df in g["df"] for rr in g["rr"] if rr for s in g["seeds"])
    assert parse_shape_name("sphere") == (None, 0.0, 0)
    for bad in ("df2.6_rr0.2", "xx2.6_rr0.2_s1", "df2.6_rr0.2_sA", ""):
        with pytest.raises(ShapeNameError, match="expected 'sphere'"):
            parse_shape_name(bad)


def test_run_list_is_realisation_major_and_slowest_first():
    """make -j takes runs in this order: every point of a realisation before the next, and within one
    the slowest velocity (the longest runs) first, whatever order the profile lists them in."""
    run_list = C.run_list
    cfg = C.resolve("quick-r2", overrides={"drag.velocities": [1.0, 0.1, 0.3]})
    runs = run_list(cfg)
    shapes = cfg["derived"]["shapes"]
    assert len(runs) == 2 * 3 * len(shapes)
    assert [r[2] for r in runs] == [0.0] * (3 * len(shapes)) + [10.0] * (3 * len(shapes))
    assert [r[1] for r in runs[:3 * len(shapes)]] == [0.1] * len(shapes) + [0.3] * len(shapes) + [1.0] * len(shapes)
    assert len({r[4] for r in runs}) == len(runs)
    cheap = run_list(cfg, "cheapest")                # a sweep longer than a session: the fast points first
    assert [r[1] for r in cheap[:3 * len(shapes)]] == [1.0] * len(shapes) + [0.3] * len(shapes) + [0.1] * len(shapes)
    assert sorted(cheap) == sorted(runs)
    with pytest.raises(ValueError):
        run_list(cfg, "random")


def _profile(tmp_path, text):
    (tmp_path / "paper.yaml").write_text(open(C.os.path.join(C.CONFIG_DIR, "paper.yaml")).read())
    (tmp_path / "b.yaml").write_text("profile: b\ninherits: paper\n" + text)
    return str(tmp_path)


def test_a_velocity_band_gives_its_runs_their_own_stiffness_and_travel(tmp_path):
    """by_velocity: each band resolved into a complete config (its dt from its E), picked by the
    run's velocity; a caller's override wins over a band's; the runs' stamp carries the bands."""
    from dragcore.bands import for_velocity
    d = _profile(tmp_path, "by_velocity:\n  - {from_v: 2.0, overrides: {material.young: 1.0e+11, drag.dt: auto}}\n"
                           "  - {from_v: 5.0, overrides: {drag.travel_D: 4.0, drag.window_D: [1.0, 4.0]}}\n"
                           "drag: {dt: auto}\n")
    with pytest.raises(C.ConfigError) as e:
        C.resolve("b", d)
    assert "by_velocity[0].overrides: 'drag.dt' is not a per-velocity knob" in str(e.value)
    d = _profile(tmp_path, "by_velocity:\n  - {from_v: 2.0, overrides: {material.young: 1.0e+11}}\n"
                           "  - {from_v: 5.0, overrides: {drag.travel_D: 4.0, drag.window_D: [1.0, 4.0]}}\n"
                           "drag: {dt: auto}\n")
    cfg = C.resolve("b", d)
    slow, mid, fast = (for_velocity(cfg, v) for v in (1.0, 3.0, 7.0))
    assert slow is cfg and mid["material"]["young"] == 1e11 and fast["material"]["young"] == 1e10
    assert mid["derived"]["dt"] == pytest.approx(cfg["derived"]["dt"] / 10 ** 0.5)
    assert fast["derived"]["travel"] == pytest.approx(4.0 * cfg["derived"]["D"]) and for_velocity(cfg, 2.0) is mid
    assert "bands" not in mid["derived"] and "by_velocity" not in mid
    assert C.bed_key(mid) != C.bed_key(cfg)          # the band's own key; the runs drive through the profile's bed
    stamp = C.stage_stamp(cfg, "runs")
    assert [b["from_v"] for b in stamp["by_velocity"]] == [2.0, 5.0] and stamp["by_velocity"][0]["material"]["young"] == 1e11
    assert for_velocity(C.resolve("b", d, overrides={"material.young": 1e9}), 3.0)["material"]["young"] == 1e9
    # one runs stamp per velocity: a band's change touches only the runs it covers
    out = tmp_path / "res" / "config.json"
    assert C.main(["--profile", "b", "--config-dir", d, "--out", str(out)]) == 0
    stamp = lambda v: json.loads((tmp_path / "res" / f"config.runs.v{v}.json").read_text())
    assert stamp(1)["material"]["young"] == 1e10 and stamp(3)["material"]["young"] == 1e11 and stamp(7)["drag.travel_D"] == 4.0


@pytest.mark.parametrize("bands, words", [
    ("[{from_v: 2.0, overrides: {material.young: 1.0e+11}}, {from_v: 1.0, overrides: {material.young: 1.0e+9}}]",
     ["by_velocity[1].from_v = 1.0", "rise strictly"]),
    ("[{from_v: -1.0, overrides: {material.young: 1.0e+11}}]", ["by_velocity[0].from_v", "-1.0", "> 0"]),
    ("[{from_v: 2.0}]", ["by_velocity[0]", "from_v and overrides"]),
    ("[{from_v: 2.0, overrides: {drag.window_D: [1.0, 5.0]}}]", ["by_velocity[0] (from 2 m/s)", "drag.window_D", "travel_D"]),
])
def test_a_bad_velocity_band_is_refused_by_name(tmp_path, bands, words):
    with pytest.raises(C.ConfigError) as e:
        C.resolve("b", _profile(tmp_path, f"by_velocity: {bands}\ndrag: {{dt: auto}}\n"))
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_auto_threads_are_the_cores_the_run_was_given(monkeypatch):
    monkeypatch.setenv("SLURM_CPUS_PER_TASK", "16")
    assert C.resolve("paper")["drag"]["threads"] == 16
    monkeypatch.delenv("SLURM_CPUS_PER_TASK")
    assert C.resolve("paper")["drag"]["threads"] == (C.os.cpu_count() or 1)
    assert C.resolve("quick")["drag"]["threads"] == 1                      # a profile's own number stays
    with pytest.raises(C.ConfigError) as e:
        C.resolve("paper", overrides={"drag.threads": 2.5})
    assert "drag.threads = 2.5" in str(e.value) and "integer" in str(e.value)
