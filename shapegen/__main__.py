"""Command line: python -m shapegen --df 2.6 --rr 0.2 --seed 1 --out DIR
or, from a profile's effective config: python -m shapegen --config CONFIG.json --name NAME --out DIR.

Writes DIR/NAME.stl (ASCII, metres, centred on the centroid) and DIR/NAME.json.
"""
import argparse
import json
import sys

from dragcore.names import ShapeNameError, parse_shape_name, shape_name

from .harmonics import ShapeError
from .mesh import make_shape, write_shape


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m shapegen", description="spherical-harmonic intruder")
    ap.add_argument("--df", type=float, help="fractal dimension D_f in (2, 3)")
    ap.add_argument("--rr", type=float, default=0.0, help="relative roughness R_r >= 0 (0 = sphere)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--degree", type=int, default=30)
    ap.add_argument("--d-p", type=float, default=0.004, help="particle diameter d_p (m)")
    ap.add_argument("--diameter-dp", type=float, default=5.0, help="equal-volume diameter D in d_p")
    ap.add_argument("--mesh-dp", type=float, default=0.1, help="mesh edge in d_p")
    ap.add_argument("--config", help="effective config JSON (overrides the size options)")
    ap.add_argument("--name", help="shape name from the config grid, e.g. df2.6_rr0.2_s1 or sphere")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    if a.config:
        with open(a.config) as fh:
            cfg = json.load(fh)
        i = cfg["intruder"]
        a.d_p, a.diameter_dp, a.mesh_dp, a.degree = cfg["bed"]["d_p"], i["diameter_dp"], i["mesh_dp"], i["harmonic_degree"]
    if a.name:
        try:
            a.df, a.rr, a.seed = parse_shape_name(a.name)
        except ShapeNameError as e:
            print(f"shapegen: error: {e}", file=sys.stderr)
            return 2
    try:
        shape = make_shape(a.df if a.rr > 0 else None, a.rr, a.seed, a.d_p, a.diameter_dp, a.mesh_dp, a.degree)
    except ShapeError as e:
        print(f"shapegen: error: {e}", file=sys.stderr)
        return 2
    name = a.name or shape_name(a.df, a.rr, a.seed)
    path = write_shape(shape, a.out, name)
    rec = shape.info["recovered"]
    print(f"{path}: {shape.info['faces']} faces, V/V_target = {shape.info['volume'] / shape.info['volume_target']:.4f}, "
          f"A_p/A_sphere = {shape.info['A_p_over_sphere']:.4f}, recovered D_f = {rec['D_f']}, R_r = {rec['R_r']:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
