"""The one place that builds a solver command line, for the Python-driven studies (validate, inbed,
benchmark, convergence) and the Makefile's own runs (`python -m analysis.solver` prints the YADE
batch prefix), honouring:

  YADE         the YADE executable (default `yade`)
  RUN_PREFIX   a wrapper for every solver run, e.g. "srun --exclusive -N1 -c 16" (split like a shell)

A YADE batch run goes through yade_scripts/batch.py under YADE's own interpreter (the first line of
the YADE executable): YADE imported as a module, so that no run opens YADE's Python prompt and
XML-RPC ports. The Makefile exports both knobs, so `make inbed RUN_PREFIX="srun -c 2"` wraps the
check's runs as it wraps `make runs`.
"""
import os
import shlex
import shutil
import sys

BATCH = "yade_scripts/batch.py"   # relative: every solver command runs in the project's root


def prefix():
    return shlex.split(os.environ.get("RUN_PREFIX", ""))


def yade_python():
    """The interpreter YADE's executable names on its first line (Debian 12: /usr/bin/python3.11);
    python3 when YADE is not installed yet (the launcher then says so)."""
    exe = shutil.which(os.environ.get("YADE", "yade"))
    try:
        with open(exe, "rb") as fh:
            first = fh.readline().decode("utf-8", "replace")
    except (TypeError, OSError):
        first = ""
    return shlex.split(first[2:]) if first.startswith("#!") else ["python3"]


def yade_batch():
    """YADE's interpreter and the launcher: what precedes -jN SCRIPT ARGS."""
    return yade_python() + [BATCH]


def yade(script, args, threads):
    """[RUN_PREFIX...] YADE's python3 yade_scripts/batch.py -jN script args... (headless: run and exit)."""
    return prefix() + yade_batch() + [f"-j{int(threads)}", script] + [str(a) for a in args]


def liggghts_run(args):
    """[RUN_PREFIX...] python -m liggghts.run args... (the runner starts LIGGGHTS itself)."""
    return prefix() + [sys.executable, "-m", "liggghts.run"] + [str(a) for a in args]


if __name__ == "__main__":
    print(shlex.join(yade_batch()))
