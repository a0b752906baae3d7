"""analysis/bedseed.py and `make bed`: a kept bed of the same bed keys is verified and copied, not
built; a damaged one is refused; with none kept (or BED_FROM=) the bed is built."""
import filecmp
import json
import os
import subprocess
import sys

from conftest import ROOT
from analysis.config import bed_key, resolve
from dragcore import bedfile


def kept_bed(root, cfg):
    d = os.path.join(root, bed_key(cfg))
    os.makedirs(d)
    bedfile.write_bed(os.path.join(d, "bed.txt"), (0.05, 0.04, 0.0, 0.05),
                      [(0.01, 0.01, 0.01, 0.002, True), (0.02, 0.02, 0.02, 0.002, False)], "ci")
    json.dump({"particles": 2, "provenance": {"git_commit": "abc"}, "phi_interior": 0.59},
              open(os.path.join(d, "bed_summary.json"), "w"))
    return d


def bedseed(cfg_path, out, src):
    return subprocess.run([sys.executable, "-m", "analysis.bedseed", "--config", cfg_path, "--out", out, "--from", src],
                          cwd=ROOT, capture_output=True, text=True)


def test_kept_bed_is_copied_only_for_its_key_and_only_when_intact(tmp_path):
    cfg = resolve("ci")
    cfg_path = str(tmp_path / "config.json")
    json.dump(cfg, open(cfg_path, "w"))
    src = kept_bed(str(tmp_path / "kept"), cfg)
    p = bedseed(cfg_path, str(tmp_path / "a"), str(tmp_path / "kept"))
    assert p.returncode == 0, p.stderr
    assert filecmp.cmp(os.path.join(src, "bed.txt"), str(tmp_path / "a" / "bed.txt"), shallow=False)
    assert "built at commit abc" in p.stdout
    # another bed config (another key): none kept, exit 3 = build it
    other = resolve("ci", overrides={"bed.seed": 12345})
    json.dump(other, open(cfg_path, "w"))
    p = bedseed(cfg_path, str(tmp_path / "b"), str(tmp_path / "kept"))
    assert p.returncode == 3 and "building it" in p.stdout and not (tmp_path / "b").exists()
    # a damaged kept bed is refused, nothing copied
    json.dump(cfg, open(cfg_path, "w"))
    lines = open(os.path.join(src, "bed.txt")).read().splitlines()
    lines[4] = lines[4].replace("0.01", "0.011", 1)
    open(os.path.join(src, "bed.txt"), "w").write("\n".join(lines) + "\n")
    p = bedseed(cfg_path, str(tmp_path / "c"), str(tmp_path / "kept"))
    assert p.returncode == 1 and "checksum mismatch" in p.stderr and not (tmp_path / "c" / "bed.txt").exists()


def test_make_bed_copies_a_kept_bed_instead_of_building(tmp_path):
    """Through the Makefile, no YADE: the kept bed (a summary with every field bedplot draws) is
    copied and pictured; nothing is poured."""
    src = kept_bed(str(tmp_path / "kept"), resolve("ci"))
    summ = json.load(open(os.path.join(ROOT, "reference", "beds", "418a904c35", "bed_summary.json")))
    json.dump(summ, open(os.path.join(src, "bed_summary.json"), "w"))
    p = subprocess.run(["make", "--no-print-directory", "PROFILE=ci", f"RESULTS={tmp_path / 'res'}",
                        f"BED_FROM={tmp_path / 'kept'}", "bed"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    assert "copied the kept bed" in p.stdout and "bed.py" not in p.stdout          # not built
    assert filecmp.cmp(os.path.join(src, "bed.txt"), tmp_path / "res" / "ci" / "bed" / "bed.txt", shallow=False)
    assert (tmp_path / "res" / "ci" / "bed" / "bed.png").exists()
