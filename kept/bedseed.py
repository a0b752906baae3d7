"""Copy a kept bed into a profile instead of building it (`make bed`, when reference/beds/ holds one).

    python -m kept.bedseed --config results/<p>/config.json --out results/<p>/bed --from reference/beds

A bed is kept under <from>/<bed key>/ (bed.txt, bed_summary.json), the key hashing every config
key bed.py reads (analysis.config.bed_key), so a kept bed is used only by a config that would
build the same bed. Bed builds at two threads are not bitwise reproducible: a kept bed is one
fixed build, so runs on it rerun bit for bit at one thread, and a new build (make bed BED_FROM=)
is another realisation of the bed. The kept bed.txt is verified (count and sha1 of its sphere
lines, dragcore.bedfile.read_bed) before it is copied; bed.txt is copied last (make's target).

The key names the config, not the code: a kept bed is used only when the code that builds a bed
(dragcore.bedfile.BED_CODE, fingerprinted as code: docstrings and comments do not count) is the code
that built it, read from its bed_summary.json (`bed_code`) or, for a bed built before that was
recorded, from code.json beside it, which states the fingerprint and why it holds. A bed of other
code is built anew, said so.

Exit status: 0 copied, 3 no kept bed of this key and code (build it), 1 a kept bed that fails its check.
"""
import argparse
import json
import os
import sys

from analysis.config import bed_key
from dragcore import bedfile
from kept import folder

NONE_KEPT = 3
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def kept_bed_code(src):
    """The bed-code fingerprint a kept bed was built by: its summary's, else its code.json's."""
    with open(os.path.join(src, "bed_summary.json")) as fh:
        code = json.load(fh).get("bed_code")
    if code is None and os.path.isfile(os.path.join(src, "code.json")):
        with open(os.path.join(src, "code.json")) as fh:
            code = json.load(fh).get("bed_code")
    return code


def copy_kept_bed(cfg, dest, kept_beds):
    """Copy the kept bed of cfg's bed key into dest; returns its folder, or None if none is kept.
    A kept bed.txt that fails its checksum raises ValueError (never copied)."""
    src = os.path.join(kept_beds, bed_key(cfg))
    if not (os.path.isfile(os.path.join(src, "bed.txt")) and os.path.isfile(os.path.join(src, "bed_summary.json"))):
        return None
    built, now = kept_bed_code(src), bedfile.bed_code_fingerprint(ROOT)
    if built != now:
        print(f"[bed] the kept bed {src} was built by other bed code ({built or 'not recorded'}; this "
              f"checkout's is {now}: {', '.join(bedfile.BED_CODE)}): not used")
        return None
    bedfile.read_bed(os.path.join(src, "bed.txt"))          # raises on a truncated or edited file
    folder.copy_run(src, dest, ("bed_summary.json", "bed.txt"), last="bed.txt")
    return src


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", required=True, help="the profile's effective config")
    ap.add_argument("--out", required=True, help="the profile's bed folder (results/<p>/bed)")
    ap.add_argument("--from", dest="src", required=True, help="the kept beds (reference/beds)")
    a = ap.parse_args(argv)
    with open(a.config) as fh:
        cfg = json.load(fh)
    try:
        src = copy_kept_bed(cfg, a.out, a.src)
    except ValueError as e:
        print(f"error: kept bed {os.path.join(a.src, bed_key(cfg))}: {e}", file=sys.stderr)
        return 1
    if src is None:
        print(f"[bed] no kept bed of key {bed_key(cfg)} and this bed code in {a.src}: building it")
        return NONE_KEPT
    s = json.load(open(os.path.join(a.out, "bed_summary.json")))
    print(f"[bed] copied the kept bed {src} (not built; built at commit "
          f"{(s.get('provenance') or {}).get('git_commit', '?')}, phi_interior {s.get('phi_interior')}); "
          "make bed BED_FROM= builds a new one")
    return 0


if __name__ == "__main__":
    sys.exit(main())
