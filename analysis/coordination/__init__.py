"""Chapter 4: the Coordinated Movement controller (LSTM joint prediction).

The chapter is one call: :func:`run` (``params``: the validated ``coordination`` section) returns a
:class:`~analysis.coordination.chapter.CoordinationResult` with ``metrics()`` (``results/ch4/metrics.json``)
and ``figures()``; it also saves the default model that the real-time controller (:mod:`analysis.realtime`)
loads. :mod:`analysis.coordination.model` holds the network, the scalers and that saved model artefact;
:mod:`~analysis.coordination.training` trains it (``fit_coordination_model``, the contract with Chapter 7) from
rolling windows (:mod:`~analysis.coordination.windows`). The experiments of section 4.2.7 are in
:mod:`~analysis.coordination.experiments`, :mod:`~analysis.coordination.chapter`,
:mod:`~analysis.coordination.search` (Ray Tune) and :mod:`~analysis.coordination.realmocap`, the figures in
:mod:`~analysis.coordination.plots`. The statistics (over held-out subjects, Holm families) are in
:mod:`~analysis.coordination.summary` and :mod:`~analysis.coordination.metrics`, the convergence evidence in
:mod:`~analysis.coordination.convergence`, the notebook's tables and sentences in
:mod:`~analysis.coordination.report`; see ``docs/coordination.md``.

``run`` and ``CoordinationResult`` are imported on first use, so that the real-time chapter, which needs only
:mod:`~analysis.coordination.model`, does not load the experiments, the statistics and matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .chapter import CoordinationResult, run

__all__ = ["CoordinationResult", "run"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from . import chapter

        return getattr(chapter, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
