"""Run a YADE scene headless, without YADE's network servers.

    <YADE's python3> yade_scripts/batch.py -jN SCRIPT.py [ARGS...]

`yade -n -x script.py` opens, before it runs the script, a Python prompt on TCP port 9000+ (its
cookie printed in the log) and an XML-RPC info server on port 21000+ of every interface: a shell
and an open port from every batch run. YADE's start-up script skips both, and its interactive
session, when it is imported as a module (its `__name__ != "__main__"` guards, YADE's documented
"yade as a python module" use). This launcher imports it so, with the options a batch run gets
from `yade -jN -n -x` (threads, no GUI, exit after the script), then runs SCRIPT as __main__ with
sys.argv = [SCRIPT, ARGS...], as YADE does. Exit status: the script's (an uncaught exception: 1).

The YADE executable is $YADE (default `yade`, found on PATH); run this file with the interpreter of
its first line (analysis/solver.py and the Makefile do). The console scene (`yade script.py`)
keeps YADE's own start-up.
"""
import builtins
import importlib.machinery
import importlib.util
import os
import runpy
import shutil
import sys


def usage(msg):
    sys.exit(f"error: {msg}\nusage: python3 yade_scripts/batch.py -jN SCRIPT.py [ARGS...] (N: threads, an integer >= 1)")


def main():
    argv = sys.argv[1:]
    if len(argv) < 2 or not argv[0].startswith("-j"):
        usage(f"arguments {argv!r}")
    try:
        threads = int(argv[0][2:])
    except ValueError:
        threads = 0
    if threads < 1:
        usage(f"threads {argv[0]!r}")
    script, args = argv[1], argv[2:]
    if not os.path.isfile(script):
        usage(f"script {script!r} does not exist")
    exe = shutil.which(os.environ.get("YADE", "yade"))
    if exe is None:
        sys.exit(f"error: YADE executable {os.environ.get('YADE', 'yade')!r} not found (make setup installs yade)")
    # what YADE's start-up parses: threads, no GUI, exit after the script (runtime.opts.exitAfter)
    sys.argv = [exe, f"-j{threads}", "-n", "-x"]
    loader = importlib.machinery.SourceFileLoader("yadeimport", exe)
    spec = importlib.util.spec_from_loader("yadeimport", loader)
    loader.exec_module(importlib.util.module_from_spec(spec))
    sys.argv = [script] + args
    # the builtins module itself, as in a real __main__: YADE names labelled engines by running
    # `__builtins__.<label> = ...` in __main__'s namespace (exec would put the builtins' dict there)
    runpy.run_path(script, init_globals={"__builtins__": builtins}, run_name="__main__")


if __name__ == "__main__":
    main()
