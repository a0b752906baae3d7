"""The single contact's compiled step (dragcore/surface_kernel.c) against its numpy reference.

Two SurfaceContacts, one per kernel, are stepped side by side on the same spheres moving through
a rough and a smooth mesh (contacts forming, sliding, rolling, leaving, creases with two patches),
under each law the YADE runs use (tests/kernel_compare.py): the same contacts, counters and
springs, and the same forces bit for bit. The C step adds in numpy's order, einsum's 3-term dot
products included (first and third product first, as numpy 1.24 and 2.4 do on this machine kind);
should a numpy add in another order, the forces would part at round-off, and the bound below
(1e-13 of each array's magnitude) says so while the contact sets must still be the same.
"""
import ctypes
import json
import os
import subprocess

import numpy as np
import pytest

from analysis import solver
from dragcore import surface_kernel
from tests.kernel_compare import LAWS, compare


def einsum_adds_as_the_kernel():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(2000, 3)), rng.normal(size=(2000, 3))
    x = a * b
    return np.array_equal(np.einsum("ij,ij->i", a, b), (x[:, 0] + x[:, 2]) + x[:, 1])


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    from shapegen import write_shape
    from shapegen.mesh import make_shape
    d = str(tmp_path_factory.mktemp("kernel_shapes"))
    return {name: write_shape(make_shape(df, rr, 1, 0.004, 5.0, 0.2, 30), d, name)
            for name, df, rr in (("sphere", None, 0.0), ("rough", 2.6, 0.2))}


def check(res, exact):
    assert res["same_contacts"]
    assert res["contact_steps"] > 300   # the comparison saw contacts
    assert res["worst"] == 0.0 if exact else res["worst"] < 1e-13, res


@pytest.mark.parametrize("law", sorted(LAWS))
@pytest.mark.parametrize("mesh", ["sphere", "rough"])
def test_compiled_step_equals_the_numpy_step(meshes, law, mesh):
    res = compare(meshes[mesh], law, seed=sorted(LAWS).index(law) + 10 * (mesh == "rough"))
    check(res, einsum_adds_as_the_kernel())
    if mesh == "rough":
        assert res["multi_patch"] > 0   # creases with a second patch were stepped


@pytest.mark.yade   # YADE's interpreter and Debian's numpy: where YADE is installed
def test_compiled_step_equals_the_numpy_step_of_yade_python(meshes):
    """The same under YADE's interpreter and Debian's numpy, the ones the runs use."""
    root = os.path.dirname(surface_kernel.HERE)
    for law in sorted(LAWS):
        out = subprocess.run(solver.yade_python() + ["tests/kernel_compare.py", meshes["rough"], law, "3"],
                             capture_output=True, text=True, check=True, cwd=root, env=dict(os.environ, PYTHONPATH=root))
        check(json.loads(out.stdout.strip().splitlines()[-1]), exact=True)


def test_a_run_changes_kernel_across_a_checkpoint(meshes):
    """A checkpoint of one kernel resumes under the other (pickled as drag.py's checkpoint pickles
    the contact): the springs carry over, C -> numpy at step 10 and numpy -> C at 20."""
    check(compare(meshes["rough"], "cohfrict", seed=7, steps=30, switch=(10, 20)), einsum_adds_as_the_kernel())


def test_the_library_is_rebuilt_for_another_source(tmp_path, monkeypatch):
    """One library per version of the source: an edited kernel is compiled again, not reused."""
    src = tmp_path / "k.c"
    src.write_text(open(surface_kernel.SOURCE).read())
    monkeypatch.setattr(surface_kernel, "SOURCE", str(src))
    monkeypatch.setattr(surface_kernel, "BUILD", str(tmp_path / "build"))
    first = surface_kernel.build()
    src.write_text(src.read_text() + "\n/* edited */\n")
    second = surface_kernel.build()
    assert first != second
    assert ctypes.CDLL(second).surface_step   # a loadable library with the step in it


@pytest.mark.parametrize("mesh", ["sphere", "rough"])
def test_compiled_grid_search_finds_the_numpy_pairs(meshes, mesh):
    """The rebuild's candidate search in C: the same pairs in the same order, for points inside,
    on and beyond the surface and far outside the grid."""
    from dragcore.intruder_contact import SurfaceContact, read_ascii_stl
    from tests.kernel_compare import spheres
    tris = read_ascii_stl(meshes[mesh])
    r, rel, _, _ = spheres(tris, 300, seed=5)
    rel[:10] *= 4.0   # beyond the grid
    sc = SurfaceContact(tris, {i: float(r[i]) for i in range(len(r))}, LAWS["cohfrict"], (1.0, 1.0), 0.0002)
    want = sc._near_triangles(rel, r + 0.0002)
    got = surface_kernel.near_pairs(sc, rel, r + 0.0002)
    assert len(want[0]) > 1000
    assert np.array_equal(want[0], got[0]) and np.array_equal(want[1], got[1])
    sc._kernel_grid.cap = 16   # a buffer too small is grown, not cut
    got = surface_kernel.near_pairs(sc, rel, r + 0.0002)
    assert np.array_equal(want[1], got[1])
