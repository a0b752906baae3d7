"""studies/topinertia.py: points read from kept convergence summaries, ordered from the free surface
to the fixed layer, a bad point refused by name (no YADE)."""
import math
import subprocess
import sys

import pandas as pd
import pytest
from conftest import ROOT, drawn

from studies import topinertia


def _kept(tmp_path, name, rows):
    d = tmp_path / name
    d.mkdir()
    pd.DataFrame(rows, columns=["variant", "velocity", "n", "F_d", "F_d_se"]).to_csv(d / "summary.csv", index=False)
    return str(d)


def test_points_span_free_to_fixed_and_keep_their_own_numbers(tmp_path, figures):
    held = _kept(tmp_path, "held", [("free", 3.0, 4, 8.0, 0.5), ("base", 3.0, 4, 9.0, 0.4), ("lid1", 3.0, 4, 20.0, 2.0),
                                    ("base", 1.0, 4, 3.0, 0.5)])
    fixed = _kept(tmp_path, "fixed", [("base", 3.0, 4, 433.0, 8.0)])
    pts = [("free surface", held, "free", 0.0), ("lid", held, "lid1", 1.0), ("lid", held, "base", 0.1),
           ("fixed layer", fixed, "base", math.inf)]
    df = topinertia.collect(pts)
    at3 = df[df.velocity == 3.0]
    assert list(at3.top_inertia) == [0.0, 0.1, 1.0, math.inf]
    assert list(at3.F_d) == [8.0, 9.0, 20.0, 433.0]
    rows = topinertia.table(df)
    assert rows[2].startswith("| free surface | 0 (free surface) |") and rows[-1].startswith("| fixed layer | ∞ (fixed) |")
    assert "3 ± 0.5 (n = 4)" in rows[3] and "9 ± 0.4 (n = 4)" in rows[3]    # the lid at 0.1: both velocities
    figs = figures(topinertia)
    topinertia.plot(str(tmp_path / "t.png"), df)
    # the picture: at 3 m/s one line from the free surface (drawn at a quarter of the lightest lid's
    # inertia) through the lids to the fixed layer (at four times the heaviest), through the points
    (ax,) = figs[0].axes
    lines = [(x, y) for _, x, y in drawn(ax) if len(x) == 4]
    assert len(lines) == 1
    x, y = lines[0]
    assert x == pytest.approx([0.025, 0.1, 1.0, 4.0]) and y == pytest.approx([8.0, 9.0, 20.0, 433.0])
    assert [t.get_text() for t in ax.get_xticklabels()][0] == "free" and ax.get_xticklabels()[-1].get_text() == "fixed"


def test_bad_points_are_refused_by_name(tmp_path):
    held = _kept(tmp_path, "held", [("base", 3.0, 4, 9.0, 0.4)])
    for point, words in ((f"lid={held}:base:-1", "mass '-1'"), (f"lid={held}:nosuch:0.1", "no variant 'nosuch'"),
                         ("lid", "LABEL=DIR:VARIANT:MASS")):
        r = subprocess.run([sys.executable, "-m", "studies.topinertia", "--point", point, "--out", str(tmp_path / "o")],
                           cwd=ROOT, capture_output=True, text=True)
        assert r.returncode != 0 and words in r.stderr, r.stderr
        assert not (tmp_path / "o").exists()
