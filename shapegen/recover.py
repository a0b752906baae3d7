"""Fit spherical harmonics back to a mesh's vertex radii and recover (D_f, R_r)."""
import math

import numpy as np
from scipy.special import sph_harm_y

RR_ZERO = 1e-6  # below this recovered R_r the mesh is a sphere up to round-off


def real_basis(degree, polar, azimuth):
    """Real orthonormal basis columns for n = 0..degree, with the degree of each column."""
    cols, deg = [], []
    for n in range(degree + 1):
        cols.append(sph_harm_y(n, 0, polar, azimuth).real)
        deg.append(n)
        for m in range(1, n + 1):
            y = sph_harm_y(n, m, polar, azimuth)
            cols += [math.sqrt(2) * y.real, math.sqrt(2) * y.imag]
            deg += [n, n]
    return np.column_stack(cols), np.array(deg)


def recover_descriptors(vertices, degree):
    """D_n (n = 0..degree) of the radius function sampled at `vertices` (V x 3, about the origin).

    Least squares on the real orthonormal basis; in that basis D_n is the norm
    of the degree-n block, the same as for the complex coefficients.
    """
    v = np.asarray(vertices, float)
    r = np.linalg.norm(v, axis=1)
    polar = np.arccos(np.clip(v[:, 2] / r, -1, 1))
    azimuth = np.arctan2(v[:, 1], v[:, 0])
    A, deg = real_basis(degree, polar, azimuth)
    a, *_ = np.linalg.lstsq(A, r, rcond=None)
    return np.array([math.sqrt(np.sum(a[deg == n] ** 2)) for n in range(degree + 1)])


def descriptors_to_df_rr(D):
    """(D_f, R_r) from descriptors: D_f from the log-log slope over n = 2..N, R_r = ||D_{n>=2}|| / D_0."""
    D = np.asarray(D, float)
    rr = math.sqrt(np.sum(D[2:] ** 2)) / D[0]
    if rr < RR_ZERO:  # a sphere: the fitted D_n are round-off, no slope exists
        return None, rr
    n = np.arange(2, len(D))
    slope = np.polyfit(np.log(n), np.log(D[2:]), 1)[0]
    return 3.0 + slope / 2.0, rr
