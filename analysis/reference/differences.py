"""Known differences from the dissertation (``known_differences.yaml``): claims with a cause and evidence, checked.

A known difference says why one *finding* of the dissertation (a reference value of kind
``finding``) is not reproduced on a given profile. It is a claim, and the summary's check
(:func:`analysis.summary.ledger.problems`) tests it on every run:

``profiles``
    the profiles it applies to; on another profile the same disagreement is unexplained;
``observed``
    the range this run's value was observed in (``[low, high]``, in the unit the summary shows;
    for a comparison the number of its conditions that hold); a value outside it fails the check,
    so a difference that grows or shrinks is noticed;
``cause``
    the mechanism (not the symptom);
``evidence``
    what in this package demonstrates the cause: a metric (``ch4:default_model.still_improving``),
    a figure (``ch7/gain_sweep.png`` under ``figures/``) or a notebook section, each with what it
    ``shows``. An item ``issue: N`` (an open issue builds it) or ``todo: <experiment>`` (no issue yet) says
    that the experiment that would demonstrate the cause is not built yet: the difference is then
    reported as a hypothesis, not as explained.

When the finding agrees again, its entry is stale and the check fails until it is removed.

Examples
--------
>>> from analysis.reference import load_reference_values
>>> diffs = load_known_differences(values=load_reference_values())
>>> all(d.cause and d.evidence for d in diffs)
True
>>> KnownDifference.model_validate({"id": "ch7.lag_s", "profiles": ["default"], "observed": [0.2, 0.1],
...     "cause": "a cause long enough to read", "evidence": [{"issue": 20, "shows": "what it would show"}]})
Traceback (most recent call last):
...
pydantic_core._pydantic_core.ValidationError: 1 validation error for KnownDifference
...
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .values import ReferenceValue, ReferenceValuesError

#: The data file, inside the package.
DIFFERENCES_FILE: Path = Path(__file__).with_name("known_differences.yaml")

Profile = Literal["smoke", "default", "paper", "full"]


class Evidence(BaseModel):
    """One piece of evidence for a cause: exactly one of ``metric``, ``figure``, ``notebook``, ``issue``, ``todo``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    metric: str | None = Field(default=None, pattern=r"^ch[0-9]+:[^\s]+$")
    figure: str | None = Field(default=None, pattern=r"^[\w./-]+\.(png|svg)$")
    notebook: str | None = Field(default=None, pattern=r"^notebooks/[\w.-]+\.ipynb(#[\w-]+)?$")
    issue: int | None = Field(default=None, ge=1)
    todo: str | None = Field(default=None, min_length=10)
    shows: str = Field(min_length=10)

    @model_validator(mode="after")
    def _one(self) -> Evidence:
        given = [k for k in ("metric", "figure", "notebook", "issue", "todo") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                f"an evidence item names exactly one of metric, figure, notebook, issue, todo (got {given})"
            )
        return self

    @property
    def pending(self) -> bool:
        """The demonstrating experiment is not built yet (an ``issue`` or ``todo`` item)."""
        return self.issue is not None or self.todo is not None

    def label(self) -> str:
        """``metric ch4:default_model.still_improving`` and the like."""
        for k in ("metric", "figure", "notebook"):
            if getattr(self, k) is not None:
                return f"{k} {getattr(self, k)}"
        if self.issue is not None:
            return f"issue {self.issue} (not built yet)"
        return f"experiment not built yet ({self.todo})"


class KnownDifference(BaseModel):
    """A finding not reproduced on some profiles, with its observed range, cause and evidence."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str = Field(pattern=r"^ch[0-9]+\.[a-z0-9_]+$")
    profiles: list[Profile] = Field(min_length=1)
    observed: tuple[float, float] | None = None
    cause: str = Field(min_length=20)
    evidence: list[Evidence] = Field(min_length=1)

    @model_validator(mode="after")
    def _check(self) -> KnownDifference:
        if self.observed is not None and not self.observed[0] <= self.observed[1]:
            raise ValueError(f"observed range must be [low, high], got {list(self.observed)}")
        return self

    @property
    def demonstrated(self) -> bool:
        """Every piece of evidence is in the package (none waits for an issue)."""
        return not any(e.pending for e in self.evidence)

    def covers(self, profile: str) -> bool:
        return profile in self.profiles


def load_known_differences(
    path: str | Path = DIFFERENCES_FILE, *, values: Sequence[ReferenceValue]
) -> list[KnownDifference]:
    """Read and validate the known differences against the reference values.

    Raises
    ------
    ReferenceValuesError
        Naming the file and the entry: malformed, an unknown id, an id that is not a ``finding``
        (calibrated inputs and values true by construction are never counted, so they need no
        excuse), or an id listed twice.
    """
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ReferenceValuesError(f"{path}: cannot read the known differences: {exc}") from exc
    if not isinstance(raw, dict) or not isinstance(raw.get("differences", []), list):
        raise ReferenceValuesError(f"{path}: expected a mapping with a `differences` list")
    kinds = {v.id: v.kind for v in values}
    out: list[KnownDifference] = []
    for i, entry in enumerate(raw.get("differences") or []):
        ident = entry.get("id") if isinstance(entry, dict) else None
        try:
            d = KnownDifference.model_validate(entry)
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(x) for x in err["loc"]) or "entry"
            raise ReferenceValuesError(f"{path}: differences[{i}] ({ident}): {loc}: {err['msg']}") from exc
        if d.id not in kinds:
            raise ReferenceValuesError(f"{path}: differences[{i}]: {d.id!r} is not a reference value")
        if kinds[d.id] != "finding":
            raise ReferenceValuesError(
                f"{path}: differences[{i}]: {d.id!r} is a {kinds[d.id]} value, not a finding: it is never counted"
            )
        out.append(d)
    ids = [d.id for d in out]
    dupes = sorted({x for x in ids if ids.count(x) > 1})
    if dupes:
        raise ReferenceValuesError(f"{path}: ids listed twice {dupes}")
    return out
