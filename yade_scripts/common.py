"""Shared pieces of the YADE scenes: config, materials, provenance.

Runs inside YADE (Debian's python3 + numpy 1.24); stdlib and yade only.
"""
import json
import math
import os
import sys

import yade
from yade import wrapper

from dragcore.gitinfo import git_commit

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
O = yade.Omega()


def load_config(path):
    """The effective config JSON written by `python -m analysis.config` (never the YAML)."""
    if not os.path.isfile(path):
        sys.exit(f"error: config {path!r} does not exist (make writes it: make config PROFILE=...)")
    with open(path) as fh:
        return json.load(fh)


def headless():
    """True in a batch run (yade_scripts/batch.py, or `yade -n -x script.py`: run and exit); False in the console."""
    from yade import runtime
    return bool(runtime.opts.exitAfter)


def provenance():
    """YADE version, numpy version and path, git commit of the project."""
    import numpy
    commit, dirty = git_commit()
    return {"yade": yade.config.version, "python": sys.version.split()[0], "numpy": numpy.__version__,
            "numpy_path": os.path.dirname(numpy.__file__), "git_commit": commit, "git_dirty": dirty,
            "threads": O.numThreads, "host": os.uname().nodename,
            "slurm_job_id": os.environ.get("SLURM_JOB_ID")}  # set when the run went through SLURM (srun/sbatch)


def rolling_alpha(cfg, r1, r2):
    """CohFrictMat's alphaKr giving the EPSD rolling stiffness kr = 2.25 kn mu_r^2 R*^2.

    YADE: kr = alphaKr * ks * R1 * R2 with ks = (ks/kn) kn, so
    alphaKr = 2.25 mu_r^2 (R*)^2 / (R1 R2 ks/kn), R* = R1 R2 / (R1 + R2).
    """
    m = cfg["material"]
    rstar = r1 * r2 / (r1 + r2)
    return 2.25 * m["rolling_friction"] ** 2 * rstar ** 2 / (r1 * r2 * m["ks_over_kn"])


def bed_material(cfg, young=None, friction=None):
    """CohFrictMat carrying Table 1 through its rolling parameters (see docs/contact-law.md).

    young/friction override E and mu_s (used by the bed preparation stages).
    CohFrictMat's `poisson` is the ratio ks/kn, not Poisson's ratio.
    """
    m = cfg["material"]
    r = 0.5 * cfg["bed"]["d_p"]
    return wrapper.CohFrictMat(
        young=m["young"] if young is None else young, poisson=m["ks_over_kn"], density=m["density"],
        frictionAngle=math.atan(m["friction"] if friction is None else friction),
        isCohesive=False, momentRotationLaw=True, etaRoll=m["rolling_friction"],
        alphaKr=rolling_alpha(cfg, r, r), alphaKtw=0.0, label="bed")


def bed_law():
    return wrapper.Law2_ScGeom6D_CohFrictPhys_CohesionMoment(
        always_use_moment_law=True, useIncrementalForm=True, label="law")


def law_material(cfg, young=None, friction=None, law=None):
    """The bed's material under drag.law (or `law`): CohFrictMat, or FrictMat for mindlin."""
    law = law or cfg["drag"]["law"]
    if law != "mindlin":
        return bed_material(cfg, young, friction)
    m = cfg["material"]
    return wrapper.FrictMat(young=m["young"] if young is None else young, poisson=m["poisson"],
                            density=m["density"], frictionAngle=math.atan(m["friction"] if friction is None else friction),
                            label="bed")


def law_functors(cfg, law=None):
    """(Ip2 list, Law2 list) of drag.law (or `law`; "matched" runs CohFrictMat's)."""
    law = law or cfg["drag"]["law"]
    if law != "mindlin":
        return [wrapper.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()], [bed_law()]
    m, mind = cfg["material"], cfg["derived"]["mindlin"]
    e = wrapper.MatchMaker(algo="val", val=m["restitution"])
    ip2 = wrapper.Ip2_FrictMat_FrictMat_MindlinPhys(en=e, es=wrapper.MatchMaker(algo="val", val=m["restitution"]),
                                                   krot=mind["krot"], eta=m["rolling_friction"])
    return [ip2], [wrapper.Law2_ScGeom_MindlinPhys_Mindlin(includeMoment=True, label="law")]


def critical_time(cfg, young):
    """sqrt(m_min / kn_max) of a sphere-sphere contact at Young's modulus `young`."""
    d = cfg["derived"]
    return math.sqrt(d["m_min"] / (young * d["r_max"]))
