"""Load, inherit and validate run profiles (configs/<name>.yaml).

A profile is YAML. `inherits: <name>` deep-merges it over its parent, so a
smaller profile states only what it changes. `resolve()` returns the effective
config as a plain dict with derived values under `derived`; `main()` writes it
as JSON, which is the only form the YADE processes read.

Every key is declared in SCHEMA; unknown keys, wrong types and out-of-range
values raise ConfigError naming the key, the value and the allowed range.
"""
from __future__ import annotations

import argparse
import copy
import hashlib
import json
import math
import os
import sys

import yaml

from dragcore.bands import for_velocity
from dragcore.bedfile import sphere_count
from dragcore.files import write_if_changed
from dragcore.names import run_id, shape_name, velocity_tag

CONFIG_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "configs")


class ConfigError(ValueError):
    """A profile value outside what the project accepts."""


# --- schema: key path -> (kind, lo, hi, note) ------------------------------------
# kind: "float", "int", "bool", "str:<a>|<b>", "floats", "ints", "floats2", "floats3", "ints2", "dt", "threads" (an int or "auto").
# lo/hi are inclusive bounds (None = open); "pos" means > 0.
POS = "pos"
SCHEMA = {
    "profile": ("name", None, None, "profile name"),
    "inherits": ("name", None, None, "parent profile"),
    "material.young": ("float", POS, 1e12, "Young's modulus E (Pa)"),
    "material.density": ("float", POS, 2e4, "particle density (kg/m^3)"),
    "material.friction": ("float", 0.0, 2.0, "sliding friction mu_s"),
    "material.rolling_friction": ("float", 0.0, 1.0, "rolling friction mu_r"),
    "material.restitution": ("float", 0.05, 1.0, "restitution e"),
    "material.ks_over_kn": ("float", POS, 1.0, "tangential / normal stiffness"),
    "material.rolling_stiffness": ("str:epsd", None, None, "rolling stiffness rule"),
    "material.poisson": ("float", 0.0, 0.5, "Poisson's ratio of the Hertz-Mindlin laws (not in Table 1)"),
    "gravity": ("float", 0.0, 100.0, "gravity (m/s^2)"),
    "bed.d_p": ("float", POS, 1.0, "mean particle diameter (m)"),
    "bed.psd_halfwidth": ("float", 0.0, 0.5, "relative half-width of the uniform size spread"),
    "bed.size_dp": ("floats3", POS, 1000.0, "bed Lx, Ly, Lz in d_p"),
    "bed.phi": ("float", 0.52, 0.64, "solid fraction: random sphere packings reach about 0.52 (loose, frictional) to 0.64 (random close)"),
    "bed.phi_tolerance": ("float", POS, 0.05, "accepted |phi - target|"),
    "bed.pressure": ("float", POS, 1e6, "compression stress (Pa)"),
    "bed.pressure_tolerance": ("float", POS, 0.5, "relative stress tolerance"),
    "bed.fixed_layer_dp": ("float", 0.5, 10.0, "fixed layer thickness in d_p"),
    "bed.margin_dp": ("float", 0.0, 100.0, "free bed beyond the intruder on each side, in d_p"),
    "bed.seed": ("int", 0, None, "seed of the pour"),
    "bed.prep_friction": ("float", 0.0, 2.0, "friction during compaction"),
    "bed.prep_young": ("float", POS, 1e12, "Young's modulus during compaction (Pa)"),
    "bed.unbalanced_max": ("float", POS, 1.0, "unbalanced-force threshold"),
    "bed.kinetic_max": ("float", POS, 1.0, "kinetic energy / (N m g d_p) threshold"),
    "bed.prep_dt_fraction": ("float", POS, 0.3, "preparation dt / sqrt(m_min/kn)"),
    "bed.prep_damping": ("float", 0.0, 0.99, "Cundall damping during preparation"),
    "bed.overlap_max": ("float", POS, 0.1, "largest accepted sphere overlap / d_p"),
    "bed.max_prep_steps": ("int", 1, None, "step limit of the preparation"),
    "intruder.diameter_dp": ("float", POS, 100.0, "equal-volume intruder diameter D in d_p"),
    "intruder.mesh_dp": ("float", 0.01, 1.0, "mesh edge length in d_p"),
    "intruder.harmonic_degree": ("int", 2, 60, "maximum harmonic degree N"),
    "intruder.grid.sphere": ("bool", None, None, "include the sphere"),
    "intruder.grid.df": ("floats", 2.0, 3.0, "fractal dimensions D_f (open interval)"),
    "intruder.grid.rr": ("floats", 0.0, 1.0, "relative roughness R_r"),
    "intruder.grid.seeds": ("ints", 0, None, "shape seeds"),
    "drag.velocities": ("floats", POS, 100.0, "intruder velocities (m/s)"),
    "drag.dt": ("dt", POS, 1e-3, "time step (s) or 'auto'"),
    "drag.dt_fraction": ("float", POS, 0.3, "dt / sqrt(m_min/kn_max) when dt is auto"),
    "drag.law": ("str:cohfrict|mindlin", None, None, "contact law of bed and intruder (docs/contact-law.md)"),
    "drag.intruder_contact": ("str:single|facets", None, None, "intruder contact"),
    "drag.travel_D": ("float", POS, 100.0, "travel in D"),
    "drag.tiles": ("ints2", 1, 10, "the drag's bed: the built periodic bed repeated nx x ny in x and y"),
    "drag.window_D": ("floats2", 0.0, 100.0, "steady window [start, end] in D"),
    "drag.record_interval_D": ("float", POS, 1.0, "force.csv interval in D"),
    "drag.threads": ("threads", 1, 1024,
                     "YADE threads per run, or 'auto': the cores the run was given (SLURM_CPUS_PER_TASK, else the machine's)"),
    "drag.settle_steps": ("int", 0, None, "steps with the intruder at rest before it is driven"),
    "drag.ramp_D": ("float", 0.0, 100.0, "travel (in D) over which the intruder accelerates from rest; 0 = impulsive"),
    "drag.settle_damping": ("float", 0.0, 0.99, "Cundall damping of the settle phase only"),
    "drag.skin_dp": ("float", POS, 2.0, "neighbour-list skin of the intruder contact, in d_p"),
    "drag.boundary": ("str:fixed|lid|pistons|layer|free", None, None,
                      "top boundary during the runs: fixed layer (Section 2.1), a lid at bed.pressure, each top-layer sphere a "
                      "piston at its share of it, each a free sphere at its share (a granular layer), or none (a free surface "
                      "under gravity)"),
    "drag.lid_mass": ("float", POS, 100.0, "with boundary lid, pistons or layer: the top layer's inertia in units of the free bed's mass"),
    "drag.verlet_dist_dp": ("float", POS, 1.0, "collider Verlet distance (InsertionSortCollider.verletDist), in d_p"),
    "drag.start_x_dp": ("float", 0.0, None, "start position of the intruder centroid along x, in d_p"),
    "drag.start_dz_dp": ("float", None, None,
                         "start height of the intruder centroid above the bed's mid-height, in d_p (negative: below it)"),
    "drag.vtk_at_D": ("floats", 0.0, 100.0, "VTK snapshots, displacement in D"),
    "drag.checkpoint_s": ("float", 0.0, None, "wall seconds between checkpoints of a driven run (0: none); a killed run resumes"),
    "drag.shifts_x_dp": ("floats", 0.0, 1000.0, "realisations: the bed shifted periodically along x (d_p); runs = x shifts times y shifts"),
    "drag.shifts_y_dp": ("floats", 0.0, 1000.0, "realisations: the bed shifted periodically along y (d_p)"),
    "validation.velocities": ("floats", POS, 100.0, "cross-solver check velocities (m/s)"),
    "validation.shifts_dp": ("floats", 0.0, 1000.0, "bed shifts along x (d_p): one realisation each"),
    "validation.law_young": ("float", POS, 1e12, "E of the paper's-law LIGGGHTS runs (Pa)"),
    "validation.law_dt": ("float", POS, 1e-3, "dt of the paper's-law LIGGGHTS runs (s)"),
    "validation.characteristic_velocity": ("float", POS, 100.0, "LIGGGHTS hooke characteristicVelocity (m/s)"),
    "validation.rolling_damping": ("float", 0.0, 1.0, "LIGGGHTS epsd coefficientRollingViscousDamping"),
    "validation.threads": ("int", 1, 1024, "YADE threads per validation run"),
    "inbed.velocities": ("floats", POS, 100.0, "in-bed contact check velocities (m/s)"),
    "inbed.shifts_x_dp": ("floats", 0.0, 1000.0, "bed shifts along x (d_p); realisations = x shifts times y shifts"),
    "inbed.shifts_y_dp": ("floats", 0.0, 1000.0, "bed shifts along y (d_p)"),
    "inbed.twin_dx_dp": ("float", POS, 0.1, "start offset of the twin sphere-body run (d_p)"),
    "inbed.study_velocities": ("floats", POS, 100.0, "velocities of the raw-facet control and the mesh study (m/s)"),
    "inbed.mesh_dp": ("floats", 0.01, 1.0, "extra intruder meshes of the study, edge in d_p"),
    "inbed.study_realisations": ("int", 1, 10000, "realisations of the control and the mesh study (the first ones)"),
    "inbed.threads": ("int", 1, 1024, "YADE threads per contact-check run"),
}
# Stability: dt must not exceed this fraction of sqrt(m_min / kn_max).
DT_STABLE_FRACTION = 0.3


