"""The single contact's step in C (surface_kernel.c), loaded with ctypes: the same arithmetic as
SurfaceContact's numpy patches() and forces(), in the same order, without numpy's fixed cost per
call (about 50 calls a step at tens of contacts). Built on first use with the system's C compiler
into build/ beside the package (one library per version of the source); `make setup` checks the
compiler is there. numpy stays the reference: drag.py --contact-kernel numpy runs it instead.
"""
import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.join(HERE, "surface_kernel.c")
BUILD = os.path.join(os.path.dirname(HERE), "build")
# no FMA contraction and no fast-math: the compiled sums round as numpy's do
CFLAGS = ["-O2", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math"]

_lib = None


class Law(ctypes.Structure):
    _fields_ = [(k, ctypes.c_double) for k in ("young", "poisson", "ks_over_kn", "friction", "rolling_friction",
                                               "R_eq", "kn", "beta", "density", "krot")] + \
               [(k, ctypes.c_int64) for k in ("hertz", "flat", "fixed_kn")]


def library_path():
    with open(SOURCE, "rb") as fh:
        tag = hashlib.sha1(fh.read() + " ".join(CFLAGS).encode()).hexdigest()[:12]
    return os.path.join(BUILD, f"surface_kernel-{tag}.so")


def build():
    """The compiled library's path, compiling it if this version of the source has none yet
    (atomically: parallel runs may race to build it)."""
    path = library_path()
    if os.path.isfile(path):
        return path
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise RuntimeError("the single contact's compiled kernel needs a C compiler (cc) and none is on PATH: "
                           "run `make setup` (it installs gcc), or run drag.py with --contact-kernel numpy")
    os.makedirs(BUILD, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=BUILD)
    os.close(fd)
    r = subprocess.run([cc, *CFLAGS, "-o", tmp, SOURCE, "-lm"], capture_output=True, text=True)
    if r.returncode:
        os.remove(tmp)
        raise RuntimeError(f"compiling {SOURCE} failed ({cc}):\n{r.stderr}")
    os.replace(tmp, path)
    return path


def library():
    global _lib
    if _lib is None:
        lib = ctypes.CDLL(build())
        _setup(lib)
        _lib = lib
    return _lib


def _law(L):
    hertz = L.get("model", "linear") == "hertz"
    return Law(young=L["young"], poisson=L.get("poisson", 0.0), ks_over_kn=L.get("ks_over_kn", 0.0),
               friction=L["friction"], rolling_friction=L["rolling_friction"],
               R_eq=0.0 if L["R_eq"] is None else L["R_eq"], kn=L.get("kn") or 0.0, beta=L.get("beta", 0.0),
               density=L["density"], krot=L.get("krot", 0.0), hertz=int(hertz), flat=int(L["R_eq"] is None),
               fixed_kn=int(not hertz and L.get("kn") is not None))


def _p(a):
    return a.ctypes.data


class _Buffers:
    """Per rebuild of a SurfaceContact: its pair tables and listed spheres as contiguous arrays, and
    two sets of output arrays used in turn (the last step's contacts are this step's input), with
    their addresses taken once."""

    def __init__(self, sc, max_patches):
        T = sc.pair_table
        self.table = T
        self.keep = [np.ascontiguousarray(T[k], float) for k in ("a", "ab", "ac", "abab", "acac", "abac")]
        self.ps = np.ascontiguousarray(sc.pair_sphere, np.int64)
        self.near = np.ascontiguousarray(sc.near, np.int64)
        self.r_near = np.ascontiguousarray(sc.r_near, float)
        self.law = _law(sc.law)
        self.n = n = len(self.near)
        self.cap = cap = n * max_patches
        self.static = [_p(self.r_near), _p(self.near), len(self.ps), _p(self.ps), *(_p(t) for t in self.keep)]
        self.sets = []
        for _ in range(2):
            o = {"k": np.empty(cap, np.int64), "slot": np.empty(cap, np.int64),
                 **{k: np.empty((cap, 3)) for k in ("n", "Fs", "M", "Fc", "Tc", "cpt")},
                 "delta": np.empty(cap), "slide": np.empty(cap, np.uint8), "sF": np.empty((n, 3)), "sT": np.empty((n, 3)),
                 "Fint": np.empty(3), "Tint": np.empty(3), "counters": np.zeros(2, np.int64)}
            ptr = [_p(o[k]) for k in ("k", "slot", "n", "Fs", "M", "Fc", "Tc", "cpt", "delta", "slide",
                                       "sF", "sT", "Fint", "Tint", "counters")]
            self.sets.append((o, ptr))
        self.turn = 0


def _setup(lib):
    i64, dbl, ptr = ctypes.c_int64, ctypes.c_double, ctypes.c_void_p
    lib.surface_step.argtypes = ([i64, ptr, ptr, ptr, ptr, ptr, i64, ptr, ptr, ptr, ptr, ptr, ptr, ptr,
                                  ctypes.POINTER(Law), ptr, dbl, dbl, i64, i64, ptr, ptr, ptr, ptr, i64] + [ptr] * 15)
    lib.surface_step.restype = i64
    lib.near_pairs.argtypes = [i64, ptr, ptr, dbl, dbl, ptr, ptr, ptr, ptr, ptr, i64, ptr, ptr]
    lib.near_pairs.restype = i64


class _Grid:
    """SurfaceContact's grid of triangle centroids as a dense box of cells (CSR), for near_pairs."""

    def __init__(self, sc):
        keys = np.array(list(sc.bins.keys()), np.int64).reshape(-1, 3)
        self.kmin = keys.min(0) if len(keys) else np.zeros(3, np.int64)
        self.dims = (keys.max(0) - self.kmin + 1) if len(keys) else np.zeros(3, np.int64)
        self.kmin = np.ascontiguousarray(self.kmin, np.int64); self.dims = np.ascontiguousarray(self.dims, np.int64)
        ncell = int(np.prod(self.dims))
        counts = np.zeros(ncell, np.int64)
        flat = {}
        for k, tris in sc.bins.items():
            c = int(((k[0] - self.kmin[0]) * self.dims[1] + (k[1] - self.kmin[1])) * self.dims[2] + (k[2] - self.kmin[2]))
            flat[c] = tris
            counts[c] = len(tris)
        self.start = np.zeros(ncell + 1, np.int64)
        np.cumsum(counts, out=self.start[1:])
        self.tris = np.zeros(int(self.start[-1]), np.int64)
        for c, tris in flat.items():
            self.tris[self.start[c]:self.start[c + 1]] = tris
        self.centroid = np.ascontiguousarray(sc.centroid, float)
        self.cap = 4096


def near_pairs(sc, rel, reach):
    """SurfaceContact._near_triangles in C: (sphere index, triangle index) pairs, sphere-major and
    ascending, of the triangles whose centroid lies within reach + circumradius of each point."""
    lib = library()
    g = getattr(sc, "_kernel_grid", None)
    if g is None:
        g = sc._kernel_grid = _Grid(sc)
    rel = np.ascontiguousarray(rel, float); reach = np.ascontiguousarray(reach, float)
    while True:
        S = np.empty(g.cap, np.int64); T = np.empty(g.cap, np.int64)
        nc = lib.near_pairs(len(rel), _p(rel), _p(reach), sc.circ, sc.cell_h, _p(g.kmin), _p(g.dims),
                            _p(g.start), _p(g.tris), _p(g.centroid), g.cap, _p(S), _p(T))
        if nc >= 0:
            return S[:nc], T[:nc]
        g.cap = 2 * -nc   # too few: again with room to spare


def step(sc, rel, vel, angvel, v_int, dt, patch_cos, max_patches, prev):
    """One step of SurfaceContact sc on its listed spheres (rel, vel, angvel: (n,3) float64).
    prev: (ids, normals, Fs, M) of the last step's contacts. Returns the contacts' arrays
    (k, slot, n, Fs, M, Fc, Tc, cpt, delta, sliding), per-sphere F and T (n,3), Fint, Tint and
    the counters (multi_patch, dropped_pairs). The contacts' arrays are views valid until the
    step after next (each step writes the other buffer set)."""
    lib = library()
    buf = getattr(sc, "_kernel_tables", None)
    if buf is None or buf.table is not sc.pair_table:   # a rebuild: new tables and buffers
        buf = sc._kernel_tables = _Buffers(sc, max_patches)
    rel = np.ascontiguousarray(rel, float); vel = np.ascontiguousarray(vel, float)
    angvel = np.ascontiguousarray(angvel, float)
    vi = np.ascontiguousarray(v_int, float)
    pid, pn, pF, pM = (np.ascontiguousarray(prev[0], np.int64),) + tuple(np.ascontiguousarray(a, float) for a in prev[1:])
    o, optr = buf.sets[buf.turn]
    buf.turn ^= 1
    r_near, near, npair, ps, *tabs = buf.static
    nc = lib.surface_step(buf.n, _p(rel), _p(vel), _p(angvel), r_near, near, npair, ps, *tabs,
                          ctypes.byref(buf.law), _p(vi), dt, patch_cos, max_patches,
                          len(pid), _p(pid), _p(pn), _p(pF), _p(pM), buf.cap, *optr)
    if nc < 0:
        raise RuntimeError("surface_step: more contacts than spheres x patches (cannot happen)")
    return (o["k"][:nc], o["slot"][:nc], o["n"][:nc], o["Fs"][:nc], o["M"][:nc], o["Fc"][:nc], o["Tc"][:nc],
            o["cpt"][:nc], o["delta"][:nc], o["slide"][:nc].astype(bool), o["sF"], o["sT"],
            o["Fint"].copy(), o["Tint"].copy(), o["counters"].copy())
