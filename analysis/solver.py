"""The one place that builds a solver command line for the Python-driven studies (validate, inbed,
benchmark, convergence), honouring the same knobs as the Makefile's own runs:

  YADE         the YADE executable (default `yade`)
  RUN_PREFIX   a wrapper for every solver run, e.g. "srun --exclusive -N1 -c 16" (split like a shell)

The Makefile exports both, so `make inbed RUN_PREFIX="srun -c 2"` wraps the check's runs as it
wraps `make runs`.
"""
import os
import shlex
import sys


def prefix():
    return shlex.split(os.environ.get("RUN_PREFIX", ""))


def yade(script, args, threads):
    """[RUN_PREFIX...] YADE -jN -n -x script args... (headless: run and exit)."""
    return prefix() + [os.environ.get("YADE", "yade"), f"-j{int(threads)}", "-n", "-x", script] + [str(a) for a in args]


def liggghts_run(args):
    """[RUN_PREFIX...] python -m liggghts.run args... (the runner starts LIGGGHTS itself)."""
    return prefix() + [sys.executable, "-m", "liggghts.run"] + [str(a) for a in args]
