"""Spherical-harmonic intruder shapes (paper Section 2.1, convention in docs/shapes.md).

Public API
----------
target_descriptors(df, rr, degree)       -> D_n targets, n = 0..N (D_0 = 2 sqrt(pi))
draw_coefficients(df, rr, seed, degree)  -> {n: complex array c_n,m for m = 0..n}
make_shape(df, rr, seed, ...)            -> Shape (trimesh mesh in metres + properties)
recover_descriptors(vertices, degree)    -> D_n fitted back to a mesh's vertex radii
"""
from .harmonics import ShapeError, draw_coefficients, evaluate_radius, target_descriptors
from .mesh import Shape, make_shape, projected_area_yz, write_shape
from .recover import descriptors_to_df_rr, recover_descriptors

__all__ = ["target_descriptors", "draw_coefficients", "evaluate_radius", "ShapeError",
           "make_shape", "write_shape", "Shape", "projected_area_yz", "recover_descriptors", "descriptors_to_df_rr"]
