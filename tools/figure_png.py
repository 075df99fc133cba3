"""tools/figure_png.py: the figure and file plumbing tools/plot.py and tools/plot_study.py share.

new_figure() makes a matplotlib Figure on the Agg backend (matplotlib is imported on first use, so
a bad flag is reported without the 1 s import), png_bytes() encodes it in memory, write_atomic()
writes bytes under a temporary name and renames them into place. Each script turns an OSError
from write_atomic into its own one-line error.
"""
import io
import os


def new_figure(**kw):
    """a matplotlib Figure on the Agg backend"""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    return Figure(**kw)


def png_bytes(fig, dpi):
    """the figure as PNG bytes"""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def write_atomic(path, data, tmp):
    """data into path by way of the file tmp, renamed; on an OSError tmp is removed and it raised"""
    try:
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except OSError:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise
