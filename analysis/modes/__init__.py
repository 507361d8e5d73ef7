"""Chapter 5: unsupervised labelling of locomotion modes from knee gait cycles.

The chapter is one call: :func:`run` (``params``: the validated ``modes`` section) returns a
:class:`~analysis.modes.chapter.ModesResult` with ``metrics()`` (``results/ch5/metrics.json``) and
``figures()``; :func:`~analysis.modes.chapter.write_outputs` writes the hand-over files of Chapter 6.

``labels`` holds the hand-over contract with Chapter 6 (column names, reader,
writer); ``cycles`` segments trials and attaches manual labels; ``clustering``
runs HAC and k-medoids with the criteria for K; ``evaluation`` names clusters,
scores them and tests their features (per cycle, descriptive; per subject);
``diagnostics`` says where the labels disagree and how far subjects differ;
``mocap`` clusters the real public mocap; ``chapter`` runs it all; ``plots``
draws the figures; ``report`` builds the notebook's result sentences from the metrics.

``run`` and ``ModesResult`` are imported on first use, so that Chapter 6, which
needs only :mod:`analysis.modes.labels`, does not load the clustering and matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .chapter import ModesResult, run

__all__ = ["ModesResult", "run"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from . import chapter

        return getattr(chapter, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
