"""Files a killed process never leaves half-written (stdlib only)."""
import json
import os
import shutil
from contextlib import contextmanager


@contextmanager
def atomic_path(path):
    """A temporary name beside path for a writer to fill; it becomes path only when the block ends
    without an error, so a killed or failed writer never leaves a path that looks complete. The
    temporary name keeps path's extension (matplotlib picks the format from it)."""
    root, ext = os.path.splitext(path)
    tmp = root + ".tmp" + ext
    try:
        yield tmp
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    os.replace(tmp, path)


def write_text_atomic(path, text):
    with atomic_path(path) as tmp:
        with open(tmp, "w") as fh:
            fh.write(text)


def write_json_atomic(path, data):
    write_text_atomic(path, json.dumps(data, indent=1, sort_keys=True))


def write_if_changed(path, text):
    """Write only when the content differs, so make sees an unchanged stage as up to date."""
    if os.path.isfile(path):
        with open(path) as fh:
            if fh.read() == text:
                return
    write_text_atomic(path, text)


def copy_atomic(src, dst):
    """Copy src to dst through dst.part: a killed copy never leaves a dst that looks complete."""
    shutil.copyfile(src, dst + ".part")
    os.replace(dst + ".part", dst)
