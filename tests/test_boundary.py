"""The environment boundary: YADE runs on Debian's python3 and numpy, never the venv's."""
import json
import subprocess
import sys

import pytest


@pytest.mark.yade
def test_yade_uses_debian_numpy(tmp_path, root):
    script = tmp_path / "probe.py"
    script.write_text("import numpy, sys, json\nprint('NUMPY ' + json.dumps([numpy.__version__, numpy.__file__, sys.executable]))\n")
    p = subprocess.run(["yade", "-n", "-x", str(script)], capture_output=True, text=True, cwd=root, timeout=300)
    line = next(l for l in p.stdout.splitlines() if l.startswith("NUMPY "))
    version, path, exe = json.loads(line[6:])
    assert path.startswith("/usr/lib/python3/dist-packages/"), path
    assert version.split(".")[0] == "1", version      # Debian 12: numpy 1.24
    assert ".venv" not in path and ".venv" not in exe
    import numpy
    assert numpy.__version__ != version and ".venv" in numpy.__file__  # and the analysis side is the venv's


def test_yade_scripts_import_no_venv_only_package(root):
    """The YADE side may use only the stdlib, numpy and yade (Debian has no scipy/pandas/trimesh for it)."""
    import ast
    import pathlib
    allowed = {"argparse", "builtins", "hashlib", "json", "math", "os", "subprocess", "sys", "time", "numpy", "yade",
               "bedfile", "common", "gitinfo", "progress", "intruder_contact", "analysis", "drag", "bed",
               "contextlib", "io", "cProfile", "pstats",  # stdlib: drag.py --bench-steps
               "pickle", "shutil"}  # stdlib: drag.py checkpoints
    for f in list(pathlib.Path(root, "yade_scripts").glob("*.py")) + [pathlib.Path(root, "analysis", "steady.py")]:
        for node in ast.walk(ast.parse(f.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module] if isinstance(node, ast.ImportFrom) and node.module else []
            for n in names:
                assert n.split(".")[0] in allowed, (f.name, n)
