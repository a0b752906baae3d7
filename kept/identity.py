"""Is a kept run the run this config would make? The one check every reader of kept runs uses
(kept.seed for a profile's sweep, studies.convergence and studies.paperbox for their studies),
and of a kept bed against another build (same_bed).

A kept run is its meta.json: the run's effective config, its velocity, shifts, shape, contact and
law. It is the same run when the config keys that matter are equal (analysis.config
same_run_config: every key but the threads, or only the keys a stage reads) and each named field
is the one wanted; a field that the kept run does not record is not the one wanted.
"""
from analysis.config import same_run_config

NUMBERS = (int, float)
BED_FIELDS = ("particles", "phi_interior", "max_overlap_dp", "height_dp", "cell", "fixed")


def field(meta, dotted):
    """meta's value at a dotted key ("shape.name"), None when any part is missing."""
    node = meta
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def differs(meta, cfg, stage=None, **want):
    """Why the kept run is not the run cfg would make (None when it is): 'another config', or the
    first field of `want` that differs (fields_differ)."""
    if not same_run_config(meta.get("config") or {}, cfg, stage=stage):
        return "another config"
    return fields_differ(meta, **want)


def fields_differ(record, **want):
    """The first field of `want` (keyword: a key of the record, '__' for a dot) whose value in the
    record is not the one wanted, said; None when all are. Numbers compare as floats (a kept 2 is
    the velocity 2.0)."""
    for key, value in want.items():
        dotted = key.replace("__", ".")
        got = field(record, dotted)
        if isinstance(value, NUMBERS) and not isinstance(value, bool):
            same = isinstance(got, NUMBERS) and not isinstance(got, bool) and float(got) == float(value)
        else:
            same = got == value
        if not same:
            return f"another {dotted} ({got!r}, not {value!r})"
    return None


def same_bed(kept_summary, summary):
    """Whether two bed summaries describe the same bed (the fields bed.py derives from the spheres)."""
    return all(kept_summary.get(k) == summary.get(k) for k in BED_FIELDS)
