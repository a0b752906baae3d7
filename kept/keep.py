"""Keep what a profile's sweep computed in the repository (the reverse of kept.seed).

    python -m kept.keep --results results/<p> --to reference/<p>_figure3

Copies into the kept folder: the effective config, the bed's summary, the figures and tables that
exist (figure3/4/5 .png and .csv, summary.md, the per-run table runs.csv) and every finished run of the profile that
ran on this bed (force.csv, meta.json: config, solver versions, commit, machine, wall time). Runs
that `make seed` copied in from another kept folder are not copied again (they are kept where they
came from; keep.json lists them). keep.json records the commits the runs ran at (each meta.json
has its own), the keeping checkout's, the machine and which of the profile's runs are missing. A kept folder is one bed
build: keeping a sweep that ran on
another build of the bed into it is refused (bed builds are not bitwise reproducible, and
kept.seed says which build a run came from by the folder's bed summary). Into a folder of the
same build the runs are added: kept runs not computed here stay. A README.md in the folder (the
human account: how long it took, what shared the machine) is left as it is.
"""
import argparse
import csv
import json
import os
import shutil
import socket
import sys
from datetime import datetime, timezone

from analysis.config import run_list, same_run_config
from dragcore.gitinfo import git_commit
from kept import folder
from kept.identity import same_bed

OUTPUTS = ([os.path.join("figures", f"figure{n}.{ext}") for n in (3, 4, 5) for ext in ("png", "csv")]
           + [os.path.join("figures", "runs.csv"), "summary.md"])


def plan(cfg, results):
    """(run ids to copy, seeded run ids, missing run ids) of the profile's run list."""
    log = os.path.join(results, "runs", "seeded.csv")
    seeded = {r["run"] for r in csv.DictReader(open(log))} if os.path.isfile(log) else set()
    copy, missing = [], []
    for *_, rid in run_list(cfg):
        d = os.path.join(results, "runs", rid)
        if not (os.path.isfile(os.path.join(d, "meta.json")) and os.path.isfile(os.path.join(d, "force.csv"))):
            missing.append(rid)
        elif rid not in seeded:
            copy.append(rid)
    return copy, sorted(seeded), missing


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True, help="the profile's results folder (results/<p>)")
    ap.add_argument("--to", required=True, help="the kept folder (reference/<name>), created or added to")
    a = ap.parse_args(argv)
    cfg_path, bed_path = os.path.join(a.results, "config.json"), os.path.join(a.results, "bed", "bed_summary.json")
    for p in (cfg_path, bed_path):
        if not os.path.isfile(p):
            sys.exit(f"error: {p} does not exist: nothing to keep (make figure3 first)")
    cfg, bed = json.load(open(cfg_path)), json.load(open(bed_path))
    dest = a.to.rstrip("/")
    kept_bed, kept_cfg = os.path.join(dest, "bed_summary.json"), os.path.join(dest, "config.json")
    if os.path.isfile(kept_bed) and not same_bed(json.load(open(kept_bed)), bed):
        sys.exit(f"error: {dest} holds runs of another build of the bed (its bed_summary.json differs from "
                 f"{bed_path}): keep this sweep in another folder")
    if os.path.isfile(kept_cfg) and not same_run_config(json.load(open(kept_cfg)), cfg, stage="runs"):
        sys.exit(f"error: {dest} holds runs of another run config (config.json differs in the keys a run reads): "
                 "keep this sweep in another folder")
    copy, seeded, missing = plan(cfg, a.results)
    if not copy:
        sys.exit(f"error: no finished run of {a.results} was computed here (seeded: {len(seeded)}, missing: {len(missing)}): "
                 "nothing to keep")
    commit, dirty = git_commit()
    ran = sorted({str((json.load(open(os.path.join(a.results, "runs", r, "meta.json"))).get("provenance") or {}).get("git_commit"))
                  for r in copy})
    with folder.rewritten(dest, carry="*") as tmp:
        shutil.copy(cfg_path, os.path.join(tmp, "config.json"))
        shutil.copy(bed_path, os.path.join(tmp, "bed_summary.json"))
        for rel in OUTPUTS:
            src = os.path.join(a.results, rel)
            if os.path.isfile(src):
                shutil.copy(src, os.path.join(tmp, os.path.basename(rel)))
        for rid in copy:
            d = os.path.join(tmp, "runs", rid)
            shutil.rmtree(d, ignore_errors=True)
            folder.copy_run(os.path.join(a.results, "runs", rid), d, ("force.csv", "meta.json"))
        kept_runs = sorted(os.path.relpath(os.path.dirname(p), os.path.join(tmp, "runs"))
                           for p in _metas(os.path.join(tmp, "runs")))
        info = {"profile": cfg.get("profile"), "kept_at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                "kept_by_commit": commit, "kept_by_dirty": dirty, "runs_ran_at_commits": ran,
                "kept_on_host": socket.gethostname(), "results": os.path.abspath(a.results), "computed_here": copy,
                "seeded_not_copied": seeded, "missing": missing, "runs_in_folder": kept_runs}
        with open(os.path.join(tmp, "keep.json"), "w") as fh:
            json.dump(info, fh, indent=1)
    print(f"[keep] {len(copy)} runs computed here kept in {dest} ({len(kept_runs)} in the folder; "
          f"{len(seeded)} seeded runs left where they came from, {len(missing)} missing)")
    return 0


def _metas(root):
    for d, _, files in os.walk(root):
        if "meta.json" in files:
            yield os.path.join(d, "meta.json")


if __name__ == "__main__":
    sys.exit(main())