def _flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = prefix + str(k)
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _range_text(lo, hi, kind):
    lo_t = "> 0" if lo == POS else (f">= {lo}" if lo is not None else "")
    hi_t = f"<= {hi}" if hi is not None else ""
    return " and ".join(t for t in (lo_t, hi_t) if t) or "any"


def _check_number(key, v, lo, hi, note, integer=False):
    ok_type = isinstance(v, int) if integer else isinstance(v, (int, float))
    if isinstance(v, bool) or not ok_type or (not integer and not math.isfinite(v)):
        raise ConfigError(f"{key} = {v!r}: expected {'an integer' if integer else 'a finite number'} ({note})")
    bad = (lo == POS and v <= 0) or (lo not in (None, POS) and v < lo) or (hi is not None and v > hi)
    if bad:
        raise ConfigError(f"{key} = {v!r} is out of range: allowed {_range_text(lo, hi, '')} ({note})")


def _check(key, v, spec):
    kind, lo, hi, note = spec
    if kind == "name":
        if not isinstance(v, str) or not v.replace("_", "").replace("-", "").isalnum():
            raise ConfigError(f"{key} = {v!r}: expected a profile name of letters, digits, '-' or '_'")
    elif kind == "float":
        _check_number(key, v, lo, hi, note)
    elif kind == "int":
        _check_number(key, v, lo, hi, note, integer=True)
    elif kind == "bool":
        if not isinstance(v, bool):
            raise ConfigError(f"{key} = {v!r}: expected true or false ({note})")
    elif kind.startswith("str:"):
        allowed = kind[4:].split("|")
        if v not in allowed:
            raise ConfigError(f"{key} = {v!r}: allowed values are {', '.join(allowed)} ({note})")
    elif kind in ("floats", "ints", "floats2", "floats3", "ints2"):
        n = {"floats2": 2, "floats3": 3, "ints2": 2}.get(kind)
        if not isinstance(v, list) or (n and len(v) != n) or (kind in ("ints",) and not v):
            raise ConfigError(f"{key} = {v!r}: expected a list{f' of {n}' if n else ''} ({note})")
        for i, x in enumerate(v):
            _check_number(f"{key}[{i}]", x, lo, hi, note, integer=kind in ("ints", "ints2"))
    elif kind in ("dt", "threads"):
        if v != "auto":
            _check_number(key, v, lo, hi, note, integer=kind == "threads")
    else:  # pragma: no cover - schema typo
        raise AssertionError(kind)


