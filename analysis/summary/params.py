"""The parameter schema of the ``summary`` section of ``params.yaml``.

Read by the summary stage (``python -m analysis.summary build``).
Only this stage imports this module (``analysis.params.REGISTRY`` names it and
imports it when the section is validated), so editing it reruns only this stage.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from ..params_base import Section

__all__ = ["SummaryParams"]


class SummaryParams(Section):
    """Parameters of the summary stage (``python -m analysis.summary build``), the last stage.

    Attributes
    ----------
    reference_results
        Optional: the ``results/`` folder of a reference run (for example a longer profile's, kept
        outside the project), drawn beside this run in the report's first figure. The known
        differences themselves are not parameters: they are claims about the data, in
        ``analysis/reference/known_differences.yaml``.
    require_all_chapters
        ``check`` also fails when a chapter has not written its metrics yet.
    hide_code
        Render the chapter notebooks in the HTML report without their code cells.
    thumb_width_px
        Width of a figure in the report's gallery.
    software_packages
        Packages whose installed versions the report lists.
    nondeterministic
        ``<chapter>.<metric key prefix>`` (e.g. ``ch5.timings_s``) -> why those metrics differ between
        two runs with the same parameters (wall-clock times, latencies). The report lists them, and
        ``python -m analysis.summary diff --known`` leaves them out.
    """

    reference_results: str | None = None
    require_all_chapters: bool = False
    hide_code: bool = False
    thumb_width_px: int = Field(default=360, ge=100, le=1200)
    software_packages: list[str] = Field(default_factory=list)
    nondeterministic: dict[str, str] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _reasons(self) -> SummaryParams:
        # the ids are checked against the reference values by the summary stage itself
        # (importing them here would make every stage depend on them)
        if any(not reason.strip() for reason in self.nondeterministic.values()):
            raise ValueError("every entry of nondeterministic needs its reason")
        if any("." not in key for key in self.nondeterministic):
            raise ValueError("nondeterministic keys are <chapter>.<metric key prefix>, e.g. ch5.timings_s")
        return self
