"""Rewrite a kept sweep's figures and claims table from its kept runs, under the current rules.

    python -m kept.claims reference/quick-held_figure3 [--also reference/quick_figure3] [--include-transients]
    python -m kept.claims reference/held_figure3 --only figure3     # a sweep still running: its Figure 3 alone

A kept sweep (kept.keep) holds config.json and runs/<shape>/v<v>/x<sx>_y<sy>/; runs it seeded from
another kept sweep are kept there, not copied (keep.json: seeded_not_copied), and --also names that
folder so they are read too. analysis.figures is run over them in a scratch folder and what it writes
(summary.md, figure3/4/5 .png and .csv,
runs.csv) replaces the kept copies. Nothing is rerun: the runs are read as they are kept. With
--only figure3 (a sweep whose runs are still landing) only figure3.png/.csv and runs.csv are
rewritten: no claim is judged and no summary written until the sweep is whole.
"""
import argparse
import os
import shutil
import sys
import tempfile

from analysis import figures

OUT = [f"figure{n}.{ext}" for n in (3, 4, 5) for ext in ("png", "csv")] + ["runs.csv"]


def link_runs(folders, dst):
    """dst/runs/<run id> -> the first folder's kept run of that id (the folder itself first, then --also)."""
    for f in folders:
        top = os.path.join(f, "runs")
        for root, dirs, files in os.walk(top):
            if "meta.json" in files:
                rid = os.path.relpath(root, top)
                link = os.path.join(dst, "runs", rid)
                if not os.path.exists(link):
                    os.makedirs(os.path.dirname(link), exist_ok=True)
                    os.symlink(os.path.abspath(root), link)


def rewrite(folder, also=(), include_transients=False, only=None):
    cfg = os.path.join(folder, "config.json")
    for f in [folder] + list(also):
        if not (os.path.isfile(os.path.join(f, "config.json")) and os.path.isdir(os.path.join(f, "runs"))):
            sys.exit(f"error: {f} is not a kept sweep (needs config.json and runs/; kept.keep writes them)")
    with tempfile.TemporaryDirectory() as tmp:
        link_runs([folder] + list(also), tmp)
        args = ["--config", cfg, "--results", tmp] + (["--include-transients"] if include_transients else [])
        if figures.main(args + (["--only", only] if only else [])) != 0:
            sys.exit(f"error: analysis.figures failed on {folder}")
        if only is None:
            shutil.copyfile(os.path.join(tmp, "summary.md"), os.path.join(folder, "summary.md"))
        for f in OUT if only is None else [f"{only}.png", f"{only}.csv", "runs.csv"]:
            src = os.path.join(tmp, "figures", f)
            if os.path.isfile(src):
                shutil.copyfile(src, os.path.join(folder, f))
    print(f"[claims] {folder}: {'summary.md and figures' if only is None else only} rewritten from its kept runs")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folder")
    ap.add_argument("--also", action="append", default=[], help="a kept sweep the folder seeded runs from (may be given again)")
    ap.add_argument("--include-transients", action="store_true")
    ap.add_argument("--only", choices=["figure3"], help="only Figure 3 (and runs.csv): a sweep whose runs are still landing")
    a = ap.parse_args(argv)
    rewrite(a.folder, a.also, a.include_transients, a.only)
    return 0


if __name__ == "__main__":
    sys.exit(main())
