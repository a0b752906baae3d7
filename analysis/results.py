"""Collect a profile's runs: the per-run table, the per-point table over realisations, the
histories, what is missing.

Reads results/<profile>/runs/<shape>/v<v>/x<sx>_y<sy>/{meta.json, force.csv} (a run counts
only when meta.json exists: it is written last) and the shape sidecars.
"""
import json
import os

import pandas as pd

from dragcore.names import parse_shape_name
from dragcore.steady import is_steady, over_realisations, window_trend

from .config import run_list

COLUMNS = ["shape", "D_f", "R_r", "seed", "v", "shift_x_dp", "shift_y_dp", "F_d", "F_d_se", "A_p", "wall_time_s",
           "us_per_particle_step", "particles", "removed", "trend_rel", "trend_t", "steady"]


def load(cfg, results_dir):
    """(runs, histories, missing). runs: one row per finished run (realisation); histories keyed by
    (shape, v): the first finished realisation's force.csv (Figure 3a)."""
    rows, hist, missing = [], {}, []
    for shape, v, sx, sy, rid in run_list(cfg):
        d = os.path.join(results_dir, "runs", rid)
        meta_p, csv_p = os.path.join(d, "meta.json"), os.path.join(d, "force.csv")
        if not (os.path.isfile(meta_p) and os.path.isfile(csv_p)):
            missing.append(rid)
            continue
        with open(meta_p) as fh:
            meta = json.load(fh)
        side = meta.get("shape") or {}
        df, rr, seed = parse_shape_name(shape)
        h = pd.read_csv(csv_p)
        trend, trend_t = window_trend(h["x"], h["F_d"], h["steps"], meta.get("window") or cfg["derived"]["window"])
        rows.append({
            "shape": shape, "D_f": df, "R_r": rr, "seed": seed, "v": v, "shift_x_dp": sx, "shift_y_dp": sy,
            "F_d": meta["F_d_mean"], "F_d_se": meta["F_d_stderr"],
            "A_p": side.get("A_p"), "wall_time_s": meta.get("wall_time_s"),
            "us_per_particle_step": meta.get("us_per_particle_step"), "particles": meta.get("particles"),
            "removed": meta.get("removed"), "trend_rel": trend, "trend_t": trend_t,
            "steady": is_steady(trend, trend_t),
        })
        hist.setdefault((shape, v), h)
    return pd.DataFrame(rows, columns=COLUMNS), hist, missing


def aggregate(runs):
    """One row per (shape, v): F_d the mean over its realisations, F_d_se their standard error
    (se_kind "realisations"); with one realisation the run's block SE (se_kind "block"), which
    understates the realisation spread several times on the small beds (docs/record/convergence.md).
    `steady` is False when any realisation is still climbing over the window."""
    out = []
    for (shape, v), g in runs.groupby(["shape", "v"], sort=False):
        mean, se, sd, many = over_realisations(g.F_d, g.F_d_se)
        out.append({"shape": shape, "D_f": g.D_f.iloc[0], "R_r": g.R_r.iloc[0], "seed": g.seed.iloc[0], "v": v, "n": len(g),
                    "F_d": mean, "F_d_se": se, "F_d_sd": sd,
                    # the runs' own block SE (rms): what one realisation would claim, beside the spread
                    "F_d_block_se": float((g.F_d_se.astype(float) ** 2).mean() ** 0.5),
                    "se_kind": "realisations" if many else "block",
                    "A_p": g.A_p.iloc[0], "wall_time_s": float(g.wall_time_s.sum()),
                    "us_per_particle_step": float(g.us_per_particle_step.mean()), "particles": g.particles.iloc[0],
                    "removed": g.removed.iloc[0], "trend_rel": float(g.trend_rel.mean()),
                    "not_steady": int((~g.steady.astype(bool)).sum()), "steady": bool(g.steady.astype(bool).all())})
    return pd.DataFrame(out, columns=["shape", "D_f", "R_r", "seed", "v", "n", "F_d", "F_d_se", "F_d_sd", "F_d_block_se", "se_kind", "A_p",
                                      "wall_time_s", "us_per_particle_step", "particles", "removed", "trend_rel",
                                      "not_steady", "steady"])