check_value = _check   # the one value check, shared with the study files (studies/studyfile.py)


def load_raw(name, config_dir=None, _seen=()):
    """Read profile `name` with its inheritance chain merged (no validation)."""
    config_dir = config_dir or CONFIG_DIR
    path = os.path.join(config_dir, f"{name}.yaml")
    if not os.path.isfile(path):
        have = sorted(f[:-5] for f in os.listdir(config_dir) if f.endswith(".yaml"))
        raise ConfigError(f"profile {name!r} not found in {config_dir} (have: {', '.join(have)})")
    if name in _seen:
        raise ConfigError(f"inherits: cycle through profile {name!r}")
    with open(path) as fh:
        data = yaml.safe_load(fh) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at top level")
    parent = data.get("inherits")
    if parent is not None:
        data = _merge(load_raw(parent, config_dir, _seen + (name,)), data)
    return data


# The knobs a profile may set per velocity band (by_velocity): the drag stage's stiffness, time
# step and travel, chosen by measurement (docs/pressure-held.md); the bed is the profile's.
BAND_KEYS = ("material.young", "drag.dt_fraction", "drag.travel_D", "drag.window_D")


def check_bands(bands):
    """by_velocity: [{from_v: v > 0, overrides: {key: value}}], from_v strictly ascending, keys of BAND_KEYS."""
    if not isinstance(bands, list):
        raise ConfigError(f"by_velocity = {bands!r}: expected a list of {{from_v, overrides}}")
    last = 0.0
    for i, b in enumerate(bands):
        if not isinstance(b, dict) or set(b) != {"from_v", "overrides"}:
            raise ConfigError(f"by_velocity[{i}] = {b!r}: expected exactly the keys from_v and overrides")
        _check_number(f"by_velocity[{i}].from_v", b["from_v"], POS, 100.0, "the band's lowest velocity (m/s)")
        if b["from_v"] <= last:
            raise ConfigError(f"by_velocity[{i}].from_v = {b['from_v']!r}: the bands' from_v must rise strictly (previous {last:g})")
        last = b["from_v"]
        if not isinstance(b["overrides"], dict) or not b["overrides"]:
            raise ConfigError(f"by_velocity[{i}].overrides = {b['overrides']!r}: "
                              f"expected a mapping of one or more of {', '.join(BAND_KEYS)}")
        for key in b["overrides"]:
            if key not in BAND_KEYS:
                raise ConfigError(f"by_velocity[{i}].overrides: {key!r} is not a per-velocity knob (allowed: {', '.join(BAND_KEYS)})")


