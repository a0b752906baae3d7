"""One LIGGGHTS drag run: generate the deck, run LIGGGHTS, write force.csv and meta.json like drag.py.

    python -m liggghts.run CONFIG.json BED.txt SHAPE.stl VELOCITY OUT_DIR --law matched|hertz|hooke

force.csv has drag.py's columns (docs/runs.md); `contacts` is not measured here (NaN).
meta.json is written last, so its presence means the run is complete; a killed
run leaves neither, and rerunning starts it again.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time

import numpy as np

from dragcore.steady import FORCE_COLUMNS, steady_mean
from liggghts import deck
from dragcore.gitinfo import git_commit
from dragcore.progress import Progress

ROOT = deck.ROOT
INSTALL = "LIGGGHTS is not installed: run `make setup` (apt-get install -y liggghts, Debian 12)"


def liggghts_binary():
    exe = shutil.which("liggghts")
    if exe is None:
        sys.exit(f"error: {INSTALL}")
    return exe


def liggghts_version():
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "liggghts"], capture_output=True, text=True)
        return out.stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def read_force(path, info, velocity):
    """fix ave/time output -> force.csv rows (t, x, F_d = -Fx, ...)."""
    data = np.loadtxt(path, comments="#", ndmin=2)
    n = info["steps_per_row"]
    step0 = 0  # the deck resets the step counter at the start of the drive
    rows = []
    for r in data:
        k = int(round((r[0] - step0) / n))
        if k < 1:
            continue  # a row at the start of the run (the setup pass), not an interval average
        # label the row with its nominal displacement k * record_interval, as drag.py's rows, so
        # both solvers' windows take the same rows; the true one differs by < half a step (dt v)
        x = k * info["interval"]
        t = x / velocity
        rows.append([t, x, -r[1], r[1], r[2], r[3], r[4], r[5], r[6], math.nan, r[7], n])
    return np.array(rows)


def command(exe, ranks):
    """LIGGGHTS itself, or under mpirun on `ranks` processes (a paper-size bed; LIGGGHTS splits the box)."""
    if ranks == 1:
        return [exe]
    mpi = shutil.which("mpirun")
    if mpi is None:
        sys.exit("error: --ranks > 1 needs mpirun (apt-get install -y openmpi-bin)")
    # shared-memory transport only (one node); root is allowed because CI and containers run as root
    return [mpi, "--allow-run-as-root", "--bind-to", "none", "--mca", "btl", "self,vader", "-np", str(ranks), exe]


def run(cfg_path, bed, stl, velocity, out, law, shift_dp=0.0, progress=True, ranks=1):
    exe = liggghts_binary()
    cfg = json.load(open(cfg_path))
    work = out + ".work"
    shutil.rmtree(work, ignore_errors=True)
    commit, dirty = git_commit()   # the code the deck is made from (read now, not when the run ends)
    info = deck.make(cfg, bed, stl, velocity, law, work, shift_dp)
    total = info["settle_steps"] + info["drive_steps"]
    t0 = time.time()
    log = open(os.path.join(work, "screen.txt"), "w")
    p = subprocess.Popen(command(exe, ranks) + ["-in", "in.drag", "-log", "log.liggghts"], cwd=work,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    prog = Progress(f"liggghts {law} v={velocity:g}", every=10.0)   # the scenes' ETA: the recent rate
    thermo, runs_seen = False, 0
    for line in p.stdout:
        log.write(line)
        s = line.split()
        if s[:1] == ["Step"]:
            runs_seen += 1
        thermo = (thermo or s[:1] == ["Step"]) and not line.startswith("Loop time")
        if progress and thermo and s and s[0].isdigit():
            # the deck resets the step counter after the settle run: the drive's steps come after it
            done = int(s[0]) + (info["settle_steps"] if runs_seen > 1 and info["settle_steps"] else 0)
            prog(min(done / max(total, 1), 1.0), f"step {done}/{total}")
    p.wait()
    log.close()
    wall = time.time() - t0
    if p.returncode != 0:
        tail = open(os.path.join(work, "screen.txt")).read()[-2000:]
        sys.exit(f"error: LIGGGHTS failed (exit {p.returncode}) in {work}:\n{tail}")
    rows = read_force(os.path.join(work, deck.FORCE_FILE), info, velocity)
    travel, window = cfg["derived"]["travel"], cfg["derived"]["window"]
    if len(rows) < info["rows"]:  # x of a row is k * steps_per_row * dt * v: within half a step of k * interval
        sys.exit(f"error: the LIGGGHTS run stopped at x = {rows[-1, 1] if len(rows) else 0:.4g} m of {travel:.4g} m")
    Fbar, se, nb = steady_mean(rows[:, 1], rows[:, 2], rows[:, 11], window)
    os.makedirs(out, exist_ok=True)
    tmp = os.path.join(out, "force.csv.part")
    with open(tmp, "w") as fh:
        fh.write(",".join(FORCE_COLUMNS) + "\n")
        for r in rows:
            fh.write(",".join("%.9g" % v for v in r) + "\n")
    os.replace(tmp, os.path.join(out, "force.csv"))
    for f in ("in.drag", "log.liggghts"):
        shutil.copy(os.path.join(work, f), os.path.join(out, f))
    meta = {"solver": "liggghts", "law": law, "config": cfg, "bed": bed, "stl": stl, "velocity": velocity,
            "shift_dp": shift_dp, "ranks": ranks, "provenance": {"liggghts": liggghts_version(), "git_commit": commit, "git_dirty": dirty},
            "particles": info["particles"], "removed": info["removed"], "dt": info["dt"],
            "steps_driven": info["drive_steps"], "wall_time_s": wall,
            "us_per_particle_step": 1e6 * wall / max(info["particles"] * total, 1),  # wall time, all ranks together
            "F_d_mean": Fbar, "F_d_stderr": se, "F_d_blocks": nb, "window": window, "travel": travel}
    tmp = os.path.join(out, "meta.json.part")
    with open(tmp, "w") as fh:
        json.dump(meta, fh, indent=1, sort_keys=True)
    os.replace(tmp, os.path.join(out, "meta.json"))
    shutil.rmtree(work, ignore_errors=True)
    print(f"[liggghts {law}] v = {velocity:g} m/s: F_d = {Fbar:.5g} +- {se:.2g} N; {wall:.0f} s", flush=True)
    return meta


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config"); ap.add_argument("bed"); ap.add_argument("stl")
    ap.add_argument("velocity", type=float); ap.add_argument("out")
    ap.add_argument("--law", choices=deck.LAWS, required=True)
    ap.add_argument("--shift-dp", type=float, default=0.0, help="shift the bed along x by this many d_p")
    ap.add_argument("--ranks", type=int, default=1, help="MPI processes (default 1: no mpirun)")
    a = ap.parse_args(argv)
    if not 1 <= a.ranks <= 1024:
        sys.exit(f"error: --ranks {a.ranks} is out of range (allowed: 1 to 1024)")
    if not (math.isfinite(a.velocity) and 0 < a.velocity <= 100):
        sys.exit(f"error: velocity {a.velocity!r} m/s is out of range (allowed: 0 < v <= 100 m/s)")
    if not os.path.isfile(a.stl):
        sys.exit(f"error: intruder STL {a.stl!r} does not exist (build it with `make shapes`)")
    try:
        run(a.config, a.bed, a.stl, a.velocity, a.out, a.law, a.shift_dp, ranks=a.ranks)
    except deck.DeckError as e:
        sys.exit(f"error: {e}")


if __name__ == "__main__":
    main()
