"""Every number the README and the manual's generated blocks quote about kept results is what the kept
files give: the kept sweeps' claims tables are what their kept runs give under the current rules
(kept.claims), and each page's generated blocks are what studies.numbers writes from them. A stale
number fails here."""
import json
import os
import shutil

import pytest

from kept import claims as kept_claims
from studies import numbers, paperscene, skeleton

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REF = os.path.join(ROOT, "reference")

# each kept sweep and the kept sweeps it seeded runs from (the Makefile's `claims` target)
SWEEPS = [("quick_figure3", []), ("quick-r2_figure3", ["quick_figure3"]), ("quick-held_figure3", [])]


@pytest.mark.parametrize("name,also", SWEEPS, ids=[s for s, _ in SWEEPS])
def test_a_kept_sweeps_claims_table_is_what_its_runs_give(tmp_path, monkeypatch, name, also):
    monkeypatch.setenv("INTRUDER_RESULTS", str(tmp_path / "results"))     # nothing from a checkout's results/
    src = os.path.join(REF, name)
    copy = tmp_path / name
    (copy / "runs").mkdir(parents=True)
    shutil.copyfile(os.path.join(src, "config.json"), copy / "config.json")
    kept_claims.rewrite(str(copy), [src] + [os.path.join(REF, a) for a in also])
    kept = open(os.path.join(src, "summary.md"), encoding="utf-8").read()
    assert (copy / "summary.md").read_text(encoding="utf-8") == kept, f"reference/{name}/summary.md is stale: make claims"


def test_the_paper_boxs_claims_table_is_what_its_studies_give(tmp_path, monkeypatch):
    # the rough shape's A_p from the sidecar kept with its study, nothing from a checkout's results/
    monkeypatch.setenv("INTRUDER_RESULTS", str(tmp_path / "results"))
    studies = [os.path.join(REF, s) for s in ("paper_sphere_norolldamp", "paper_df2.6_rr0.2_norolldamp")]
    long = os.path.join(REF, "paper_sphere_norolldamp_8D", "steadystart", "summary.csv")   # as the Makefile's PAPER_LONG
    skeleton.main(paperscene, [a for s in studies for a in ("--from", s)] + (["--long", long] if os.path.isfile(long) else [])
                    + ["--out", str(tmp_path / "ps")])
    for f in ("summary.md", "paperscene.csv"):
        kept = open(os.path.join(REF, "paperscene", f), encoding="utf-8").read()
        assert (tmp_path / "ps" / f).read_text(encoding="utf-8") == kept, f"reference/paperscene/{f} is stale: make claims"


@pytest.mark.parametrize("page", sorted(numbers.PAGES), ids=lambda p: os.path.relpath(p, ROOT))
def test_every_pages_generated_blocks_are_what_the_kept_files_give(page):
    text = open(page, encoding="utf-8").read()
    new, changed = numbers.render(text, numbers.PAGES[page])
    assert changed == [], f"{os.path.relpath(page, ROOT)}: blocks {changed} are stale: make numbers"
    for name in numbers.PAGES[page]:
        assert f"<!-- numbers:{name} -->" in text
    assert set(numbers.BLOCKS) == {n for names in numbers.PAGES.values() for n in names}   # no block unplaced


def test_a_changed_number_in_a_block_is_caught(tmp_path):
    text = open(numbers.README, encoding="utf-8").read()
    a = text.index("<!-- numbers:paperbox -->")
    i = a + text[a:].index(" N at 3 m/s") - 1                         # the last digit of the sphere's 3 m/s drag
    bad = text[:i] + str((int(text[i]) + 1) % 10) + text[i + 1:]
    p = tmp_path / "README.md"
    p.write_text(bad, encoding="utf-8")
    assert skeleton.main(numbers, ["--check", "--readme", str(p)]) == 1
    assert numbers.render(bad)[1] == ["paperbox"]


def test_the_cross_checks_quoted_pieces_are_the_kept_ones():
    """The README's and docs/validation.md's paired means of the 14-realisation pieces are the kept
    comparison_a.json's (reference/validation_pieces_ci)."""
    import json
    readme = open(numbers.README, encoding="utf-8").read()
    docs = open(os.path.join(ROOT, "docs", "validation.md"), encoding="utf-8").read()
    for piece in ("mesh", "body"):
        c = json.load(open(os.path.join(REF, "validation_pieces_ci", piece, "comparison_a.json")))[0]
        quoted = f"{100 * c['paired_mean']:+.1f} ± {100 * c['paired_se']:.1f} %".replace("-", "−")
        assert len(c["paired_rel_diffs"]) == 14
        assert quoted in readme and quoted in docs, f"{piece}: {quoted} is not what README.md and docs/validation.md quote"


def test_a_kept_run_added_to_the_held_sweep_makes_its_block_stale(tmp_path, monkeypatch):
    """The held sweep's block is read from its kept runs, not from a table someone rewrote: a kept
    run more (here one run copied to a realisation not yet run) changes it."""
    import shutil
    ref = tmp_path / "reference"
    shutil.copytree(os.path.join(REF, "held_figure3"), ref / "held_figure3")
    monkeypatch.setattr(numbers, "REF", str(ref))
    before = numbers.held_block()
    assert " of 60 runs**" in before
    # a kept first realisation whose second is not kept yet
    src = next(p for p in sorted((ref / "held_figure3" / "runs").glob("*/v*/x0_y0"))
               if not (p.parent / "x10_y0").exists())
    shutil.copytree(src, src.parent / "x10_y0")
    meta = json.loads((src / "meta.json").read_text())
    meta["shift_dp"] = 10.0
    (src.parent / "x10_y0" / "meta.json").write_text(json.dumps(meta))
    after = numbers.held_block()
    n = int(before.split("**")[1].split()[0])
    assert f"**{n + 1} of 60 runs**" in after and after.count(" (2)") == before.count(" (2)") + 1