def validate(cfg):
    """Check types, ranges and cross-key rules; raise ConfigError on the first problem."""
    cfg = dict(cfg)
    bands = cfg.pop("by_velocity", None)
    if bands is not None:
        check_bands(bands)
    out = _validate(cfg)
    if bands is not None:
        out["by_velocity"] = bands
    return out


def _validate(cfg):
    flat = _flatten(cfg)
    for key, v in flat.items():
        if key not in SCHEMA:
            raise ConfigError(f"unknown key {key!r} (known keys: see SCHEMA in analysis/config.py)")
        _check(key, v, SCHEMA[key])
    required = [k for k in SCHEMA if k != "inherits"]
    for key in required:
        if key not in flat:
            raise ConfigError(f"missing key {key!r} ({SCHEMA[key][3]})")
    for i, df in enumerate(flat["intruder.grid.df"]):
        if not 2.0 < df < 3.0:
            raise ConfigError(f"intruder.grid.df[{i}] = {df!r}: D_f must lie in the open interval (2, 3)")
    w0, w1 = flat["drag.window_D"]
    travel = flat["drag.travel_D"]
    if not 0 <= w0 < w1 <= travel:
        raise ConfigError(f"drag.window_D = {[w0, w1]!r}: need 0 <= start < end <= drag.travel_D = {travel}")
    rows = travel / flat["drag.record_interval_D"]
    if abs(rows - round(rows)) > 1e-6 * max(rows, 1):   # the run ends on a row: else it stops short and writes nothing
        raise ConfigError(f"drag.travel_D = {travel!r} is not a whole number of drag.record_interval_D = "
                          f"{flat['drag.record_interval_D']!r} ({rows:.4g} rows; allowed: travel_D = k * record_interval_D)")
    if flat["drag.ramp_D"] > w0:
        raise ConfigError(f"drag.ramp_D = {flat['drag.ramp_D']!r}: the start-up ramp must end before the steady window "
                          f"(allowed: 0 <= drag.ramp_D <= drag.window_D[0] = {w0})")
    if flat["drag.law"] == "mindlin" and flat["bed.prep_young"] < flat["material.young"]:
        raise ConfigError(f"bed.prep_young = {flat['bed.prep_young']!r} < material.young = {flat['material.young']!r}: "
                          "the bed's stiffening stage works for drag.law cohfrict only "
                          "(allowed for mindlin: bed.prep_young = material.young)")
    for i, x in enumerate(flat["drag.vtk_at_D"]):
        if x > travel:
            raise ConfigError(f"drag.vtk_at_D[{i}] = {x!r} is beyond the travel: allowed 0 <= x <= drag.travel_D = {travel}")
    for axis, key, L in (("x", "drag.shifts_x_dp", flat["bed.size_dp"][0]), ("y", "drag.shifts_y_dp", flat["bed.size_dp"][1])):
        sh = flat[key]
        if not sh:
            raise ConfigError(f"{key} = []: at least one realisation is needed (allowed: a list of shifts, e.g. [0.0])")
        if len(set(sh)) != len(sh):
            raise ConfigError(f"{key} = {sh!r}: a shift is listed twice (two runs of the same realisation)")
        for i, x in enumerate(sh):
            if x >= L:
                raise ConfigError(f"{key}[{i}] = {x!r} d_p: a shift of a whole period is the same bed "
                                  f"(allowed: 0 <= shift < bed.size_dp {axis} = {L:g})")
    D = flat["intruder.diameter_dp"]
    margin = flat["bed.margin_dp"]
    fixed = flat["bed.fixed_layer_dp"]
    need = D + 2 * margin
    for axis, L in zip("xyz", flat["bed.size_dp"]):
        free = L - (2 * fixed if axis == "z" else 0.0)
        if free < need:
            raise ConfigError(
                f"bed.size_dp {axis} = {L!r} d_p leaves {free:g} d_p of free bed; the intruder needs "
                f"at least D + 2*margin = {need:g} d_p (allowed: {axis} >= {need + (2 * fixed if axis == 'z' else 0):g})")
    dz = flat["drag.start_dz_dp"]
    room = 0.5 * (flat["bed.size_dp"][2] - 2 * fixed - D) - margin
    if abs(dz) > room:
        raise ConfigError(f"drag.start_dz_dp = {dz!r} d_p puts the intruder closer than bed.margin_dp = {margin:g} d_p "
                          f"to a fixed layer (allowed: -{room:g} <= start_dz_dp <= {room:g} for this bed)")
    return cfg


