"""One LIGGGHTS drag run: generate the deck, run LIGGGHTS, write force.csv and meta.json like drag.py.

    python -m liggghts.run CONFIG.json BED.txt SHAPE.stl VELOCITY OUT_DIR --law LAW [--ranks N] [--restart-every STEPS]

force.csv has drag.py's columns (docs/runs.md); `contacts` is not measured here (NaN).
meta.json is written last, so its presence means the run is complete; a killed
run leaves neither. With --restart-every N the drive writes a LIGGGHTS restart file every N
steps (OUT_DIR.work/drive.<step>.restart, liggghts/deck.py): the same command started again on a
killed run resumes from the newest complete one (same config, bed, shape, velocity, law, shift,
ranks), else it starts again.
"""
import argparse
import io
import json
import math
import os
import shutil
import subprocess
import sys
import time
import warnings

import numpy as np

from dragcore.bands import for_velocity
from dragcore.files import write_json_atomic
from dragcore.gitinfo import git_commit
from dragcore.progress import Progress
from dragcore.steady import BOX_COLUMNS, FORCE_COLUMNS, box_window_means, steady_mean
from liggghts import deck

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


def rows_from(data, info, velocity):
    """fix ave/time rows (step, Fx..Tz, KE[, F_top, F_bottom[, the lid's rise]]) -> force.csv rows (t, x, F_d = -Fx, ...,
    then the box: lid_rise (0 with fixed layers), F_top, F_bottom; phi_bed and Pz_bed are not measured
    here (NaN); a row of a deck older than the box columns has NaN for them too)."""
    n = info["steps_per_row"]
    rows = []
    for r in data:
        k = int(round(r[0] / n))   # the deck resets the step counter at the start of the drive
        if k < 1:
            continue  # a row at the start of the run (the setup pass), not an interval average
        # label the row with its nominal displacement k * record_interval, as drag.py's rows, so
        # both solvers' windows take the same rows; the true one differs by < half a step (dt v)
        x = k * info["interval"]
        t = x / velocity
        # the lid's rise (its own column, with the lid), else 0: the fixed layers do not move
        box = [r[10] if len(r) >= 11 else 0.0, r[8], r[9]] if len(r) >= 10 else [math.nan] * 3
        rows.append([t, x, -r[1], r[1], r[2], r[3], r[4], r[5], r[6], math.nan, r[7], n, *box, math.nan, math.nan])
    return np.array(rows)


def command(exe, ranks):
    """LIGGGHTS itself, or under mpirun on `ranks` processes (a paper-size bed; LIGGGHTS splits the box)."""
    if ranks == 1:
        # line-buffered: LIGGGHTS' stdout into a pipe is block-buffered, and the progress lines
        # (read from its thermo output) would arrive 20,000 steps late
        stdbuf = shutil.which("stdbuf")
        return [stdbuf, "-oL", exe] if stdbuf else [exe]
    mpi = shutil.which("mpirun")
    if mpi is None:
        sys.exit("error: --ranks > 1 needs mpirun (apt-get install -y openmpi-bin)")
    # shared-memory transport only (one node); root is allowed because CI and containers run as root
    return [mpi, "--allow-run-as-root", "--bind-to", "none", "--mca", "btl", "self,vader", "-np", str(ranks), exe]


def read_rows(work, state):
    """force.csv rows of every leg: force.txt, then each resumed leg's force.<step>.txt, which
    replaces the rows after its restart step (a killed leg's later rows are recomputed)."""
    by_step = {}
    for leg in state["legs"]:
        path = os.path.join(work, leg["force_file"])
        if not os.path.isfile(path) or os.path.getsize(path) == 0:
            continue
        text = open(path).read()
        # fix ave/time writes whole lines: a last line without its newline was cut by a kill
        text = text[:text.rfind("\n") + 1]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")    # a leg killed before its first row: a header only
            data = np.loadtxt(io.StringIO(text), comments="#", ndmin=2)
        if not len(data):
            continue
        for k in [k for k in by_step if k > leg["from_step"]]:
            del by_step[k]
        for r in data:
            by_step[int(round(r[0]))] = r
    return [by_step[k] for k in sorted(by_step)]


