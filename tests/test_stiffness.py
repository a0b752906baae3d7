"""studies.stiffness on runs whose answer is known: the softest E within 10 % of ten times stiffer."""
import pandas as pd
import pytest

from studies import stiffness


def runs(F):
    """convergence.csv rows: {(variant, v): [F per start]} on one bed build."""
    rows = []
    for (var, v), Fs in F.items():
        for i, f in enumerate(Fs):
            rows.append({"variant": var, "velocity": v, "shift_x_dp": float(i), "shift_y_dp": 0.0, "bed": "b", "bed_build": "1",
                         "F_d": f, "steady": True, "wall_time_s": 10.0})
    return pd.DataFrame(rows)


E = {"soft": 1e8, "mid": 1e9, "hard": 1e10, "rule": 2.25e9}


def test_the_softest_rigid_e_is_chosen_per_velocity():
    r = runs({("soft", 1.0): [10, 10.2, 9.8, 10], ("mid", 1.0): [10.1, 10.2, 9.9, 10.1], ("hard", 1.0): [10, 10, 10, 10],
              ("soft", 3.0): [10, 10, 10, 10], ("mid", 3.0): [13, 13.5, 12.5, 13], ("hard", 3.0): [13.2, 13.4, 12.6, 13.1],
              ("soft", 5.0): [10, 10, 10, 10], ("mid", 5.0): [12, 14, 12, 14], ("hard", 5.0): [16, 16, 16, 16]})
    t = stiffness.pairs(r, E)
    got = stiffness.choose(t, [1.0, 3.0, 5.0, 0.1])
    assert got[1.0][0] == 1e8 and got[3.0][0] == 1e9
    assert got[5.0][0] is None and "no measured pair passes" in got[5.0][1] and got[0.1] == (None, "no pair measured")
    row = t[(t.velocity == 3.0) & (t.E == 1e8)].iloc[0]
    assert row.change == pytest.approx(((13 + 13.5 + 12.5 + 13) / 10 - 4) / 4, rel=1e-12) and row.pairs == 4


def test_pairs_need_the_same_bed_build_and_start():
    r = runs({("soft", 1.0): [10, 10], ("mid", 1.0): [10.1, 10.2]})
    r.loc[(r.variant == "mid") & (r.shift_x_dp == 1.0), "bed_build"] = "2"         # another build: not a pair
    t = stiffness.pairs(r, E)
    assert t.pairs.tolist() == [1] and not stiffness.passes(t.iloc[0])          # one pair has no SE: no verdict


def test_the_rules_own_e_is_checked_against_table_1s():
    r = runs({("rule", 3.0): [10, 10.3, 9.9], ("hard", 3.0): [10.1, 10.2, 10.0], ("mid", 3.0): [8, 8, 8]})
    c = stiffness.check_pairs(r, E)
    assert c.E.tolist() == [2.25e9] and c.E_stiffer.tolist() == [1e10] and stiffness.passes(c.iloc[0])


def test_the_quoted_changes_are_the_kept_tables():
    """Every paired change quoted with its SE where the bands are chosen (docs/pressure-held.md's
    stiffness paragraph, configs/held.yaml's comment) is a row of the kept stiffness table, to the
    digits quoted: a number that drifted from the data fails here."""
    import os
    import re

    import pandas as pd
    from conftest import ROOT
    t = pd.read_csv(os.path.join(ROOT, "reference", "stiffness_quick-held", "stiffness.csv")).dropna(subset=["change_se"])
    doc = open(os.path.join(ROOT, "docs", "pressure-held.md"), encoding="utf-8").read()
    para = doc[doc.index("**The stiffness a velocity needs.**"):doc.index("**Travel.**")]
    held = open(os.path.join(ROOT, "configs", "held.yaml"), encoding="utf-8").read()
    held = held[held.index("# E by velocity"):]          # the bands' comment (above it: the footprint's numbers)
    quoted = re.findall(r"([+\-−]\d+(?:\.\d+)?) (?:±|\+-) (\d+(?:\.\d+)?) %", para + held)
    assert len(quoted) >= 13
    for m, se in quoted:
        digits = len(m.split(".")[1]) if "." in m else 0
        m = float(m.replace("−", "-"))
        hit = [(r.velocity, r.E) for r in t.itertuples()
               if round(100 * r.change, digits) == m and round(100 * r.change_se, digits) == float(se)]
        assert hit, f"{m:+} ± {se} % is in no row of reference/stiffness_quick-held/stiffness.csv"
