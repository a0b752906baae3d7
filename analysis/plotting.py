"""Every figure's two shared pieces: how a shape is drawn (one colour, one marker and one name per
shape, whatever the figure) and how a figure is written.

Each file goes through dragcore.files.atomic_path (a killed write leaves no half image that looks
finished), in the order given (make's target, the png, last), and the figure is closed after.
"""
from dragcore.files import atomic_path
from dragcore.names import parse_shape_name

# a shape's marker by its D_f, its colour by its R_r (the sphere black): the paper's two parameters
MARKERS = {None: "o", 2.2: "s", 2.4: "^", 2.6: "D"}


def label(df, rr):
    """A shape as the paper names it: (D_f, R_r), or the sphere."""
    return "sphere" if rr == 0 else f"D_f {df:g}, R_r {rr:g}"


RR_SCALE = 0.2   # the paper grid's roughest R_r: viridis from dark (R_r -> 0) to light (0.2 and above)


def colour(rr, rrs=None):
    """R_r's colour, fixed by R_r alone (viridis over 0 < R_r <= RR_SCALE; the sphere black), so a
    shape has one colour in every figure whatever else it draws (`rrs`, the other roughnesses
    drawn, is not needed: kept for the callers that pass it)."""
    if rr == 0:
        return "black"
    import matplotlib.pyplot as plt
    return plt.get_cmap("viridis")(0.15 + 0.7 * min(rr / RR_SCALE, 1.0))


def shape_style(name, names=None):
    """matplotlib keywords (color, marker, label) of the shape `name` (a grid name, dragcore.names),
    the same in every figure (`names`, the shapes drawn with it, does not change it)."""
    df, rr, _ = parse_shape_name(name)
    return {"color": colour(rr), "marker": MARKERS.get(df, "o"), "label": label(df, rr)}


def save_figure(fig, paths, dpi=120, bbox_inches=None):
    """Save `fig` to `paths` (one path or several, written in that order) and close it."""
    import matplotlib.pyplot as plt  # the caller chose the backend (Agg) before making fig
    for path in [paths] if isinstance(paths, str) else paths:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi, bbox_inches=bbox_inches)
    plt.close(fig)
