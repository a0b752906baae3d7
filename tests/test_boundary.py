"""The environment boundary: YADE runs on Debian's python3 and numpy, never the venv's."""
import json
import subprocess
import sys

import pytest


@pytest.mark.yade
def test_yade_uses_debian_numpy(tmp_path, root):
    from analysis import solver
    script = tmp_path / "probe.py"
    script.write_text("import numpy, sys, json\nprint('NUMPY ' + json.dumps([numpy.__version__, numpy.__file__, sys.executable]))\n")
    p = subprocess.run(solver.yade(str(script), [], 1), capture_output=True, text=True, cwd=root, timeout=300)
    line = next(l for l in p.stdout.splitlines() if l.startswith("NUMPY "))
    version, path, exe = json.loads(line[6:])
    assert path.startswith("/usr/lib/python3/dist-packages/"), path
    assert version.split(".")[0] == "1", version      # Debian 12: numpy 1.24
    assert ".venv" not in path and ".venv" not in exe
    import numpy
    assert numpy.__version__ != version and ".venv" in numpy.__file__  # and the analysis side is the venv's


# run inside YADE: the TCP and UDP sockets this process listens on, from /proc (its socket inodes
# against the kernel's tables), and the threads YADE was given
LISTENING = """
import json, os
from yade import O
mine = set()
for fd in os.listdir("/proc/self/fd"):
    try:
        t = os.readlink("/proc/self/fd/" + fd)
    except OSError:
        continue
    if t.startswith("socket:["):
        mine.add(t[8:-1])
ports = []
for table in ("tcp", "tcp6", "udp", "udp6"):
    for line in open("/proc/net/" + table).read().splitlines()[1:]:
        c = line.split()
        if c[9] in mine and (c[3] == "0A" or table.startswith("udp")):   # 0A: TCP LISTEN
            ports.append(table + " " + c[1])
print("SOCKETS " + json.dumps({"listening": ports, "threads": O.numThreads}))
"""


@pytest.mark.yade
def test_a_batch_run_listens_on_nothing(tmp_path, root):
    """The pipeline's YADE command (analysis.solver) opens no port; YADE's own `yade -n -x`, which
    the probe must see to be trusted, opens its Python prompt and XML-RPC server."""
    from analysis import solver
    script = tmp_path / "sockets.py"
    script.write_text(LISTENING)

    def probe(cmd):
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=root, timeout=300)
        assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
        return json.loads(next(l for l in p.stdout.splitlines() if l.startswith("SOCKETS "))[8:])
    batch = probe(solver.yade(str(script), [], 2))
    assert batch == {"listening": [], "threads": 2}
    plain = probe(["yade", "-j1", "-n", "-x", str(script)])
    assert len(plain["listening"]) >= 2, plain


STDLIB = set(sys.stdlib_module_names)


def imports(path):
    """Top-level module names a file imports (relative imports as its own package)."""
    import ast
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            out.add(path.parent.name if node.level else node.module.split(".")[0])
    return out


@pytest.mark.parametrize("layer,allowed", [
    # the core: stdlib and numpy, nothing of the project (imports run one way: core <- the rest)
    ("dragcore", {"numpy", "dragcore"}),
    # the YADE side (Debian's python3: no scipy, pandas, trimesh, yaml): the core and its own scenes
    ("yade_scripts", {"numpy", "yade", "dragcore", "yade_scripts"}),
    # the LIGGGHTS runner: the core, never the analysis
    ("liggghts", {"numpy", "dragcore", "liggghts"}),
    # shape generation: the core and the shape libraries, never the analysis
    ("shapegen", {"numpy", "scipy", "trimesh", "PIL", "dragcore", "shapegen"}),
    # the pipeline (config, fits, figures, summary): never a study, never the kept-data tools
    ("analysis", {"numpy", "scipy", "pandas", "matplotlib", "mpl_toolkits", "yaml", "tabulate", "trimesh",
                  "dragcore", "analysis"}),
    # the kept-data tools: the pipeline's config and the core
    ("kept", {"dragcore", "analysis", "kept"}),
    # the studies: the pipeline, the kept data, the core and the shapes (one-way: nothing imports them)
    ("studies", {"numpy", "scipy", "pandas", "matplotlib", "yaml", "dragcore", "analysis", "kept", "shapegen", "studies"}),
])
def test_layers_import_one_way(root, layer, allowed):
    import pathlib
    files = list(pathlib.Path(root, layer).glob("*.py"))
    if layer == "yade_scripts":
        files.append(pathlib.Path(root, "tests", "yade_probe.py"))
    assert files
    for f in files:
        bad = imports(f) - STDLIB - allowed
        assert not bad, f"{f.relative_to(root)} imports {sorted(bad)} (allowed in {layer}: stdlib, {sorted(allowed)})"


def test_no_path_hacks_outside_the_yade_scripts(root):
    """The venv imports the packages installed from pyproject.toml; only what YADE execs puts the
    root on the path (YADE runs a script file, not an installed package)."""
    import pathlib
    for f in pathlib.Path(root).glob("*/*.py"):
        if f.parts[-2] in (".venv", "results", "reference"):
            continue
        n = f.read_text().count("sys.path." + "insert")   # split: this file names the call
        expected = 1 if f.parts[-2] == "yade_scripts" and f.name in ("bed.py", "drag.py") or f.name == "yade_probe.py" else 0
        assert n == expected, f"{f.relative_to(root)}: {n} sys.path insertions (expected {expected})"


# the studies' shared helpers: what one study may take from studies/ (never another study's own module)
STUDY_HELPERS = set(__import__("studies").HELPERS)


def project_imports(root):
    """{module: the project's modules it imports} for every module of the packages above."""
    import ast
    import pathlib
    mods = {f"{f.parent.name}.{f.stem}": f for f in pathlib.Path(root).glob("*/*.py")
            if f.parent.name in ("dragcore", "analysis", "kept", "shapegen", "studies", "liggghts")}
    out = {}
    for m, f in mods.items():
        deps = set()
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = f"{f.parent.name}" if node.level else node.module
                names = [f"{base}.{a.name}" for a in node.names] + ([node.module] if node.module else [])
                if node.level and node.module:
                    names.append(f"{f.parent.name}.{node.module}")
                deps |= {n for n in names if n in mods}
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name in mods}
        out[m] = deps - {m}
    return out


def test_studies_stand_on_helpers_not_on_each_other(root):
    """A study imports the shared helpers, the pipeline, the kept-data tools and the core, never
    another study; so no chain of imports from a study is more than three deep."""
    deps = project_imports(root)
    for m, d in deps.items():
        if m.startswith("studies.") and m not in STUDY_HELPERS:
            other = sorted(x for x in d if x.startswith("studies.") and x not in STUDY_HELPERS)
            assert not other, f"{m} imports the study {other[0]} (move what it shares to a helper: {sorted(STUDY_HELPERS)})"

    def depth(m, seen=()):
        return max((1 + depth(d, seen + (m,)) for d in deps[m] if d not in seen), default=0)
    deepest = max((depth(m), m) for m in deps if m.startswith("studies."))
    assert deepest[0] <= 3, f"{deepest[1]}: a chain of {deepest[0]} imports"
