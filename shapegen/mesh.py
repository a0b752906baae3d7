"""Mesh a spherical-harmonic shape: icosphere -> radial surface -> equal volume, centred.

Units: metres. The shape is scaled to enclose pi D^3 / 6 and translated so its
volume centroid is the origin. The x axis is the direction of motion; A_p is
the area of the projection on the y-z plane.
"""
import dataclasses
import json
import math
import os

import numpy as np
import trimesh
from PIL import Image, ImageDraw

from .harmonics import ShapeError, check_inputs, descriptors_of, draw_coefficients, evaluate_radius, target_descriptors
from .recover import descriptors_to_df_rr, recover_descriptors

# An icosphere of subdivision k on radius R has mean edge ~ 1.2 R / 2^k (measured: 0.0944 R... at k = 5 for R = 2.5).
ICO_EDGE_FACTOR = 1.18
# Nyquist: a degree-N harmonic has wavelength 2 pi R / N; need >= 2 edges per wavelength.
MIN_EDGES_PER_WAVELENGTH = 2.0
MAX_ATTEMPTS = 20
RASTER_PIXELS = 3000  # A_p raster across the bounding box: relative error ~ 1e-4 at D = 20 mm


@dataclasses.dataclass
class Shape:
    mesh: trimesh.Trimesh
    info: dict


def subdivision_for(edge, radius):
    k = int(round(math.log2(ICO_EDGE_FACTOR * radius / edge)))
    return max(k, 1)


def projected_area_yz(mesh, pixels=RASTER_PIXELS):
    """Area (m^2) of the union of the mesh's triangles projected on the y-z plane (raster)."""
    yz = mesh.vertices[:, 1:3]
    lo, hi = yz.min(0), yz.max(0)
    size = float(np.max(hi - lo)) * 1.02
    px = size / pixels
    origin = lo - 0.01 * size
    img = Image.new("1", (pixels, pixels), 0)
    draw = ImageDraw.Draw(img)
    tri = (yz[mesh.faces] - origin) / px
    for t in tri:
        draw.polygon([tuple(p) for p in t], fill=1)
    return float(np.count_nonzero(np.asarray(img))) * px * px


def _radial_mesh(coeffs, subdiv):
    ico = trimesh.creation.icosphere(subdivisions=subdiv, radius=1.0)
    u = ico.vertices / np.linalg.norm(ico.vertices, axis=1)[:, None]
    polar = np.arccos(np.clip(u[:, 2], -1, 1))
    azimuth = np.arctan2(u[:, 1], u[:, 0])
    r = evaluate_radius(coeffs, polar, azimuth)
    return u, ico.faces, r


def make_shape(df, rr, seed, d_p=0.004, diameter_dp=5.0, mesh_dp=0.1, degree=30):
    """Build one intruder. df is None for the sphere (rr = 0).

    Returns Shape(mesh, info); info holds the inputs and the measured
    properties written to the JSON sidecar. Raises ShapeError on bad input,
    or when no valid draw exists within MAX_ATTEMPTS.
    """
    check_inputs(df, rr, degree)
    for name, v in (("d_p", d_p), ("diameter_dp", diameter_dp), ("mesh_dp", mesh_dp)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ShapeError(f"{name} = {v!r}: must be > 0")
    D = diameter_dp * d_p
    R = D / 2
    edge = mesh_dp * d_p
    if rr > 0:
        per_wave = 2 * math.pi * R / (degree * edge)
        if per_wave < MIN_EDGES_PER_WAVELENGTH:
            raise ShapeError(
                f"mesh size {mesh_dp} d_p cannot resolve degree N = {degree}: {per_wave:.2f} edges per "
                f"wavelength 2 pi R / N, need >= {MIN_EDGES_PER_WAVELENGTH} (allowed: mesh_dp <= "
                f"{2 * math.pi * R / (degree * MIN_EDGES_PER_WAVELENGTH) / d_p:.3g})")
    subdiv = subdivision_for(edge, R)
    rejected = []
    for attempt in range(MAX_ATTEMPTS):
        coeffs = draw_coefficients(df, rr, seed, degree, attempt)
        u, faces, r = _radial_mesh(coeffs, subdiv)
        if r.min() <= 0:
            rejected.append(f"attempt {attempt}: r_min = {r.min():.3g} <= 0 (not star-shaped)")
            continue
        verts = u * r[:, None]
        mesh = trimesh.Trimesh(verts, faces, process=False)
        fc = mesh.triangles_center
        if np.any(np.einsum("ij,ij->i", mesh.face_normals, fc) <= 0):
            rejected.append(f"attempt {attempt}: a face turns its back on the centre (self-overlap)")
            continue
        break
    else:
        raise ShapeError(f"R_r = {rr} with D_f = {df}: no star-shaped draw in {MAX_ATTEMPTS} attempts "
                         f"(seed {seed}); last: {rejected[-1]}. Lower R_r.")
    # equal volume, then centre on the volume centroid
    mesh.apply_scale((math.pi * D ** 3 / 6 / mesh.volume) ** (1 / 3))
    mesh.apply_translation(-mesh.center_mass)
    if not (mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0):
        raise ShapeError(f"mesh for D_f={df}, R_r={rr}, seed={seed} is not watertight and outward")
    e = mesh.edges_unique_length
    rad = np.linalg.norm(mesh.vertices, axis=1)
    D_rec = recover_descriptors(mesh.vertices, degree)
    df_rec, rr_rec = descriptors_to_df_rr(D_rec)
    A_p = projected_area_yz(mesh)
    info = {
        "inputs": {"D_f": df, "R_r": rr, "seed": seed, "N": degree, "d_p": d_p, "D": D,
                   "mesh_dp": mesh_dp, "mesh_edge": edge, "icosphere_subdivision": subdiv,
                   "attempt": attempt, "rejected": rejected},
        "volume": float(mesh.volume), "volume_target": math.pi * D ** 3 / 6,
        "equivalent_diameter": float((6 * mesh.volume / math.pi) ** (1 / 3)),
        "A_p": A_p, "A_p_over_sphere": A_p / (math.pi * D ** 2 / 4),
        "r_min": float(rad.min()), "r_max": float(rad.max()),
        "edge_length": {"mean": float(e.mean()), "min": float(e.min()), "max": float(e.max()), "std": float(e.std())},
        "faces": int(len(mesh.faces)), "vertices": int(len(mesh.vertices)),
        "watertight": bool(mesh.is_watertight), "winding_consistent": bool(mesh.is_winding_consistent),
        "D_n_target": target_descriptors(df, rr, degree).tolist(),
        "D_n_drawn": descriptors_of(coeffs).tolist(),
        "D_n_recovered": D_rec.tolist(),
        "recovered": {"D_f": df_rec, "R_r": rr_rec},
    }
    return Shape(mesh, info)


def write_shape(shape, out_dir, name):
    """Write STL + sidecar atomically (temporary names, then rename; the STL last)."""
    os.makedirs(out_dir, exist_ok=True)
    stl, side = os.path.join(out_dir, name + ".stl"), os.path.join(out_dir, name + ".json")
    shape.mesh.export(stl + ".tmp", file_type="stl_ascii")
    with open(side + ".tmp", "w") as fh:
        json.dump(dict(shape.info, name=name), fh, indent=1)
    os.replace(side + ".tmp", side)
    os.replace(stl + ".tmp", stl)
    return stl
