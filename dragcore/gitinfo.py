"""The project's git commit and whether tracked files differ from it (stdlib only: imported by the
YADE scripts in Debian's python3 and by the LIGGGHTS runner in the venv)."""
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def git_commit():
    """(commit, dirty): dirty counts tracked files only (results/ and logs are not the code)."""
    try:
        commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
        dirty = bool(subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                                    capture_output=True, text=True).stdout.strip())
        return commit or "unknown", dirty
    except OSError:
        return "unknown", None
