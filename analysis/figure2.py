"""Figure 2: the intruder grid, rows D_f, columns R_r, the sphere beside; rendered offscreen.

python -m analysis.figure2 --config CONFIG.json --shapes DIR --out results/<p>/figures/figure2.png
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import trimesh
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from analysis.plotting import save_figure
from dragcore.names import parse_shape_name


def draw(ax, mesh, title):
    tris = mesh.triangles
    light = np.array([0.4, -0.5, 0.75]); light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.clip(mesh.face_normals @ light, 0, 1)
    col = np.c_[0.75 * shade, 0.55 * shade, 0.35 * shade, np.ones_like(shade)]
    ax.add_collection3d(Poly3DCollection(tris, facecolors=col, edgecolor="none"))
    r = np.abs(mesh.vertices).max()
    for set_lim in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        set_lim(-r, r)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=15, azim=-60)
    ax.set_axis_off()
    ax.set_title(title, fontsize=7, y=-0.05)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", required=True); ap.add_argument("--shapes", required=True); ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    cfg = json.load(open(a.config))
    names = cfg["derived"]["shapes"]
    g = cfg["intruder"]["grid"]
    dfs, rrs = g["df"], [r for r in g["rr"] if r > 0]
    ncol = len(rrs) + (1 if g["sphere"] else 0)
    fig = plt.figure(figsize=(2.2 * ncol, 2.4 * max(len(dfs), 1)))
    for name in names:
        df, rr, seed = parse_shape_name(name)
        stl = os.path.join(a.shapes, name + ".stl")
        info = json.load(open(os.path.join(a.shapes, name + ".json")))
        if name == "sphere":
            pos = 1
        else:
            if seed != g["seeds"][0]:
                continue  # one realisation per cell of the grid
            pos = dfs.index(df) * ncol + (1 if g["sphere"] else 0) + rrs.index(rr) + 1
        ax = fig.add_subplot(max(len(dfs), 1), ncol, pos, projection="3d")
        title = "sphere" if name == "sphere" else f"D_f={df:g}, R_r={rr:g}"
        draw(ax, trimesh.load(stl), f"{title}\nA_p/A_sphere={info['A_p_over_sphere']:.3f}")
    fig.suptitle(f"Figure 2 - intruders of profile {cfg['profile']} (motion along +x)", fontsize=9)
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    base = a.out[:-4] if a.out.endswith(".png") else a.out
    save_figure(fig, [f"{base}.pdf", f"{base}.png"], dpi=130, bbox_inches="tight")   # png last: make's target
    print(f"figure 2 written to {base}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
