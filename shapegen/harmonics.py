"""Spherical-harmonic radius functions r(theta, phi) with prescribed descriptors.

Convention (docs/shapes.md): complex orthonormal Y_n^m with the Condon-Shortley
phase, scipy.special.sph_harm_y(n, m, polar, azimuth); reality condition
c_{n,-m} = (-1)^m conj(c_{n,m}); descriptors D_n = sqrt(sum_m |c_nm|^2).
D_0 = 2 sqrt(pi) so that the mean radius is 1 (the mesh is scaled later),
D_1 = 0, and D_n = A (n/2)^(-2H) for n >= 2 with H = 3 - D_f, where A makes
sqrt(sum_{n>=2} D_n^2) / D_0 = R_r.
"""
import math

import numpy as np
from scipy.special import sph_harm_y

D0 = 2.0 * math.sqrt(math.pi)


class ShapeError(ValueError):
    """Bad shape input, or a draw that cannot give a valid star-shaped mesh."""


def check_inputs(df, rr, degree):
    if df is not None and not (2.0 < df < 3.0):
        raise ShapeError(f"D_f = {df!r}: must lie in the open interval (2, 3)")
    if not (isinstance(rr, (int, float)) and math.isfinite(rr)) or rr < 0:
        raise ShapeError(f"R_r = {rr!r}: must be a finite number >= 0")
    if rr > 0 and df is None:
        raise ShapeError("R_r > 0 needs a fractal dimension D_f in (2, 3)")
    if not isinstance(degree, int) or degree < 2:
        raise ShapeError(f"degree N = {degree!r}: must be an integer >= 2")


def target_descriptors(df, rr, degree):
    """Target D_n for n = 0..degree (array of length degree + 1, dimensionless)."""
    check_inputs(df, rr, degree)
    D = np.zeros(degree + 1)
    D[0] = D0
    if rr == 0:
        return D
    n = np.arange(2, degree + 1)
    shape = (n / 2.0) ** (-2.0 * (3.0 - df))
    D[2:] = shape * (rr * D0 / math.sqrt(np.sum(shape ** 2)))
    return D


def draw_coefficients(df, rr, seed, degree, attempt=0):
    """Seeded coefficients {n: c[m] for m = 0..n} (m < 0 follow from the reality condition).

    The draw depends on (seed, attempt) only, not on D_f or R_r: shapes with the
    same seed share one random pattern, scaled per degree to the targets.
    """
    target = target_descriptors(df, rr, degree)
    rng = np.random.default_rng([int(seed), int(attempt)])
    coeffs = {0: np.array([target[0] + 0j])}
    for n in range(1, degree + 1):
        c = rng.normal(size=n + 1) + 1j * rng.normal(size=n + 1)
        c[0] = c[0].real  # m = 0 must be real
        norm = math.sqrt(abs(c[0]) ** 2 + 2 * np.sum(np.abs(c[1:]) ** 2))
        coeffs[n] = c * (target[n] / norm)
    return coeffs


def descriptors_of(coeffs):
    """D_n of a coefficient dict (counting m < 0 through the reality condition)."""
    return np.array([math.sqrt(abs(c[0]) ** 2 + 2 * np.sum(np.abs(c[1:]) ** 2)) for _, c in sorted(coeffs.items())])


def full_coefficients(coeffs, n):
    """c_{n,m} for m = -n..n, from the stored m >= 0 part."""
    c = coeffs[n]
    m = np.arange(1, n + 1)
    neg = ((-1.0) ** m * np.conj(c[1:]))[::-1]
    return np.concatenate([neg, c])


def evaluate_radius(coeffs, polar, azimuth):
    """r at directions (polar, azimuth) (arrays, radians); real by construction."""
    polar = np.asarray(polar, float)
    azimuth = np.asarray(azimuth, float)
    r = np.zeros(polar.shape)
    for n, c in coeffs.items():
        if not np.any(c):
            continue
        r += (c[0] * sph_harm_y(n, 0, polar, azimuth)).real
        for m in range(1, n + 1):
            # c_{n,-m} Y_n^{-m} = conj(c_nm Y_n^m): the pair sums to 2 Re(c_nm Y_n^m)
            r += 2.0 * (c[m] * sph_harm_y(n, m, polar, azimuth)).real
    return r
