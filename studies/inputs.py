"""The inputs a study's runs share: an intruder meshed at a given size, cached beside the study,
and the tag of the bed file the runs ran on (runs are kept per bed build)."""
import os

from dragcore.names import parse_shape_name


def mesh_stl(cfg, base, h, name="sphere"):
    """The shape `name` (dragcore.names: 'sphere' or 'df<Df>_rr<Rr>_s<seed>') meshed at h d_p
    (shapegen, as `make shapes` does for the profile's mesh)."""
    from shapegen import make_shape, write_shape
    path = os.path.join(base, "shapes", f"{name}_m{h:g}.stl")
    if not os.path.isfile(path):
        i = cfg["intruder"]
        D_f, R_r, seed = parse_shape_name(name)
        shape = make_shape(D_f, R_r, seed if name != "sphere" else 1, cfg["bed"]["d_p"], i["diameter_dp"], h,
                           i["harmonic_degree"])
        write_shape(shape, os.path.dirname(path), f"{name}_m{h:g}")
    return path


def bed_tag(bed):
    """First 8 hex digits of the bed file's checksum (its `end` line): runs are kept per bed, so a
    rebuilt bed never mixes with the runs of the old one, and the old runs are not lost."""
    last = open(bed).read().rstrip("\n").rsplit("\n", 1)[-1].split()
    return "bed-" + (last[2][:8] if len(last) == 3 and last[0] == "end" else "unknown")
