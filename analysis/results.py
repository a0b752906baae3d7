"""Collect a profile's runs: the mean-drag table, the histories, what is missing.

Reads results/<profile>/runs/<shape>/v<v>/{meta.json, force.csv} (a run counts
only when meta.json exists: it is written last) and the shape sidecars.
"""
import json
import os

import pandas as pd

from .config import parse_shape_name, velocity_tag
from .steady import is_steady, window_trend


def expected_runs(cfg):
    return [(s, v) for s in cfg["derived"]["shapes"] for v in cfg["drag"]["velocities"]]


def load(cfg, results_dir):
    """(table, histories, missing). table: one row per finished run."""
    rows, hist, missing = [], {}, []
    for shape, v in expected_runs(cfg):
        d = os.path.join(results_dir, "runs", shape, velocity_tag(v))
        meta_p, csv_p = os.path.join(d, "meta.json"), os.path.join(d, "force.csv")
        if not (os.path.isfile(meta_p) and os.path.isfile(csv_p)):
            missing.append(f"{shape}/{velocity_tag(v)}")
            continue
        with open(meta_p) as fh:
            meta = json.load(fh)
        side = meta.get("shape") or {}
        df, rr, seed = parse_shape_name(shape)
        h = pd.read_csv(csv_p)
        trend, trend_t = window_trend(h["x"], h["F_d"], h["steps"], meta.get("window") or cfg["derived"]["window"])
        rows.append({
            "shape": shape, "D_f": df, "R_r": rr, "seed": seed, "v": v,
            "F_d": meta["F_d_mean"], "F_d_se": meta["F_d_stderr"],
            "A_p": side.get("A_p"), "wall_time_s": meta.get("wall_time_s"),
            "us_per_particle_step": meta.get("us_per_particle_step"), "particles": meta.get("particles"),
            "removed": meta.get("removed"), "trend_rel": trend, "trend_t": trend_t,
            "steady": is_steady(trend, trend_t),
        })
        hist[(shape, v)] = h
    table = pd.DataFrame(rows, columns=["shape", "D_f", "R_r", "seed", "v", "F_d", "F_d_se", "A_p", "wall_time_s",
                                        "us_per_particle_step", "particles", "removed", "trend_rel", "trend_t", "steady"])
    return table, hist, missing
