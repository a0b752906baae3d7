"""Names shared by every stage: shapes, velocities, realisations and run folders (stdlib only)."""


class ShapeNameError(ValueError):
    """A name that does not follow the convention below."""


def shape_name(df, rr, seed):
    """'sphere' for R_r = 0, else 'df<D_f>_rr<R_r>_s<seed>', e.g. 'df2.6_rr0.2_s1'."""
    return "sphere" if rr == 0 else f"df{df:g}_rr{rr:g}_s{seed}"


def parse_shape_name(name):
    """Inverse of shape_name(): (D_f, R_r, seed); the sphere is (None, 0.0, 0)."""
    if name == "sphere":
        return None, 0.0, 0
    try:
        a, b, c = name.split("_")
        if not (a.startswith("df") and b.startswith("rr") and c.startswith("s")):
            raise ValueError
        return float(a[2:]), float(b[2:]), int(c[1:])
    except (ValueError, IndexError):
        raise ShapeNameError(f"shape name {name!r}: expected 'sphere' or 'df<Df>_rr<Rr>_s<seed>'") from None


def velocity_tag(v):
    return f"v{v:g}"


def realisation_tag(sx, sy):
    return f"x{sx:g}_y{sy:g}"


def run_id(shape, v, sx, sy):
    """A run's folder under runs/: shape/v<v>/x<sx>_y<sy>."""
    return f"{shape}/{velocity_tag(v)}/{realisation_tag(sx, sy)}"
