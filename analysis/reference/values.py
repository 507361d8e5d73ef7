"""The dissertation's reported values (``dissertation_values.yaml``), loaded and validated.

Every number the dissertation reports that this study reproduces is typed in
exactly once, in ``analysis/reference/dissertation_values.yaml``, with its
chapter, section, table or figure, a verbatim quote of the text that carries it,
where this run's counterpart is read (a chapter's ``results/<chapter>/metrics.json``)
and the rule that decides whether the two agree (:mod:`analysis.reference.rules`).

Examples
--------
>>> values = load_reference_values()
>>> v = by_id(values)["ch5.r_ratio_peak_k"]
>>> (v.chapter, v.value, v.metric.chapter, v.rule.kind, v.kind)
(5, 3, 'ch5', 'argmax_equals', 'by_construction')
>>> len({v.id for v in values}) == len(values)
True
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..chapters import CHAPTERS

#: The data file, inside the package.
VALUES_FILE: Path = Path(__file__).with_name("dissertation_values.yaml")

#: Rule kinds :mod:`analysis.reference.rules` knows (the yaml is checked against this list).
RULE_KINDS: tuple[str, ...] = (
    "within_abs",
    "within_rel",
    "within_sd",
    "at_most",
    "at_least",
    "equals",
    "compare",
    "equivalent",
    "decreasing",
    "difference",
    "close_to_metric",
    "argmax_equals",
    "recall_within",
    "significant",
    "info",
)
#: What a reference value is, for the ledger (:mod:`analysis.reference.ledger`):
#:
#: ``finding``
#:     a result of the methods; counted as reproduced or not.
#: ``calibration``
#:     a property of the recordings that the synthetic cohort was built to match (or built from
#:     published data instead); shown as a calibrated input, never counted as reproduced.
#: ``by_construction``
#:     true because of how the data were generated; shown, not counted.
#: ``info``
#:     not judged (a design size, a per-transition value of another trial).
KINDS: tuple[str, ...] = ("finding", "calibration", "by_construction", "info")
REDUCERS: tuple[str, ...] = ("mean", "max", "min", "absmax")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Where(_Model):
    """Where a value stands in the dissertation: section, and table or figure."""

    section: str = Field(min_length=1)
    table: str | None = None
    figure: str | None = None

    def label(self) -> str:
        """``"4.3 Results, Table 4.3"``."""
        return ", ".join(x for x in (self.section, self.table, self.figure) if x)


class MetricSpec(_Model):
    """Where this run's value is read: ``results/<chapter>/metrics.json``, a path in its ``metrics``.

    Attributes
    ----------
    chapter
        Results folder (``ch3`` .. ``ch7``).
    path
        Candidate dotted paths, the first that resolves wins (``*``, ``{a,b}`` and ``#i`` allowed).
    reduce
        How several matches of a wildcard path combine into one number.
    field
        Candidate keys read from each matched mapping (e.g. a test result's mean difference).
    percent
        Show fractions (all values <= 1) as percentages.
    """

    chapter: str = Field(pattern=r"^ch[0-9]+$")
    path: list[str] = Field(min_length=1)
    reduce: Literal["mean", "max", "min", "absmax"] | None = None
    field: list[str] | None = None
    percent: bool = False

    @field_validator("path", mode="before")
    @classmethod
    def _listify(cls, v: Any) -> Any:
        return [v] if isinstance(v, str) else v

    @field_validator("chapter")
    @classmethod
    def _known_chapter(cls, v: str) -> str:
        keys = [c.results_key for c in CHAPTERS if c.number is not None]
        if v not in keys:
            raise ValueError(f"unknown results key {v!r}; the chapter table (analysis/chapters.py) has {keys}")
        return v


class Rule(_Model):
    """An agreement rule: ``kind`` and its settings (see :mod:`analysis.reference.rules`)."""

    kind: str
    why: str = Field(min_length=1)
    tolerance: float | None = Field(default=None, ge=0)
    op: Literal["<", ">"] | None = None
    other: list[str] | None = None
    alpha: float | None = Field(default=None, gt=0, lt=0.5)
    k: float | None = Field(default=None, gt=0)

    @field_validator("other", mode="before")
    @classmethod
    def _listify(cls, v: Any) -> Any:
        return [v] if isinstance(v, str) else v

    @model_validator(mode="after")
    def _check(self) -> Rule:
        if self.kind not in RULE_KINDS:
            raise ValueError(f"unknown rule kind {self.kind!r}; expected one of {RULE_KINDS}")
        needs = {
            "within_abs": ["tolerance"],
            "within_rel": ["tolerance"],
            "compare": ["op", "other"],
            "difference": ["other", "tolerance"],
            "close_to_metric": ["other", "tolerance"],
            "recall_within": ["tolerance"],
            "significant": ["op", "alpha"],
        }
        missing = [f for f in needs.get(self.kind, []) if getattr(self, f) is None]
        if missing:
            raise ValueError(f"rule {self.kind!r} needs {missing}")
        return self


class ReferenceValue(_Model):
    """One reported value of the dissertation (one row of the summary table)."""

    id: str = Field(pattern=r"^ch[0-9]+\.[a-z0-9_]+$")
    chapter: int = Field(ge=1, le=8)
    kind: Literal["finding", "calibration", "by_construction", "info"]
    basis: str | None = None
    quantity: str = Field(min_length=1)
    value: float | int | str | list[list[float | int]]
    sd: float | None = Field(default=None, ge=0)
    unit: str
    where: Where
    quote: str = Field(min_length=5)
    note: str | None = None
    derived: str | None = Field(default=None, pattern=r"^[0-9.]+( [-+] [0-9.]+)+$")
    also_quote: str | None = None
    metric: MetricSpec | None = None
    rule: Rule
    profiles: list[Literal["smoke", "default", "full"]] | None = None

    @model_validator(mode="after")
    def _check(self) -> ReferenceValue:
        if self.rule.kind != "info" and self.metric is None:
            raise ValueError("a value judged by a rule needs `metric`")
        if self.derived is not None:
            terms = self.derived.replace("- ", "-").replace("+ ", "").split()
            if not isinstance(self.value, (int, float)) or abs(sum(float(t) for t in terms) - self.value) > 1e-9:
                raise ValueError(f"`derived` ({self.derived}) does not give the value {self.value}")
            if self.also_quote is None:
                raise ValueError("a derived value quotes each of its terms (`quote` and `also_quote`)")
        if (self.kind == "info") != (self.rule.kind == "info"):
            raise ValueError("kind `info` and rule `info` go together (an info value is not judged)")
        if self.kind in ("calibration", "by_construction") and not (self.basis and self.basis.strip()):
            raise ValueError(f"a {self.kind} value needs `basis`: the generator code or test that builds it in")
        if self.rule.kind == "within_sd" and self.sd is None:
            raise ValueError("rule within_sd needs the dissertation's `sd`")
        if self.rule.kind in (
            "within_abs",
            "within_rel",
            "within_sd",
            "at_most",
            "at_least",
            "equals",
            "argmax_equals",
        ) and not isinstance(self.value, (int, float)):
            raise ValueError(f"rule {self.rule.kind!r} needs a numeric value")
        return self

    def display_value(self) -> str:
        """The reported value as text, with its SD and unit."""
        if isinstance(self.value, list):
            text = "; ".join(" ".join(str(x) for x in row) for row in self.value)
        else:
            text = str(self.value)
        if self.sd is not None:
            text += f" ± {self.sd}"
        if self.unit and not isinstance(self.value, str):
            text += f" {self.unit}" if self.unit != "%" else "%"
        return text


class ReferenceValuesError(ValueError):
    """The values file is malformed; the message names the file and the entry."""


def load_reference_values(path: str | Path = VALUES_FILE) -> list[ReferenceValue]:
    """Read and validate the dissertation's values.

    Parameters
    ----------
    path
        The YAML file (default: the package's ``dissertation_values.yaml``).

    Returns
    -------
    list of ReferenceValue
        In file order (chapter by chapter).

    Raises
    ------
    ReferenceValuesError
        Naming the file, the entry (index and id) and what is wrong.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> bad = pathlib.Path(tempfile.mkdtemp()) / "v.yaml"
    >>> _ = bad.write_text("values:\\n  - {id: ch5.x, chapter: 5, kind: finding}\\n")
    >>> load_reference_values(bad)
    Traceback (most recent call last):
    ...
    analysis.reference.values.ReferenceValuesError: ...v.yaml: values[0] (ch5.x): quantity: Field required
    """
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ReferenceValuesError(f"{path}: cannot read the dissertation's values: {exc}") from exc
    if not isinstance(raw, dict) or not isinstance(raw.get("values"), list):
        raise ReferenceValuesError(f"{path}: expected a mapping with a `values` list")
    out: list[ReferenceValue] = []
    for i, entry in enumerate(raw["values"]):
        ident = entry.get("id") if isinstance(entry, dict) else None
        try:
            out.append(ReferenceValue.model_validate(entry))
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(x) for x in err["loc"]) or "entry"
            raise ReferenceValuesError(f"{path}: values[{i}] ({ident}): {loc}: {err['msg']}") from exc
    ids = [v.id for v in out]
    dupes = sorted({x for x in ids if ids.count(x) > 1})
    if dupes:
        raise ReferenceValuesError(f"{path}: duplicate ids {dupes}")
    return out


def by_id(values: list[ReferenceValue]) -> dict[str, ReferenceValue]:
    """Values keyed by id."""
    return {v.id: v for v in values}


def normalise_text(text: str) -> str:
    """Join line-break hyphenation and collapse whitespace (for finding quotes in the OCR text).

    Examples
    --------
    >>> normalise_text("was de-\\n termined  for")
    'was determined for'
    """
    return re.sub(r"\s+", " ", re.sub(r"-\s*\n\s*", "", text)).strip()