def derived(cfg):
    """Values computed from the primaries (SI), stored under cfg['derived']."""
    m, b, i, d = cfg["material"], cfg["bed"], cfg["intruder"], cfg["drag"]
    d_p = b["d_p"]
    r_min = 0.5 * d_p * (1 - b["psd_halfwidth"])
    r_max = 0.5 * d_p * (1 + b["psd_halfwidth"])
    D = i["diameter_dp"] * d_p
    m_min = m["density"] * 4.0 / 3.0 * math.pi * r_min ** 3
    # Largest linear stiffness in the scene: a sphere against the intruder,
    # kn = 2 E r R / (r + R) (CohFrictMat's rule with the intruder's radius R = D/2).
    kn_max = 2 * m["young"] * r_max * (D / 2) / (r_max + D / 2)
    t_c = math.sqrt(m_min / kn_max)
    dt = d["dt_fraction"] * t_c if d["dt"] == "auto" else float(d["dt"])
    if dt > DT_STABLE_FRACTION * t_c:
        raise ConfigError(
            f"drag.dt = {dt:.3g} s is above the stability limit {DT_STABLE_FRACTION} * sqrt(m_min/kn_max) = "
            f"{DT_STABLE_FRACTION * t_c:.3g} s for material.young = {m['young']:g} Pa (allowed: dt <= {DT_STABLE_FRACTION * t_c:.3g})")
    Lx, Ly, Lz = (s * d_p for s in b["size_dp"])
    r = 0.5 * d_p
    # The "matched" law of the cross-check (docs/validation.md): the production stiffnesses at the
    # mean radius, held constant, because LIGGGHTS hooke/stiffness takes one kn per type pair.
    matched = {"kn": m["young"] * r, "kn_wall": 2 * m["young"] * r * (D / 2) / (r + D / 2)}
    matched.update(kt=m["ks_over_kn"] * matched["kn"], kt_wall=m["ks_over_kn"] * matched["kn_wall"])
    # Hertz-Mindlin (drag.law mindlin): YADE's Mindlin has one rolling stiffness krot for all
    # contacts; it is the EPSD rule 2.25 kn mu_r^2 R*^2 at the secant Hertz stiffness of two
    # mean spheres carrying the bed's mean contact force scale p d_p^2 (docs/contact-law.md)
    e_star = m["young"] / (2 * (1 - m["poisson"] ** 2))
    kno = 4.0 / 3.0 * e_star * math.sqrt(r / 2)
    f_ref = b["pressure"] * d_p ** 2
    kn_sec = kno ** (2.0 / 3.0) * f_ref ** (1.0 / 3.0)
    mindlin = {"kno_pair": kno, "f_ref": f_ref, "kn_secant_ref": kn_sec,
               "krot": 2.25 * kn_sec * m["rolling_friction"] ** 2 * (r / 2) ** 2,
               "beta": thornton_beta(m["restitution"])}
    return {
        "matched": matched, "mindlin": mindlin,
        "D": D, "R_eq": D / 2, "mesh_edge": i["mesh_dp"] * d_p, "r_min": r_min, "r_max": r_max,
        "m_min": m_min, "kn_max": kn_max, "t_c": t_c, "dt": dt, "cell": [Lx, Ly, Lz],
        "travel": d["travel_D"] * D, "window": [w * D for w in d["window_D"]],
        "record_interval": d["record_interval_D"] * D,
        "n_particles_estimate": sphere_count(b["phi"], Lx * Ly * Lz, d_p, b["psd_halfwidth"]),
        "shapes": shape_names(cfg),
    }


