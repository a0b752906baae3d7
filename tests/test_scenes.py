"""studies.scenes: the claims of two sweeps' summary.md side by side, matched by claim text."""
import pytest

from studies import scenes, skeleton

A = """# Summary

| claim (paper) | this profile | agrees? |
|---|---|---|
| alpha1 rises with R_r | slopes 365 | yes |
| R^2 > 0.98 in all fits | min R^2 = 0.5 | **no** |
| C_d levels above Fr ~ 10 | 98 to 408 | see Figure 5 |

Fits follow.
"""
B = """| claim (paper) | this profile | agrees? |
|---|---|---|
| R^2 > 0.98 in all fits | min R^2 = 0.99 | yes |
| alpha1 rises with R_r | slopes 12 | yes |
| only here | x | **no** |
"""


def _folder(tmp_path, name, text):
    d = tmp_path / name
    d.mkdir()
    (d / "summary.md").write_text(text)
    return str(d)


def test_claims_are_matched_by_text_and_sorted_by_where_they_hold(tmp_path):
    a, b = _folder(tmp_path, "a", A), _folder(tmp_path, "b", B)
    out = tmp_path / "results" / "s"           # its folder made when missing (results/ on a fresh clone)
    skeleton.main(scenes, ["--scene", f"held={a}", "--scene", f"fixed={b}", "--out", str(out)])
    text = (out / "scenes.md").read_text()
    assert "| R^2 > 0.98 in all fits | min R^2 = 0.5 | **no** | min R^2 = 0.99 | yes |" in text
    assert "| only here |  |  | x | **no** |" in text           # a claim one scene lacks: blank there
    assert "Holds in every scene (held, fixed): alpha1 rises with R_r." in text
    assert "Holds in some only: R^2 > 0.98 in all fits." in text
    assert "Holds in none: none." in text                    # 'see Figure 5' and a missing claim judge nothing
    assert "Not judged in every scene: only here (holds in 0 of the 1 that judge it)." in text


def test_a_summary_without_claims_is_refused(tmp_path):
    d = _folder(tmp_path, "c", "# Summary\n\nno table\n")
    with pytest.raises(SystemExit, match="no claims table"):
        skeleton.main(scenes, ["--scene", f"x={d}", "--out", str(tmp_path / "o")])


@pytest.mark.parametrize("verdict,want", [("yes", True), ("**no**", False), ("**no** (0.5-2 m/s)", False),
                                          ("yes at 3 m/s", True), ("not judged yet: resolved at 1 of 4", None),
                                          ("n/a", None), ("see Figure 5", None), ("unresolved", None)])
def test_a_verdict_is_yes_no_or_unjudged(verdict, want):
    assert scenes.holds(verdict) is want   # "not judged" is no "no"
