"""Chapter 3: visual localisation for terrain awareness.

Modules
-------
regions
    Point-in-polygon region lookup from the course scene (:class:`RegionMap`).
data
    The course as the chapter reads it: the ingested recordings (:func:`~analysis.localization.data.load_course`);
    the raw formats are read by :mod:`analysis.io.course` in the ingest stage.
transitions
    Region transitions, one-to-one matching, temporal error, missed and spurious counts.
cnn
    The time-history classifier: a small 1D CNN over the last ``window`` estimates.
protocol
    Labels, folds within subject and map (no test trial in training), classifiers, per-trial measures.
study
    Aggregation per subject, condition summaries, statistics, anticipation.
diagnostics
    Descriptive evidence: accuracy per region piece, detection per transition type and per pair of pieces,
    repeatability of the estimate's spatial error between trials.
report
    The notebook's sentences and diagnostic tables, built from ``result.metrics()``.
chapter
    The entry point :func:`run` (parameters -> :class:`~analysis.localization.chapter.LocalizationResult`).
plots
    The chapter's figures.
"""

from typing import TYPE_CHECKING, Any

from .regions import OUTSIDE, REGION_LABELS, RegionMap
from .transitions import detect_transitions, match_transitions

if TYPE_CHECKING:
    from .chapter import LocalizationResult, run

__all__ = [
    "OUTSIDE",
    "REGION_LABELS",
    "LocalizationResult",
    "RegionMap",
    "detect_transitions",
    "match_transitions",
    "run",
]


def __getattr__(name: str) -> Any:
    # the entry point imports torch (the CNN): loaded on first use, not with the package
    if name in ("run", "LocalizationResult"):
        from . import chapter

        return getattr(chapter, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