def thornton_beta(e):
    """Damping ratio of YADE 2023.02a's Mindlin law for restitution e (Thornton et al. 2013,
    Eq. B6-B7, the fit YADE's Ip2_FrictMat_FrictMat_MindlinPhys uses: 0.031307 for e = 0.9)."""
    if e >= 1.0:
        return 0.0
    h = [-6.918798, -16.41105, 146.8049, -796.4559, 2928.711, -7206.864, 11494.29, -11342.18, 6276.757, -1489.915]
    acc = h[-1]
    for c in reversed(h[:-1]):
        acc = c + e * acc
    return math.sqrt(1.0 / (1.0 - (1.0 + e) ** 2 * math.exp(e * acc)) - 1.0)


def shape_names(cfg):
    """Names of the profile's study grid, e.g. 'sphere', 'df2.6_rr0.2_s1'."""
    g = cfg["intruder"]["grid"]
    names = ["sphere"] if g["sphere"] else []
    for df in g["df"]:
        for rr in g["rr"]:
            if rr == 0:
                continue
            for s in g["seeds"]:
                names.append(shape_name(df, rr, s))
    return names


def run_list(cfg, order="slowest"):
    """Every run of the profile, realisation-major (a sweep stopped early has every point once) and,
    within a realisation, the slowest velocity first for every shape: a run's cost goes as 1/v, so
    `make -j N` starts the longest runs first and ends on short ones (longest-first scheduling)
    instead of on one long run with the other cores idle. [(shape, v, sx, sy, run id)], the run id
    being its folder under runs/ (shape/v<v>/x<sx>_y<sy>). order="cheapest": the velocities whose
    runs take the fewest steps (travel / (v dt), each in its band) first instead, for a sweep longer
    than a session (stopped early, it has the cheap points of every shape, a partial figure already)."""
    if order not in ("slowest", "cheapest"):
        raise ValueError(f"run order {order!r}: allowed slowest, cheapest")
    d = cfg["drag"]

    def steps(v):
        b = for_velocity(cfg, v)["derived"]
        return b["travel"] / (v * b["dt"])
    vs = sorted(d["velocities"]) if order == "slowest" else sorted(d["velocities"], key=lambda v: (round(steps(v)), -v))
    return [(s, v, sx, sy, run_id(s, v, sx, sy))
            for sx in d["shifts_x_dp"] for sy in d["shifts_y_dp"]
            for v in vs for s in cfg["derived"]["shapes"]]


