"""Independent runs (YADE or LIGGGHTS processes), a few at a time, each skipped when its meta.json
exists: a killed check resumes where it stopped and never loses a finished run."""
import json
import os
import subprocess
from concurrent.futures import ThreadPoolExecutor

import pandas as pd

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KEPT = os.path.join(ROOT, "reference")     # the kept data: runs and beds a new machine copies, not recomputes


def run_all(tasks, jobs, tag, done_file="meta.json"):
    """tasks: [(label, command, out_dir)], each done once out_dir/done_file exists (written last).
    Each run logs to out_dir + '.log'; returns the number failed."""
    todo = [t for t in tasks if not os.path.isfile(os.path.join(t[2], done_file))]
    print(f"[{tag}] {len(tasks) - len(todo)} runs done, {len(todo)} to run, {jobs} at a time", flush=True)

    def one(t):
        label, cmd, out = t
        os.makedirs(os.path.dirname(out), exist_ok=True)
        with open(out + ".log", "w") as log:
            p = subprocess.run(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
        print(f"[{tag}] {'done' if p.returncode == 0 else 'FAILED'}: {label} (log {out}.log)", flush=True)
        return p.returncode

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        codes = list(ex.map(one, todo))
    return sum(1 for c in codes if c != 0)


def read_run(out_dir):
    """(meta, force.csv as a DataFrame) of a finished run, None while meta.json is missing."""
    meta = os.path.join(out_dir, "meta.json")
    if not os.path.isfile(meta):
        return None
    with open(meta) as fh:
        return json.load(fh), pd.read_csv(os.path.join(out_dir, "force.csv"))


def found_runs(root):
    """Every finished run folder below root."""
    out = []
    for d, _, files in os.walk(root):
        if "meta.json" in files and "force.csv" in files:
            out.append(d)
    return sorted(out)


def shape_of(meta):
    if meta.get("shape"):
        return meta["shape"]["name"]
    return os.path.splitext(os.path.basename(meta.get("stl", "?")))[0]
