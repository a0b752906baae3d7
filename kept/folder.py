"""The kept-result protocol, one for every writer and reader of reference/ (kept.keep, kept.seed and
the studies' --keep and their copying in of kept runs).

- A run (or a bed) is copied file by file, each through a temporary name, its done marker (meta.json,
  bed.txt) last: a killed copy leaves a run that is not done, and the next pass copies it again.
- A kept folder is rewritten whole in DEST.part and swapped in only when it is complete: a killed
  or failed keep leaves the folder as it was. The swap moves the old folder aside first
  (DEST.old), so that no moment lacks a complete folder; the next keep finishes a swap it finds cut
  short.
"""
import os
import shutil
from contextlib import contextmanager

from dragcore.files import copy_atomic


def copy_run(src, dst, files, last="meta.json"):
    """Copy the named files of folder src into dst, the done marker `last` (a run's meta.json, a
    bed's bed.txt) last."""
    os.makedirs(dst, exist_ok=True)
    for f in sorted(files, key=lambda f: f == last):
        copy_atomic(os.path.join(src, f), os.path.join(dst, f))


def _finish_swap(dest):
    """A swap killed between its two renames left DEST.old and no DEST: the old folder comes back."""
    old = dest + ".old"
    if os.path.isdir(old):
        if os.path.isdir(dest):
            shutil.rmtree(old)
        else:
            os.rename(old, dest)


@contextmanager
def rewritten(dest, carry=()):
    """Yields DEST.part to be filled, holding a copy of DEST's entries named in `carry` (what the
    new folder keeps of the old: its runs, say; "*" for all of it); DEST.part becomes DEST when the
    block ends without an error, and is removed when it does not."""
    _finish_swap(dest)
    tmp = dest + ".part"
    shutil.rmtree(tmp, ignore_errors=True)
    if carry == "*" and os.path.isdir(dest):
        shutil.copytree(dest, tmp)
    else:
        for name in carry:
            if os.path.isdir(os.path.join(dest, name)):
                shutil.copytree(os.path.join(dest, name), os.path.join(tmp, name))
    os.makedirs(tmp, exist_ok=True)
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if os.path.isdir(dest):
        os.rename(dest, dest + ".old")
    os.replace(tmp, dest)
    shutil.rmtree(dest + ".old", ignore_errors=True)