# Keys added after runs were kept in reference/, each with the value that reproduces what the code
# did before it existed: a kept run whose config lacks the key is the same run as one at that value.
ADDED_KEYS = {"drag.ramp_D": 0.0, "drag.lid_mass": 1.0, "drag.start_dz_dp": 0.0, "drag.tiles": [1, 1]}


def same_run_config(kept, cfg, stage=None):
    """True when a kept run's config is this config, allowing for ADDED_KEYS missing from the kept one;
    with `stage` ("runs"), only the keys that stage reads are compared (a run of another profile
    with the same run keys is the same run)."""
    kept = copy.deepcopy(kept)
    for key, neutral in ADDED_KEYS.items():
        *path, last = key.split(".")
        node = kept
        for part in path:
            node = node.setdefault(part, {})
        node.setdefault(last, neutral)
    if stage is None:          # the whole config, but the threads: a run's cost, not its physics
        cfg = copy.deepcopy(cfg)
        for c in (kept, cfg):
            c.get("drag", {}).pop("threads", None)
        return kept == cfg
    try:
        return _pick(kept, STAGE_KEYS[stage]) == _pick(cfg, STAGE_KEYS[stage])
    except KeyError:        # a kept config without one of the stage's keys is not this run
        return False


def auto_threads():
    """The cores a run was given: SLURM's per-task count inside an allocation, else this machine's."""
    n = os.environ.get("SLURM_CPUS_PER_TASK", "")
    return int(n) if n.isdigit() and int(n) >= 1 else (os.cpu_count() or 1)


def resolve(name, config_dir=None, overrides=None, _bands=True):
    """Effective config of profile `name`; `overrides` ({"drag.law": "mindlin", ...}, dotted keys)
    are applied over the profile before validation, so a variant is checked like a profile. A
    profile's velocity bands (by_velocity) are resolved too, each into a complete config in
    derived.bands (its overrides over the profile, then `overrides` over both: a caller's override
    wins); dragcore.bands.for_velocity picks a run's."""
    raw = load_raw(name, config_dir)
    for key, v in (overrides or {}).items():
        if key not in SCHEMA:
            raise ConfigError(f"override {key!r} is not a config key (known: see analysis/config.py SCHEMA)")
        node = raw
        *path, last = key.split(".")
        for part in path:
            node = node.setdefault(part, {})
        node[last] = v
    if not _bands:
        raw.pop("by_velocity", None)
    cfg = validate(raw)
    cfg.pop("inherits", None)
    if cfg["drag"]["threads"] == "auto":      # resolved where the config is made: the cores of this allocation
        cfg["drag"]["threads"] = auto_threads()
    cfg["derived"] = derived(cfg)
    if cfg.get("by_velocity"):
        bands = []
        for i, b in enumerate(cfg["by_velocity"]):
            try:
                c = resolve(name, config_dir, {**b["overrides"], **(overrides or {})}, _bands=False)
            except ConfigError as e:
                raise ConfigError(f"by_velocity[{i}] (from {b['from_v']:g} m/s): {e}") from None
            bands.append({"from_v": b["from_v"], "config": c})
        cfg["derived"]["bands"] = bands
    return cfg


