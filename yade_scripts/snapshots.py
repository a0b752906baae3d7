"""Field snapshots of a running drag scene: what the coarse-graining (analysis/coarsegrain.py) needs, one
compressed .npz per snapshot, read by the analysis side (files are the boundary between YADE's
python3 and the analysis environment).

Each snapshot holds, in SI units:
  t, x              time since the drive began, the intruder's travel
  x_int (3)         the intruder's centre; v the drive speed; cell [Lx, Ly]; F_int (3) the step's
                    force on the intruder (its contacts' sum)
  pos, vel (n,3)    every sphere (the layers included), x and y wrapped into the cell
  radius, mass (n)  kind (n): 0 free, 1 bottom layer, 2 top layer
  pair (m,2)        sphere-sphere contacts that carry a force (indices into the arrays above)
  force (m,3)       the force on pair[:,0] from pair[:,1]
  branch (m,3)      pos[pair[:,0]] - pos[pair[:,1]] across the periodic cell (the centre-to-centre vector)
  c_point (k,3)     the intruder's contacts: the contact point relative to x_int
  c_normal (k,3)    the intruder's outward surface normal there
  c_force (k,3)     the force on the intruder; c_sphere (k) the sphere's index; c_sliding (k) bool;
  c_age (k)         how long the contact has lasted (s): the single contact's unbroken run of touching
                    steps; for the sphere body, since YADE made the pair real (the spheres touched)
"""
import os

import numpy as np
from yade.minieigenHP import Vector3

from yade_scripts.common import O


def sphere_arrays(ids):
    """(pos, vel, radius, mass) of the bodies ids; pos wrapped into the periodic cell."""
    n = len(ids)
    pos = np.zeros((n, 3)); vel = np.zeros((n, 3)); rad = np.zeros(n); mass = np.zeros(n)
    for k, i in enumerate(ids):
        b = O.bodies[i]
        p = O.cell.wrap(b.state.pos)
        u = b.state.vel
        pos[k] = (p[0], p[1], p[2]); vel[k] = (u[0], u[1], u[2])
        rad[k] = b.shape.radius; mass[k] = b.state.mass
    return pos, vel, rad, mass


def sphere_contacts(index):
    """(pair, force, branch) of the real sphere-sphere interactions between bodies of `index`
    ({body id: array index}) that carry a force. YADE's CohFrictMat law applies -(Fn + Fs) to id1."""
    H = O.cell.hSize
    pair, force, branch = [], [], []
    for i in O.interactions:
        if not i.isReal:
            continue
        a, b = index.get(i.id1), index.get(i.id2)
        if a is None or b is None:
            continue
        f = i.phys.normalForce + i.phys.shearForce
        if f.squaredNorm() == 0.0:
            continue
        p1, p2 = O.bodies[i.id1].state.pos, O.bodies[i.id2].state.pos
        c = i.cellDist
        shift = H * Vector3(c[0], c[1], c[2])   # id2's periodic image that touches id1
        br = p1 - (p2 + shift)
        pair.append((a, b)); force.append((-f[0], -f[1], -f[2])); branch.append((br[0], br[1], br[2]))
    return (np.array(pair, int).reshape(-1, 2), np.array(force, float).reshape(-1, 3),
            np.array(branch, float).reshape(-1, 3))


def write(path, run, xi, x, v, F):
    """One snapshot of `run` (a DragRun) with the intruder at xi, travel x, speed v, this step's
    force on the intruder F (the sum its contacts must make)."""
    ids = run.sphere_ids
    top, bottom = set(run.top_ids), set(run.bottom_ids)
    kinds = [2 if i in top else 1 if i in bottom else 0 for i in ids]
    index = {i: k for k, i in enumerate(ids)}
    pos, vel, rad, mass = sphere_arrays(ids)
    pair, force, branch = sphere_contacts(index)
    cp, cn, cf, cs, slide, age = run.mode.contacts(xi)
    c_sphere = np.array([index.get(int(j), -1) for j in cs], int)
    tmp = path + ".part.npz"   # np.savez adds .npz; renamed whole, so a snapshot is never half written
    np.savez_compressed(tmp, t=O.time - run.t_drive, x=x, x_int=np.asarray(xi, float), v=v, F_int=np.asarray(F, float),
                        cell=np.array(run.cell, float), pos=pos, vel=vel, radius=rad, mass=mass,
                        kind=np.array(kinds, int), pair=pair, force=force, branch=branch,
                        c_point=cp, c_normal=cn, c_force=cf, c_sphere=c_sphere, c_sliding=slide, c_age=age)
    os.replace(tmp, path)
