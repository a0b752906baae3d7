"""kept/bedseed.py and `make bed`: a kept bed of the same bed keys is verified and copied, not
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
    json.dump({"particles": 2, "provenance": {"git_commit": "abc"}, "phi_interior": 0.59,
               "bed_code": bedfile.bed_code_fingerprint(ROOT)},
              open(os.path.join(d, "bed_summary.json"), "w"))
    return d


def bedseed(cfg_path, out, src):
    return subprocess.run([sys.executable, "-m", "kept.bedseed", "--config", cfg_path, "--out", out, "--from", src],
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


def test_a_kept_bed_of_other_bed_code_is_not_used(tmp_path):
    cfg = resolve("ci")
    cfg_path = str(tmp_path / "config.json")
    json.dump(cfg, open(cfg_path, "w"))
    src = kept_bed(str(tmp_path / "kept"), cfg)
    summ = json.load(open(os.path.join(src, "bed_summary.json")))
    for code, where in ((None, None), ("0123456789", "summary"), ("0123456789", "code.json")):
        summ.pop("bed_code", None)
        if where == "summary":
            summ["bed_code"] = code
        json.dump(summ, open(os.path.join(src, "bed_summary.json"), "w"))
        if where == "code.json":
            json.dump({"bed_code": code, "why": "test"}, open(os.path.join(src, "code.json"), "w"))
        out = tmp_path / f"out-{where}"
        p = bedseed(cfg_path, str(out), str(tmp_path / "kept"))
        assert p.returncode == 3 and "built by other bed code" in p.stdout, p.stdout + p.stderr
        assert not out.exists()
    # a code.json naming this checkout's code (a bed built before the summary recorded it): used
    json.dump({"bed_code": bedfile.bed_code_fingerprint(ROOT), "why": "test"}, open(os.path.join(src, "code.json"), "w"))
    assert bedseed(cfg_path, str(tmp_path / "d"), str(tmp_path / "kept")).returncode == 0


def test_the_code_fingerprint_counts_statements_not_comments_or_docstrings():
    a = 'def f(x):\n    """Doc."""\n    return x + 1  # one\n'
    same = 'def f(x):\n    # a comment\n    """Another doc."""\n\n    return x+1\n'
    other = 'def f(x):\n    """Doc."""\n    return x + 2\n'
    assert bedfile.code_fingerprint([a]) == bedfile.code_fingerprint([same])
    assert bedfile.code_fingerprint([a]) != bedfile.code_fingerprint([other])
    assert bedfile.code_fingerprint([a, a]) != bedfile.code_fingerprint([a])


def test_every_kept_bed_names_the_code_that_built_it():
    """The kept beds are reused by this checkout only while they name its bed code; a change of
    bed.py, common.py or bedfile.py makes them rebuild until they are rebuilt or re-attested."""
    from kept.bedseed import kept_bed_code
    beds = os.path.join(ROOT, "reference", "beds")
    now = bedfile.bed_code_fingerprint(ROOT)
    for key in sorted(os.listdir(beds)):
        assert kept_bed_code(os.path.join(beds, key)) == now, (
            f"reference/beds/{key} names bed code {kept_bed_code(os.path.join(beds, key))}, this checkout's is {now}: "
            "rebuild it (make bed BED_FROM=) or, if the change cannot alter a bed, say why in its code.json")


def test_make_bed_copies_a_kept_bed_instead_of_building(tmp_path):
    """Through the Makefile, no YADE: the kept bed (a summary with every field bedplot draws) is
    copied and pictured; nothing is poured."""
    src = kept_bed(str(tmp_path / "kept"), resolve("ci"))
    summ = json.load(open(os.path.join(ROOT, "reference", "beds", "418a904c35", "bed_summary.json")))
    summ["bed_code"] = bedfile.bed_code_fingerprint(ROOT)
    json.dump(summ, open(os.path.join(src, "bed_summary.json"), "w"))
    p = subprocess.run(["make", "--no-print-directory", "PROFILE=ci", f"RESULTS={tmp_path / 'res'}",
                        f"BED_FROM={tmp_path / 'kept'}", "bed"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    assert "copied the kept bed" in p.stdout and "bed.py" not in p.stdout          # not built
    assert filecmp.cmp(os.path.join(src, "bed.txt"), tmp_path / "res" / "ci" / "bed" / "bed.txt", shallow=False)
    assert (tmp_path / "res" / "ci" / "bed" / "bed.png").exists()
