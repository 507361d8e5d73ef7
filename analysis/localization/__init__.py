"""Chapter 3: visual localisation for terrain awareness.

Modules
-------
regions
    Point-in-polygon region lookup from the course scene (:class:`RegionMap`).
data
    Reading the course recordings (ROS bags or logger CSVs) onto one clock.
transitions
    Region transitions, one-to-one matching, temporal error, missed and spurious counts.
cnn
    The time-history classifier: a small 1D CNN over the last ``window`` estimates.
protocol
    Labels, folds within subject and map (no test trial in training), classifiers, per-trial measures.
study
    The whole chapter: aggregation per subject, condition summaries, statistics, anticipation.
plots
    The chapter's figures.
"""

from .regions import OUTSIDE, REGION_LABELS, RegionMap
from .transitions import detect_transitions, match_transitions

__all__ = ["OUTSIDE", "REGION_LABELS", "RegionMap", "detect_transitions", "match_transitions"]
