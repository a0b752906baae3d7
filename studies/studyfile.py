"""Study files (configs/studies/*.yaml), read and checked as a profile is.

A study states its keys as the profile schema does (analysis/config.py SCHEMA): {dotted key: (kind,
lo, hi, note)} in the config's kinds. `load` refuses a missing key, a key the study does not know
(a typo would otherwise be ignored and the study run without it) and a bad value, exiting with the
file, the key, the value and the allowed range in the profile's own words (config.check_value).
Keys whose value the schema cannot describe (a list of variants, a mapping of overrides, a shape's
name) are named `free`: the study checks them itself and refuses through `refuse`.
"""
import os
import sys

import yaml

from analysis.config import POS, ConfigError, check_value

# the specs the studies share, with the profile's ranges (drag.velocities, drag.shifts_x_dp)
VELOCITIES = ("floats", POS, 100.0, "intruder velocities (m/s)")
SHIFTS = ("floats", 0.0, 1000.0, "realisations: the bed shifted periodically (d_p)")
TILES = ("ints2", 1, None, "the bed tiled [nx, ny] times in x and y")


def refuse(path, why):
    sys.exit(f"error: {path}: {why}")


def _flatten(d, free, prefix=""):
    out = {}
    for k, v in d.items():
        key = prefix + str(k)
        if isinstance(v, dict) and key not in free:
            out.update(_flatten(v, free, key + "."))
        else:
            out[key] = v
    return out


def load(path, schema, required=(), free=()):
    """The study file at `path` as a dict, every key of `schema` that it holds checked; `required`
    keys must be there and, when lists, not empty; `free` keys pass unchecked to the caller."""
    if not os.path.isfile(path):
        sys.exit(f"error: study file {path!r} does not exist")
    with open(path) as fh:
        s = yaml.safe_load(fh) or {}
    if not isinstance(s, dict):
        refuse(path, "expected a mapping of keys at top level")
    flat = _flatten(s, set(free))
    unknown = sorted(set(flat) - set(schema) - set(free))
    if unknown:
        refuse(path, f"unknown key {unknown[0]!r} (this study's keys: {', '.join(sorted(set(schema) | set(free)))})")
    for key in required:
        if key not in flat or (isinstance(flat[key], list) and not flat[key]):
            refuse(path, f"missing or empty key {key!r}")
    for key, spec in schema.items():
        if key in flat:
            check(path, key, flat[key], spec)
    return s


def check(path, key, value, spec):
    """One value the caller found inside a free key (a variant's tiles, say), checked by the same rule."""
    try:
        check_value(key, value, spec)
    except ConfigError as e:
        refuse(path, str(e))


VARIANTS_SCHEMA = {"velocities": VELOCITIES, "realisations.shifts_x_dp": SHIFTS, "realisations.shifts_y_dp": SHIFTS}


def load_variants(path):
    """A study of variants (studies.convergence's format: a base and named variants, each with its
    overrides, tiles or the bed of another), every value checked."""
    s = load(path, VARIANTS_SCHEMA, required=("velocities", "realisations.shifts_x_dp", "realisations.shifts_y_dp", "variants"),
                       free=("variants", "against"))
    if not isinstance(s["variants"], list) or not all(isinstance(v, dict) for v in s["variants"]):
        refuse(path, "variants: expected a list of {name, knob, value, overrides, tiles, bed_of}")
    names = [v.get("name") for v in s["variants"]]
    if len(set(names)) != len(names) or None in names:
        refuse(path, f"every variant needs a unique name (got {names})")
    for var in s["variants"]:
        unknown = set(var) - {"name", "knob", "value", "overrides", "tiles", "bed_of"}
        if unknown:
            refuse(path, f"variant {var['name']}: unknown key {sorted(unknown)[0]!r} "
                                   "(allowed: name, knob, value, overrides, tiles, bed_of)")
        if var.get("bed_of") is not None:
            other = [v for v in s["variants"] if v.get("name") == var["bed_of"]]
            if not other or var["bed_of"] == var["name"] or other[0].get("bed_of") or var.get("tiles"):
                refuse(path, f"variant {var['name']}: bed_of = {var['bed_of']!r}: allowed: the name of another "
                                       f"variant of this study that has its own bed ({', '.join(n for n in names if n != var['name'])}), "
                                       "and no tiles beside it")
        if var.get("tiles") is not None:
            check(path, f"variant {var['name']}: tiles", var["tiles"], TILES)
    return s