def usable_restart(work, state):
    """The newest restart file known complete: LIGGGHTS writes it at the end of its step, after
    fix ave/time's row of that step, so a row of a later step proves it finished. Older ones go
    (a paper-box file is 46 MB; the running leg calls this too, so a run keeps one or two)."""
    steps = sorted(int(f.split(".")[1]) for f in os.listdir(work) if f.startswith("drive.") and f.endswith(".restart"))
    rows = read_rows(work, state)
    last = int(round(rows[-1][0])) if rows else -1
    good = [s for s in steps if s < last]
    for s in good[:-1]:
        os.remove(os.path.join(work, f"drive.{s}.restart"))
    return (good[-1], os.path.join(work, f"drive.{good[-1]}.restart")) if good else (None, None)


def run(cfg_path, bed, stl, velocity, out, law, shift_dp=0.0, progress=True, ranks=1, restart_every=0, intruder="mesh"):
    exe = liggghts_binary()
    cfg = for_velocity(json.load(open(cfg_path)), velocity)   # a profile with velocity bands: this run's (its E, dt, travel)
    work = out + ".work"
    state_path = os.path.join(work, "run.json")
    commit, dirty = git_commit()   # the code the deck is made from (read now, not when the run ends)
    # what a restart must share with this run (the ranks too: LIGGGHTS splits the box by them)
    key = {"config": cfg, "bed": os.path.abspath(bed), "stl": os.path.abspath(stl), "velocity": velocity,
           "law": law, "shift_dp": shift_dp, "ranks": ranks, "restart_every": restart_every}
    if intruder != "mesh":   # a mesh run's key as before, so that its restart files stay usable
        key["intruder"] = intruder
    state = json.load(open(state_path)) if os.path.isfile(state_path) else None
    step0 = restart = None
    if state is not None and state["key"] == key:
        step0, restart = usable_restart(work, state)
    if restart is None:
        shutil.rmtree(work, ignore_errors=True)
        info = deck.make(cfg, bed, stl, velocity, law, work, shift_dp, restart_every=restart_every, intruder=intruder)
        state = {"key": key, "info": info, "legs": [{"from_step": -1, "force_file": deck.FORCE_FILE, "wall_s": 0.0,
                                                     "git_commit": commit, "git_dirty": dirty}]}
        deck_file = "in.drag"
    else:
        info = state["info"]
        force_file = deck.resume(cfg, info, work, restart)
        state["legs"].append({"from_step": step0, "force_file": force_file, "wall_s": 0.0,
                              "git_commit": commit, "git_dirty": dirty})
        deck_file = "in.resume"
        print(f"[liggghts {law}] resuming v={velocity:g} from drive step {step0} of {info['drive_steps']} "
              f"(leg {len(state['legs'])})", flush=True)
    write_json_atomic(state_path, state)
    total = info["settle_steps"] + info["drive_steps"]
    t0 = time.time()
    log = open(os.path.join(work, f"screen.{len(state['legs'])}.txt"), "w", buffering=1)   # line by line: readable while it runs
    p = subprocess.Popen(command(exe, ranks) + ["-in", deck_file, "-log", f"log.{len(state['legs'])}.liggghts"], cwd=work,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    prog = Progress(f"liggghts {law} v={velocity:g}", every=10.0)   # the scenes' ETA: the recent rate
    thermo, runs_seen = False, 0
    # a fresh deck runs the settle, resets the step counter and drives; a resumed one only drives on
    drive_offset = info["settle_steps"]
    saved = t0
    for line in p.stdout:
        log.write(line)
        if time.time() - saved > 60:   # a killed leg's wall time is counted too
            saved = time.time()
            state["legs"][-1]["wall_s"] = saved - t0
            write_json_atomic(state_path, state)
            if restart_every:
                usable_restart(work, state)
        s = line.split()
        if s[:1] == ["Step"]:
            runs_seen += 1
        thermo = (thermo or s[:1] == ["Step"]) and not line.startswith("Loop time")
        if progress and thermo and s and s[0].isdigit():
            driving = restart is not None or runs_seen > 1 or not info["settle_steps"]
            done = int(s[0]) + (drive_offset if driving else 0)
            prog(min(done / max(total, 1), 1.0), f"step {done}/{total}")
    p.wait()
    log.close()
    state["legs"][-1]["wall_s"] = time.time() - t0
    write_json_atomic(state_path, state)
    wall = sum(leg["wall_s"] for leg in state["legs"])
    if p.returncode != 0:
        tail = open(log.name).read()[-2000:]
        sys.exit(f"error: LIGGGHTS failed (exit {p.returncode}) in {work}:\n{tail}")
    rows = rows_from(read_rows(work, state), info, velocity)
    travel, window = cfg["derived"]["travel"], cfg["derived"]["window"]
    if len(rows) < info["rows"]:  # x of a row is k * steps_per_row * dt * v: within half a step of k * interval
        sys.exit(f"error: the LIGGGHTS run stopped at x = {rows[-1, 1] if len(rows) else 0:.4g} m of {travel:.4g} m")
    Fbar, se, nb = steady_mean(rows[:, 1], rows[:, 2], rows[:, 11], window)
    box = box_window_means(rows, window)
    os.makedirs(out, exist_ok=True)
    tmp = os.path.join(out, "force.csv.part")
    with open(tmp, "w") as fh:
        fh.write(",".join(FORCE_COLUMNS + BOX_COLUMNS) + "\n")
        for r in rows:
            fh.write(",".join("%.9g" % v for v in r) + "\n")
    os.replace(tmp, os.path.join(out, "force.csv"))
    shutil.copy(os.path.join(work, "in.drag"), os.path.join(out, "in.drag"))
    with open(os.path.join(out, "log.liggghts"), "w") as fh:   # every leg's log, in order
        for k in range(1, len(state["legs"]) + 1):
            fh.write(open(os.path.join(work, f"log.{k}.liggghts")).read())
    meta = {"solver": "liggghts", "law": law, "config": cfg, "bed": bed, "stl": stl, "velocity": velocity,
            "shift_dp": shift_dp, "ranks": ranks, "intruder": intruder,
            # the code of the first leg (the deck's); every leg's commit beside it
            "provenance": {"liggghts": liggghts_version(), "git_commit": state["legs"][0]["git_commit"],
                           "git_dirty": any(leg["git_dirty"] for leg in state["legs"]),
                           "legs": [{k: leg[k] for k in ("from_step", "git_commit", "wall_s")} for leg in state["legs"]]},
            "particles": info["particles"], "removed": info["removed"], "dt": info["dt"],
            "steps_driven": info["drive_steps"], "wall_time_s": wall,
            "us_per_particle_step": 1e6 * wall / max(info["particles"] * total, 1),  # wall time, all ranks together
            "restart_every": restart_every, "resumed_from_steps": [leg["from_step"] for leg in state["legs"][1:]],
            "F_d_mean": Fbar, "F_d_stderr": se, "F_d_blocks": nb, "window": window, "travel": travel,
            "boundary": info.get("boundary", "fixed"), "lid": info.get("lid"), "box_window_means": box, "cell": list(info.get("cell", []))}
    write_json_atomic(os.path.join(out, "meta.json"), meta)   # last: its presence means the run is complete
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
    ap.add_argument("--restart-every", type=int, default=0,
                    help="drive steps between restart files (0: none); a killed run started again resumes")
    ap.add_argument("--intruder", choices=deck.INTRUDERS, default="mesh",
                    help="mesh: the STL as a moving mesh; sphere: one atom of diameter D (the cross-check's bed piece)")
    a = ap.parse_args(argv)
    if not 1 <= a.ranks <= 1024:
        sys.exit(f"error: --ranks {a.ranks} is out of range (allowed: 1 to 1024)")
    if a.restart_every < 0:
        sys.exit(f"error: --restart-every {a.restart_every} is out of range (allowed: 0 = none, or a number of steps > 0)")
    if not (math.isfinite(a.velocity) and 0 < a.velocity <= 100):
        sys.exit(f"error: velocity {a.velocity!r} m/s is out of range (allowed: 0 < v <= 100 m/s)")
    if not os.path.isfile(a.stl):
        sys.exit(f"error: intruder STL {a.stl!r} does not exist (build it with `make shapes`)")
    try:
        run(a.config, a.bed, a.stl, a.velocity, a.out, a.law, a.shift_dp, ranks=a.ranks, restart_every=a.restart_every,
            intruder=a.intruder)
    except deck.DeckError as e:
        sys.exit(f"error: {e}")


if __name__ == "__main__":
    main()