# What each pipeline stage reads: a stage's stamp file changes only when these keys do, so a
# change elsewhere in the profile (a velocity, a plot window) does not rebuild the bed or the shapes.
STAGE_KEYS = {
    "shapes": ["bed.d_p", "intruder.diameter_dp", "intruder.mesh_dp", "intruder.harmonic_degree"],
    "bed": ["material", "gravity", "bed", "intruder.diameter_dp", "drag.law"],  # bed.py reads no drag dt
    "runs": ["material", "gravity", "bed", "intruder.diameter_dp", "intruder.mesh_dp", "intruder.harmonic_degree",
             "drag.dt", "drag.dt_fraction", "drag.law", "drag.intruder_contact", "drag.travel_D", "drag.window_D",
             "drag.record_interval_D", "drag.settle_steps", "drag.ramp_D", "drag.settle_damping", "drag.skin_dp", "drag.verlet_dist_dp",
             "drag.boundary",
             "drag.lid_mass", "drag.start_x_dp", "drag.start_dz_dp", "drag.vtk_at_D", "drag.tiles"],
}


def _pick(cfg, keys):
    out = {}
    for k in keys:
        v = cfg
        for part in k.split("."):
            v = v[part]
        out[k] = v
    return out


def stage_stamp(cfg, stage):
    """What a stage reads, as its stamp file holds it: its keys, and for the runs each velocity
    band's (a band's change reruns the runs; the bed and the shapes are the profile's)."""
    out = _pick(cfg, STAGE_KEYS[stage])
    if stage == "runs" and cfg["derived"].get("bands"):
        out["by_velocity"] = [{"from_v": b["from_v"], **_pick(b["config"], STAGE_KEYS[stage])} for b in cfg["derived"]["bands"]]
    return out


def bed_key(cfg):
    """The bed's identity: a hash of the config keys bed.py reads (studies share beds by it)."""
    text = json.dumps(_pick(cfg, STAGE_KEYS["bed"]), sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:10]


def results_root():
    """Where results go: $INTRUDER_RESULTS (the Makefile exports its RESULTS there, so a study run
    by make writes where make does), else the checkout's results/."""
    return os.environ.get("INTRUDER_RESULTS") or os.path.join(os.path.dirname(CONFIG_DIR), "results")


def bed_dir(profile, cfg, beds_root):
    """Where the bed of `cfg` (the profile with a study's overrides) lives: the profile's own bed
    (`make bed`) when its bed keys are the profile's, else beds_root/<bed_key>/, a cache the
    studies share (a bed is built once for every study that needs it)."""
    if bed_key(cfg) == bed_key(resolve(profile)):
        return os.path.join(results_root(), profile, "bed")
    return os.path.join(beds_root, bed_key(cfg))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", required=True)
    ap.add_argument("--out", help="write the effective config as JSON here")
    ap.add_argument("--config-dir", default=None, help="profile folder (default: configs/)")
    ap.add_argument("--print", dest="what", choices=["shapes", "velocities", "runs", "json"], default=None)
    ap.add_argument("--order", choices=["slowest", "cheapest"], default="slowest",
                    help="--print runs: the slowest first (make -j balance) or the cheapest")
    a = ap.parse_args(argv)
    try:
        cfg = resolve(a.profile, a.config_dir)
    except ConfigError as e:
        print(f"config error in profile {a.profile!r}: {e}", file=sys.stderr)
        return 2
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        write_if_changed(a.out, json.dumps(cfg, indent=1, sort_keys=True))
        base = a.out[:-5] if a.out.endswith(".json") else a.out
        for stage in STAGE_KEYS:
            write_if_changed(f"{base}.{stage}.json", json.dumps(stage_stamp(cfg, stage), indent=1, sort_keys=True))
        # one runs stamp per velocity: a run depends on its own band's keys, so a band changed or
        # added reruns only the runs it covers
        for v in cfg["drag"]["velocities"]:
            write_if_changed(f"{base}.runs.{velocity_tag(v)}.json",
                             json.dumps(_pick(for_velocity(cfg, v), STAGE_KEYS["runs"]), indent=1, sort_keys=True))
    if a.what == "shapes":
        print(" ".join(cfg["derived"]["shapes"]))
    elif a.what == "velocities":
        print(" ".join(velocity_tag(v) for v in cfg["drag"]["velocities"]))
    elif a.what == "runs":
        print(" ".join(r[4] for r in run_list(cfg, a.order)))
    elif a.what == "json":
        json.dump(cfg, sys.stdout, indent=1, sort_keys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
