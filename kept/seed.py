"""Copy kept drag runs into a profile's results instead of recomputing them.

    python -m kept.seed --config results/<p>/config.json --results results/<p> --from reference/quick_figure3 [DIR ...]

A kept run (FROM/runs/<shape>/v<v>/x<sx>_y<sy>/{force.csv, meta.json}) is copied into the profile
only when it is one of the profile's runs and every config key a run reads (analysis.config
STAGE_KEYS["runs"]) is the profile's: the profile name, its velocity list or its other
realisations may differ (quick-r2's first realisation is quick's run). A kept run of another
config is left alone and said. The copied meta.json keeps the kept run's own provenance (its
commit, machine and wall time), and results/<p>/runs/seeded.csv lists every copied run with its
source and whether it ran on this checkout's bed (bed_summary.json identical) or on another build
of the same bed config: a seeded run on another build is a realisation of the same scene, not a
rerun of this bed.

Run it after the profile's bed exists (make seed does): the Makefile redoes a run whose meta.json
is older than the bed, so the copies are stamped now and a later rebuild of the bed still redoes them.
"""
import argparse
import csv
import io
import json
import os
import sys

from analysis.config import run_list
from dragcore.bands import for_velocity
from dragcore.files import write_text_atomic
from kept import folder
from kept.identity import differs, same_bed


def plan(cfg, results, src):
    """[(run id, kept dir, kept meta or None, reason or None)]: no reason means copy; a reason says why not."""
    out = []
    for shape, v, sx, sy, rid in run_list(cfg):
        dst, kept = os.path.join(results, "runs", rid), os.path.join(src, "runs", rid)
        if os.path.isfile(os.path.join(dst, "meta.json")):
            out.append((rid, kept, None, "already done here"))
            continue
        if not (os.path.isfile(os.path.join(kept, "meta.json")) and os.path.isfile(os.path.join(kept, "force.csv"))):
            out.append((rid, kept, None, "not kept"))
            continue
        with open(os.path.join(kept, "meta.json")) as fh:
            m = json.load(fh)
        why = differs(m, for_velocity(cfg, v), stage="runs", shape__name=shape, velocity=v, shift_dp=sx, shift_y_dp=sy)
        out.append((rid, kept, m, None if why is None else f"kept run of {why}: rerun"))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", required=True, help="the profile's effective config (results/<p>/config.json)")
    ap.add_argument("--results", required=True, help="the profile's results folder (results/<p>)")
    ap.add_argument("--from", dest="src", nargs="+", required=True,
                    help="folders of kept runs (runs/ below each; the first that holds a run gives it)")
    a = ap.parse_args(argv)
    for src in a.src:
        if not os.path.isdir(os.path.join(src, "runs")):
            sys.exit(f"error: --from {src!r}: no runs/ folder there (expected FROM/runs/<shape>/v<v>/x<sx>_y<sy>/)")
    bed_summary = os.path.join(a.results, "bed", "bed_summary.json")
    if not os.path.isfile(os.path.join(a.results, "bed", "bed.txt")):
        sys.exit(f"error: {a.results}/bed/bed.txt does not exist: build the bed first (make bed), "
                 "or the Makefile would redo every copied run once it is built")
    with open(a.config) as fh:
        cfg = json.load(fh)
    copied, skipped = [], {}
    for src in a.src:
        kept_bed = os.path.join(src, "bed_summary.json")
        on_this_bed = (os.path.isfile(kept_bed) and
                       same_bed(json.load(open(kept_bed)), json.load(open(bed_summary))))
        bed_note = "this bed" if on_this_bed else "another build of this bed config"
        for rid, kept, m, reason in plan(cfg, a.results, src):
            if reason:
                if reason not in ("not kept", "already done here"):
                    skipped.setdefault(rid, reason)
                continue
            skipped.pop(rid, None)                      # an earlier folder's other-config run: this one gives it
            dst = os.path.join(a.results, "runs", rid)
            folder.copy_run(kept, dst, ("force.csv", "meta.json"))
            copied.append({"run": rid, "source": os.path.relpath(kept), "source_commit": m.get("provenance", {}).get("git_commit"),
                           "source_host": m.get("provenance", {}).get("host"), "bed": bed_note})
            print(f"[seed] {rid} from {os.path.relpath(kept)} (kept, ran on {bed_note})")
    for rid, reason in skipped.items():
        print(f"[seed] {rid}: not copied ({reason})")
    log = os.path.join(a.results, "runs", "seeded.csv")
    old = list(csv.DictReader(open(log))) if os.path.isfile(log) else []
    if copied:
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=["run", "source", "source_commit", "source_host", "bed"])
        w.writeheader()
        w.writerows(old + copied)
        write_text_atomic(log, buf.getvalue())
    print(f"[seed] {len(copied)} run(s) copied from {' '.join(a.src)}, {len(skipped)} not copied; the rest are computed by make runs")


if __name__ == "__main__":
    main()
