"""Picture of a bed: solid fraction and vertical stress against height (from bed_summary.json).

python -m analysis.bedplot results/<p>/bed/bed_summary.json results/<p>/bed/bed.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from analysis.plotting import save_figure


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    s = json.load(open(argv[0]))
    z = np.array(s["z_edges"]); zc = 0.5 * (z[1:] + z[:-1]); d_p = (z[1] - z[0])
    H = (zc - z[0]) / d_p
    fig, (a, b) = plt.subplots(1, 2, figsize=(7, 4), sharey=True)
    a.plot(s["phi_profile"], H, "o-", ms=3)
    a.axvline(s["phi_target"], color="g", ls="--", label=f"target {s['phi_target']}")
    a.set_xlabel("solid fraction (1 d_p slabs)"); a.set_ylabel("height / d_p"); a.legend(fontsize=7)
    a.set_title(f"interior phi = {s['phi_interior']:.4f}", fontsize=8)
    b.plot(np.array(s["sigma_zz_profile"]), H, "o-", ms=3)
    b.axvline(s["pressure_target"], color="g", ls="--", label="applied p")
    b.set_xlabel("sigma_zz (Pa, Love-Weber)"); b.legend(fontsize=7)
    b.set_title(f"{s['particles']} spheres, {s['fixed']} fixed, Z = {s['coordination_free']:.2f}", fontsize=8)
    fig.suptitle(f"bed of profile {s['profile']}", fontsize=9)
    save_figure(fig, argv[1], dpi=130, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    sys.exit(main())
