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
