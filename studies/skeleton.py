"""The skeleton every study fills in: its command line, its inputs checked, its outputs written.

A study is a module that defines

    NAME                 its tag in the log ([NAME] ...)
    FLAGS                the shared flags it takes (below), e.g. ("profile", "jobs", "out")
    arguments(ap)        optional: its own flags
    run(a) -> Outputs    the work: read the inputs, make the runs (studies.pool.run_all), collect them

and ends with `if __name__ == "__main__": sys.exit(skeleton.main(sys.modules[__name__]))`. The
skeleton parses the command line, checks the shared flags, calls run and writes what it returns.

The shared flags mean one thing in every study:
    --profile P      a profile of configs/ (resolved and checked by profile() below)
    --study FILE     the study file (default: the module's STUDY)
    --jobs N         runs at once, N >= 1 (default: the module's JOBS, else 1)
    --out DIR        the folder the outputs go to (default: the study's own, under results/)
    --report-only    no new run: the report from the runs already finished
    --keep [DIR]     copy the finished study into DIR, a tracked kept folder (default: the study's own,
                     reference/<name>); nothing is kept when a run failed

Outputs are written into their folder tables first (CSV and JSON), then figures, then the
reports, each file atomically: a report on disk means its tables are there. A run that failed
is said after everything that could be written was, and the study exits 1 without keeping.
"""
import argparse
import dataclasses
import json
import os
import sys
from typing import Callable, Optional

from analysis.config import ConfigError, resolve
from dragcore.files import write_text_atomic

SHARED = {
    "profile": (("--profile",), dict(help="a profile of configs/ (e.g. quick, ci, paper)")),
    "study": (("--study",), dict(help="the study file (configs/studies/*.yaml)")),
    "jobs": (("--jobs",), dict(type=int, help="runs at once (>= 1)")),
    "out": (("--out",), dict(help="the folder the outputs go to")),
    "report-only": (("--report-only",), dict(action="store_true", help="no new run: report the finished runs")),
    "keep": (("--keep",), dict(metavar="DIR", nargs="?", const="",
                               help="copy the finished study into DIR, a tracked kept folder (default: the study's own in reference/)")),
}


@dataclasses.dataclass
class Outputs:
    """What a study's run returns for the skeleton to write into `out`."""
    out: str
    tables: dict = dataclasses.field(default_factory=dict)     # file name -> DataFrame (CSV, no index) or its CSV text
    json: dict = dataclasses.field(default_factory=dict)       # file name -> a JSON-able object or its JSON text
    figures: dict = dataclasses.field(default_factory=dict)    # file name -> fn(path) drawing it
    reports: dict = dataclasses.field(default_factory=dict)    # file name -> markdown text
    message: str = ""                                          # the closing line ([NAME] message)
    failed: int = 0                                            # runs that failed (their logs are beside them)
    keep: Optional[Callable[[str], None]] = None               # fn(dest): the study kept in dest
    kept: Optional[str] = None                                 # the study's own kept folder (--keep without DIR)
    echo: bool = False                                         # print the first report too
    code: int = 0                                              # the exit code when nothing failed


def parser(study):
    ap = argparse.ArgumentParser(prog=f"python -m studies.{study.__name__.split('.')[-1]}", description=study.__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    for flag in study.FLAGS:
        if flag not in SHARED:
            raise ValueError(f"{study.__name__}: unknown shared flag {flag!r} (allowed: {', '.join(SHARED)})")
        names, kw = SHARED[flag]
        kw = dict(kw)
        if flag == "study":
            kw["default"] = getattr(study, "STUDY", None)
            kw["required"] = kw["default"] is None
        elif flag == "jobs":
            kw["default"] = getattr(study, "JOBS", 1)
        elif flag == "profile":
            kw["required"] = getattr(study, "PROFILE", None) is None
            kw["default"] = getattr(study, "PROFILE", None)
        ap.add_argument(*names, **kw)
    if hasattr(study, "arguments"):
        study.arguments(ap)
    return ap


def profile(name, overrides=None):
    """The checked config of a profile, or an exit naming the profile and what is wrong."""
    try:
        return resolve(name, overrides=overrides)
    except ConfigError as e:
        sys.exit(f"config error in profile {name!r}: {e}")


def need(path, how):
    """An input the study reads: its absence exits saying how to make it."""
    if not os.path.exists(path):
        sys.exit(f"error: {path} does not exist ({how})")
    return path


def keep_folder(a, own):
    """Where --keep writes: its DIR, else the study's own kept folder `own` (None when it has none)."""
    dest = a.keep or own
    return os.path.abspath(dest) if dest else None


def write(o):
    os.makedirs(o.out, exist_ok=True)
    for name, frame in o.tables.items():
        write_text_atomic(os.path.join(o.out, name), frame if isinstance(frame, str) else frame.to_csv(index=False))
    for name, obj in o.json.items():
        write_text_atomic(os.path.join(o.out, name), obj if isinstance(obj, str) else json.dumps(obj, indent=1, default=float))
    for name, draw in o.figures.items():
        draw(os.path.join(o.out, name))
    for name, text in o.reports.items():
        write_text_atomic(os.path.join(o.out, name), text)


def main(study, argv=None):
    """Parse, check, run, write; the exit code (0, or 1 when a run failed)."""
    ap = parser(study)
    a = ap.parse_args(argv)
    if "jobs" in study.FLAGS and a.jobs < 1:
        ap.error(f"--jobs {a.jobs} (allowed: integers >= 1)")
    o = study.run(a)
    write(o)
    if o.echo and o.reports:
        print(next(iter(o.reports.values())))
    if o.message:
        print(f"[{study.NAME}] {o.message}", flush=True)
    if o.failed:
        print(f"error: {o.failed} {study.NAME} run(s) failed (logs beside their folders): nothing kept", file=sys.stderr)
        return 1
    if getattr(a, "keep", None) is not None and o.keep is not None:
        dest = keep_folder(a, o.kept)
        if not dest:
            print(f"error: --keep needs a folder here (no kept folder of its own for {study.NAME})", file=sys.stderr)
            return 1
        o.keep(dest)
    return o.code
