"""One way to draw a figure: matplotlib's object API on an Agg canvas (no pyplot state, so it is safe in worker
processes and never opens a window), written as PNG. Every figure of aarb-gym is drawn through it; matplotlib
is imported at the first figure, not with the package."""

from __future__ import annotations

import io
import math
import os
from pathlib import Path

import numpy as np


def new_figure(width_in: float, height_in: float, layout: str | None = None):
    """An empty ``matplotlib.figure.Figure`` of ``width_in`` x ``height_in`` inches on an Agg canvas."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width_in, height_in), layout=layout)
    FigureCanvasAgg(figure)
    return figure


def grid(n: int, width_in: float = 5.5, height_in: float = 4.2, max_cols: int = 3):
    """A figure of ``n`` panels, at most ``max_cols`` a row, each ``width_in`` x ``height_in`` inches (plus 0.6 in
    for a title); returns (figure, the n visible axes)."""
    cols = max(1, min(max_cols, n))
    rows = max(1, math.ceil(n / cols))
    figure = new_figure(width_in * cols, height_in * rows + 0.6)
    axes = np.atleast_1d(figure.subplots(rows, cols, squeeze=False)).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    return figure, axes[:max(n, 1)]


def png_bytes(figure, dpi: int = 90) -> bytes:
    """The figure as PNG bytes at ``dpi`` dots per inch."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def save_png(figure, path: str | os.PathLike, dpi: int = 90) -> Path:
    """Write the figure to ``path`` as PNG, atomically (a reader sees the old file or the new one, never half);
    returns the path."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(png_bytes(figure, dpi))
    os.replace(tmp, path)
    return path
