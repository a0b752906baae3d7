"""The paper's claims in two (or more) scenes side by side, from each sweep's summary.md.

    python -m studies.scenes --scene "held at 1 kPa=results/quick-held" \
                              --scene "fixed layers=reference/quick-r2_figure3" --out scenes.md

Each folder holds a summary.md written by analysis.figures (its claims table: claim, the
numbers, agrees?). The claims are matched by their text; a claim one scene lacks is shown blank.
Written: a markdown table with a column of numbers and a verdict per scene, and the claims
that hold in every scene, in none, or in some only.
"""
import re
import sys

from analysis.claims import read_claims
from studies import skeleton


def holds(verdict):
    """True for a yes, False for a no, None otherwise ("not judged yet: ..." is no no)."""
    v = verdict.replace("*", "").strip().lower()
    return True if re.match(r"yes\b", v) else False if re.match(r"no\b", v) else None


def table(scenes):
    """scenes: [(label, [(claim, numbers, verdict)])] -> markdown lines."""
    order = []
    for _, rows in scenes:
        for c, _, _ in rows:
            if c not in order:
                order.append(c)
    L = ["| claim (paper) | " + " | ".join(f"{label}: numbers | {label}: agrees?" for label, _ in scenes) + " |",
         "|---|" + "---|---|" * len(scenes)]
    every, none, some, partial = [], [], [], []
    for c in order:
        cells, verdicts = [], []
        for _, rows in scenes:
            hit = [r for r in rows if r[0] == c]
            cells += [hit[0][1], hit[0][2]] if hit else ["", ""]
            verdicts.append(holds(hit[0][2]) if hit else None)
        L.append(f"| {c} | " + " | ".join(cells) + " |")
        known = [v for v in verdicts if v is not None]
        if len(known) == len(scenes):
            (every if all(known) else none if not any(known) else some).append(c)
        elif known:
            partial.append(f"{c} (holds in {sum(known)} of the {len(known)} that judge it)")
    labels = [label for label, _ in scenes]
    L += ["", f"Holds in every scene ({', '.join(labels)}): " + ("; ".join(every) or "none") + ".",
          "Holds in none: " + ("; ".join(none) or "none") + ".",
          "Holds in some only: " + ("; ".join(some) or "none") + ".",
          "Not judged in every scene: " + ("; ".join(partial) or "none") + "."]
    return L


NAME, FLAGS = "scenes", ("out",)


def arguments(ap):
    ap.add_argument("--scene", action="append", required=True, help="LABEL=FOLDER (a folder with summary.md)")


def run(a):
    if a.out is None:
        sys.exit("error: --out DIR is required (the folder of scenes.md)")
    named = []
    for s in a.scene:
        if "=" not in s:
            sys.exit(f"error: --scene {s!r}: expected LABEL=FOLDER")
        named.append(tuple(s.split("=", 1)))
    scenes = [(label, read_claims(folder)) for label, folder in named]
    lines = ["# The paper's claims, scene by scene", "",
             "From: " + ", ".join(f"{label} = `{folder}`" for label, folder in named) + ".", ""] + table(scenes)
    return skeleton.Outputs(a.out, reports={"scenes.md": "\n".join(lines) + "\n"}, echo=True)


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
