"""The README and the manual point at files that exist: every relative link and every
`reference/...`, `configs/...` or `docs/...` path they name (a newcomer follows them)."""
import glob
import os
import re

from conftest import ROOT

PAGES = [os.path.join(ROOT, "README.md")] + sorted(glob.glob(os.path.join(ROOT, "docs", "*.md"))
                                               + glob.glob(os.path.join(ROOT, "docs", "*", "*.md")))


def test_every_link_resolves():
    bad = []
    for page in PAGES:
        text = open(page, encoding="utf-8").read()
        for target in re.findall(r"\]\(([^)#\s]+)", text):
            if re.match(r"[a-z]+://", target):
                continue
            if not os.path.exists(os.path.normpath(os.path.join(os.path.dirname(page), target))):
                bad.append(f"{os.path.relpath(page, ROOT)}: ({target})")
    assert not bad, "links to nothing:\n" + "\n".join(bad)


def test_every_named_config_and_doc_exists():
    bad = []
    for page in PAGES:
        text = open(page, encoding="utf-8").read()
        for path in re.findall(r"(?<![\w/.])((?:configs|docs)/[\w./-]+\.(?:yaml|md))", text):
            if not os.path.exists(os.path.join(ROOT, path)):
                bad.append(f"{os.path.relpath(page, ROOT)}: {path}")
    assert not bad, "names a file that does not exist:\n" + "\n".join(bad)


def test_every_commit_the_pages_name_is_in_the_history():
    """A timing or a measurement dated by its commit can be checked out: every commit hash the README
    and the manual name is in the history, unless the line itself says it is not, or names the commit whose
    code it ran (the record keeps two runs made from uncommitted trees). Needs the history: a
    shallow or exported checkout cannot tell, and says so."""
    import subprocess

    import pytest
    git = lambda *a: subprocess.run(["git", "-C", ROOT, *a], capture_output=True, text=True)
    if git("rev-parse", "--is-shallow-repository").stdout.strip() != "false":
        pytest.skip("no full git history here (shallow or not a clone): commits cannot be looked up")
    bad = []
    for page in PAGES:
        for line in open(page, encoding="utf-8"):
            # 7 or 40 hex digits (a bed's 10-digit fingerprint is not a commit)
            for h in re.findall(r"(?<![\w/.-])([0-9a-f]{7}|[0-9a-f]{40})(?![\w/-])", line):
                said = "in the history" in line or "solver code" in line   # "not (kept) in the history", with the code it ran
                if not re.search(r"\d", h) or not re.search(r"[a-f]", h) or said:
                    continue
                if git("cat-file", "-e", f"{h}^{{commit}}").returncode != 0:
                    bad.append(f"{os.path.relpath(page, ROOT)}: {h}")
    assert not bad, "commits not in the history:\n" + "\n".join(sorted(set(bad)))
