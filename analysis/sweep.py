"""Sweep progress: how many of the profile's runs are finished (meta.json written), and an ETA.

python -m analysis.sweep CONFIG.json RESULTS_DIR [--jobs N]

The ETA is measured, not assumed: each remaining run's cost is its steps (travel / (v dt) +
settle) times the particles times the median µs per particle-step of the finished runs, the
sum spread over the runs going at once; "unknown" until a run has finished.
"""
import argparse
import json
import os
import sys

from dragcore.bands import for_velocity

from .config import run_list


def remaining_seconds(cfg, done_meta, todo, jobs):
    """Estimated wall seconds for the runs in `todo` [(shape, v, ...)], or None without a finished run."""
    rates = sorted(m["us_per_particle_step"] * m["particles"] for m in done_meta
                   if m.get("us_per_particle_step") and m.get("particles"))
    if not rates:
        return None
    us_per_step = rates[len(rates) // 2]   # median over the finished runs (one bed: similar particle counts)
    steps = sum(for_velocity(cfg, r[1])["derived"]["travel"] / (r[1] * for_velocity(cfg, r[1])["derived"]["dt"])
                + cfg["drag"]["settle_steps"] for r in todo)
    return 1e-6 * us_per_step * steps / max(1, min(jobs, len(todo)))


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m analysis.sweep")
    ap.add_argument("config"); ap.add_argument("results")
    ap.add_argument("--jobs", type=int, default=1, help="runs going at once (for the ETA)")
    a = ap.parse_args(sys.argv[1:] if argv is None else argv)
    cfg = json.load(open(a.config))
    runs = run_list(cfg)
    done, todo = [], []
    for r in runs:
        meta = os.path.join(a.results, "runs", r[4], "meta.json")
        if os.path.isfile(meta):
            with open(meta) as fh:
                done.append(json.load(fh))
        else:
            todo.append(r)
    walls = sum(m.get("wall_time_s") or 0 for m in done)
    eta = remaining_seconds(cfg, done, todo, a.jobs)
    eta_t = "ETA unknown (no run finished yet)" if eta is None else \
        f"ETA {eta:.0f} s at the finished runs' measured rate, {min(a.jobs, max(len(todo), 1))} at a time"
    if not todo:
        eta_t = "all done"
    print(f"[sweep {cfg['profile']}] {len(done)}/{len(runs)} runs done ({100 * len(done) / len(runs):.0f} %), "
          f"{walls:.0f} s of run time so far; {eta_t}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
