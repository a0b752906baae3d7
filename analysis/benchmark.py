"""Speed against error of the intruder-contact options, on a profile's bed and sphere intruder.

python -m analysis.benchmark --config CONFIG.json --bed BED --stl SPHERE.stl --out DIR [--v 1.0]

Runs drag.py three times (contact single, sphere body, raw facets) and writes
DIR/benchmark.json and DIR/benchmark.csv: wall time of the driven phase,
particle-steps, us per particle-step, F_d with its standard error, and the
error of F_d against the sphere-body reference. Machine and provenance are
recorded. Speed is measured here, never asserted in a test.
"""
import argparse
import json
import os
import platform
import subprocess
import sys

import pandas as pd


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", required=True); ap.add_argument("--bed", required=True)
    ap.add_argument("--stl", required=True); ap.add_argument("--out", required=True)
    ap.add_argument("--v", type=float, default=1.0); ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args(argv)
    rows = []
    for contact in ("sphere", "single", "facets"):
        out = os.path.join(a.out, f"{contact}_v{a.v:g}")
        if not os.path.isfile(os.path.join(out, "meta.json")):
            subprocess.run(["yade", f"-j{a.threads}", "-n", "-x", "yade_scripts/drag.py", a.config, a.bed, a.stl,
                            str(a.v), out, "--contact", contact], check=True)
        m = json.load(open(os.path.join(out, "meta.json")))
        rows.append({"contact": contact, "v": a.v, "F_d": m["F_d_mean"], "F_d_se": m["F_d_stderr"],
                     "drive_wall_s": m["drive_wall_time_s"], "steps": m["steps_driven"], "particles": m["particles"],
                     "particle_steps": m["steps_driven"] * m["particles"],
                     "us_per_particle_step": m["us_per_particle_step"], "threads": a.threads})
    t = pd.DataFrame(rows)
    ref = float(t.loc[t.contact == "sphere", "F_d"].iloc[0])
    t["rel_error_vs_sphere_body"] = t["F_d"] / ref - 1
    t["cost_vs_sphere_body"] = t["drive_wall_s"] / float(t.loc[t.contact == "sphere", "drive_wall_s"].iloc[0])
    os.makedirs(a.out, exist_ok=True)
    t.to_csv(os.path.join(a.out, "benchmark.csv"), index=False)
    info = {"machine": {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                        "host": platform.node(), "python": sys.version.split()[0]},
            "config": a.config, "rows": rows}
    with open(os.path.join(a.out, "benchmark.json"), "w") as fh:
        json.dump(info, fh, indent=1)
    print(t.to_string(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
