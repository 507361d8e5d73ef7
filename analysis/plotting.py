"""One figure style for the whole study, and the only way figures are written.

Importing this module selects matplotlib's non-interactive Agg backend, so
notebooks and tests run headless. :func:`save_figure` writes PNG and PDF under
``figures/`` atomically and stamps the data source on the figure.

Examples
--------
>>> import tempfile, pathlib
>>> fig, ax = new_figure()
>>> _ = ax.plot([0, 1], [0, 1])
>>> out = save_figure(fig, "demo/line", data_source="synthetic cohort", root=pathlib.Path(tempfile.mkdtemp()))
>>> sorted(p.suffix for p in out)
['.pdf', '.png']
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from .atomic import atomic_path  # noqa: E402
from .paths import FIGURES_DIR  # noqa: E402

#: Colour-blind-safe palette (Okabe & Ito 2008), in the order series use it.
PALETTE: tuple[str, ...] = ("#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9", "#F0E442", "#000000")

#: Single-column and double-column widths in inches (thesis page, 6.5 in text width).
WIDTH_SINGLE_IN = 3.25
WIDTH_DOUBLE_IN = 6.5

STYLE: dict[str, object] = {
    "figure.dpi": 100,
    "savefig.dpi": 200,
    "savefig.bbox": "tight",
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.4,
    "axes.prop_cycle": matplotlib.cycler(color=list(PALETTE)),
    "pdf.fonttype": 42,
    "svg.hashsalt": "prosthesis-study",
    "path.simplify": True,
}


# Fixed metadata so that re-running a notebook rewrites byte-identical PDFs.
_METADATA: dict[str, dict] = {
    "png": {"Software": "prosthesis-study"},
    "pdf": {"Creator": "prosthesis-study", "CreationDate": None},
}


def apply_style() -> None:
    """Set the study's rcParams (called on import; call again after ``plt.rcdefaults()``)."""
    plt.rcParams.update(STYLE)


apply_style()


def new_figure(nrows: int = 1, ncols: int = 1, *, width_in: float = WIDTH_DOUBLE_IN, aspect: float = 0.6, **kwargs):
    """A figure in the study's style; ``aspect`` is height / width."""
    fig, axes = plt.subplots(nrows, ncols, figsize=(width_in, width_in * aspect), layout="constrained", **kwargs)
    return fig, axes


def save_figure(
    fig,
    name: str,
    *,
    data_source: str | None = None,
    formats: Sequence[str] = ("png", "pdf"),
    root: Path = FIGURES_DIR,
    close: bool = True,
) -> list[Path]:
    """Write ``fig`` to ``<root>/<name>.<fmt>`` for each format, atomically.

    Parameters
    ----------
    fig
        A matplotlib figure.
    name
        Path below ``figures/`` without extension, e.g. ``"methods/tost_illustration"``.
    data_source
        Printed in the lower right corner (``"data: ..."``) so a figure never
        travels without saying which data it came from.
    formats
        File formats; PNG for reports, PDF for the thesis.
    root
        Base folder (tests use a temporary one).
    close
        Close the figure afterwards (notebooks display it first).
    """
    if Path(name).suffix:
        raise ValueError(f"figure name {name!r} must not have an extension; formats are {tuple(formats)}")
    if data_source:
        # below the axes: bbox_inches="tight" grows the canvas instead of overlapping labels
        fig.text(0.995, -0.04, f"data: {data_source}", ha="right", va="top", fontsize=6, color="0.45", zorder=10)
    written = []
    for fmt in formats:
        target = root / f"{name}.{fmt}"
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format=fmt, metadata=_METADATA.get(fmt))
        written.append(target)
    if close:
        plt.close(fig)
    return written
