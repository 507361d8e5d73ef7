"""The parameter schema of the ``ingest`` section of ``params.yaml``.

Read by the ingest stage (``python -m analysis.io.ingest``).
Only this stage imports this module (``analysis.params.REGISTRY`` names it and
imports it when the section is validated), so editing it reruns only this stage.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from ..params_base import Section

__all__ = ["SourceSpec", "IngestParams"]


class SourceSpec(Section):
    """One raw data source of the ingest stage.

    Attributes
    ----------
    layout
        How the source is organised: ``mvnx`` (Xsens MVN Analyze exports),
        ``lab`` (the lab's exported CSV tree), ``public_mocap`` (the BVH and
        ASF/AMC collections shipped in ``data/external/public_mocap``), ``course``
        (the localisation course of Chapter 3: ``trials.csv`` with ROS bags or logger
        CSVs of the Tango estimate and the Vicon truth, and each trial's scene;
        options ``source``, ``estimate_topic``, ``truth_topic``, ``max_gap_s`` of
        :func:`analysis.io.course.ingest_course`).
    root
        Folder of the source; relative paths are relative to the project root.
    data_source
        What every output derived from it is labelled: ``synthetic cohort``,
        ``real public mocap`` or ``user data`` (default: the layout's own).
    options
        Extra keyword arguments of the layout's Dataset class.
    """

    layout: Literal["mvnx", "lab", "public_mocap", "course"]
    root: str = Field(min_length=1)
    data_source: Literal["synthetic cohort", "real public mocap", "user data"] | None = None
    options: dict[str, Any] = Field(default_factory=dict)


class IngestParams(Section):
    """Parameters of the ingest stage (``python -m analysis.io.ingest``).

    Attributes
    ----------
    sources
        Source name -> :class:`SourceSpec`; each becomes ``data/interim/<name>/``.
    max_trials_per_source
        Keep at most this many trials per source, spread over its index
        (``null``: all); the smoke profile uses it to stay fast.
    on_error
        ``raise``: a file a reader rejects stops the stage; ``skip``: it is
        listed in the index with its error and left out.
    gap_factor
        A sampling interval longer than ``gap_factor`` x the nominal one counts as a gap in the QC table.
    """

    sources: dict[str, SourceSpec]
    max_trials_per_source: int | None = Field(default=None, ge=1)
    on_error: Literal["raise", "skip"] = "raise"
    gap_factor: float = Field(default=1.5, gt=1.0)
