"""Sweep progress: how many of the profile's runs are finished (meta.json written).

python -m analysis.sweep CONFIG.json RESULTS_DIR
"""
import json
import sys

from .results import expected_runs
from .config import velocity_tag
import os


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    cfg = json.load(open(argv[0]))
    runs = expected_runs(cfg)
    done = [r for r in runs if os.path.isfile(os.path.join(argv[1], "runs", r[0], velocity_tag(r[1]), "meta.json"))]
    walls = []
    for s, v in done:
        with open(os.path.join(argv[1], "runs", s, velocity_tag(v), "meta.json")) as fh:
            walls.append(json.load(fh).get("wall_time_s") or 0)
    print(f"[sweep {cfg['profile']}] {len(done)}/{len(runs)} runs done ({100 * len(done) / len(runs):.0f} %), "
          f"{sum(walls):.0f} s of run time so far", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
