"""Writing a figure: every plot of the analysis ends here.

Each file goes through dragcore.files.atomic_path (a killed write leaves no half image that looks
finished), in the order given (make's target, the png, last), and the figure is closed after.
"""
from dragcore.files import atomic_path


def save_figure(fig, paths, dpi=120, bbox_inches=None):
    """Save `fig` to `paths` (one path or several, written in that order) and close it."""
    import matplotlib.pyplot as plt     # the caller chose the backend (Agg) before making fig
    for path in [paths] if isinstance(paths, str) else paths:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi, bbox_inches=bbox_inches)
    plt.close(fig)
