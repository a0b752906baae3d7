import hashlib
import json
import os
import subprocess
import tempfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The tests write only under the system's temporary directory: the ci profile's pipeline products
# (config, shapes, bed, runs, inbed: make targets, reused by the next test session on this machine,
# one folder per checkout) and each test's own tmp_path. TEST_RESULTS=results reuses the checkout's.
RESULTS = os.path.abspath(os.environ.get("TEST_RESULTS") or os.path.join(
    tempfile.gettempdir(), "intruder-drag-tests-" + hashlib.sha1(ROOT.encode()).hexdigest()[:8]))
os.environ["INTRUDER_RESULTS"] = RESULTS   # the studies the tests start directly write there too
CI = os.path.join(RESULTS, "ci")


def make(*targets, check=True):
    p = subprocess.run(["make", "--no-print-directory", "PROFILE=ci", f"RESULTS={RESULTS}", *targets], cwd=ROOT,
                       capture_output=True, text=True)
    if check and p.returncode:
        raise AssertionError(f"make {' '.join(targets)} failed:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return p


@pytest.fixture(scope="session")
def ci_inputs():
    """The ci profile's config, bed and shapes, built through the Makefile (once per session,
    shared by every test module)."""
    make("bed", "shapes")
    return os.path.join(CI, "config.json"), os.path.join(CI, "bed", "bed.txt"), os.path.join(CI, "shapes")


def pytest_configure(config):
    config.addinivalue_line("markers", "yade: runs YADE (Debian's python3), slower")
    config.addinivalue_line("markers", "liggghts: runs LIGGGHTS")
    config.addinivalue_line("markers", "slurm: starts a single-node SLURM on localhost (root)")


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def ci_config(tmp_path_factory):
    """Effective config of the ci profile, as the YADE scripts read it."""
    from analysis.config import resolve
    cfg = resolve("ci")
    path = tmp_path_factory.mktemp("cfg") / "config.json"
    path.write_text(json.dumps(cfg))
    return cfg, str(path)


def cut_travel(cfg, travel_D, window_D):
    """A copy of an effective config whose run stops at travel_D (window window_D, both in D): the
    drag keys and the derived lengths drag.py reads, set together."""
    c = json.loads(json.dumps(cfg))
    D = c["derived"]["D"]
    c["drag"].update(travel_D=travel_D, window_D=list(window_D))
    c["derived"].update(travel=travel_D * D, window=[window_D[0] * D, window_D[1] * D])
    return c


def run_yade(args, timeout=1800, threads=1, check=True):
    """Run a headless YADE script as the pipeline does (analysis.solver: the batch launcher);
    returns CompletedProcess (stdout+stderr text)."""
    from analysis import solver
    cmd = solver.yade(str(args[0]), args[1:], threads)
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    if check and p.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return p


def pytest_collection_modifyitems(config, items):
    """A test that needs the ci bed builds it with YADE: mark it `yade`, so `make test-fast`
    (-m "not yade") really runs no YADE."""
    for item in items:
        if "ci_inputs" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.yade)


@pytest.fixture
def figures(monkeypatch):
    """figures(module) -> the list that receives every figure the module saves (its save_figure,
    replaced): a test reads what a picture draws (lines' data, labels) instead of a PNG's size."""
    def capture(module):
        got = []

        def save(fig, paths, **kw):
            got.append(fig)
            for p in [paths] if isinstance(paths, str) else paths:
                open(p, "wb").close()
        monkeypatch.setattr(module, "save_figure", save)
        return got
    return capture


def drawn(ax):
    """[(label, xdata, ydata)] of an axes' lines, as floats."""
    import numpy as np
    return [(l.get_label(), np.asarray(l.get_xdata(), float), np.asarray(l.get_ydata(), float)) for l in ax.get_lines()]
