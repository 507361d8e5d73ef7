"""The reproduction ledger: which findings this run reproduces, which differ for a stated cause, and what is built in.

Every row of the summary table (:mod:`analysis.summary.table`) gets a *status* from its
reference value's kind (``analysis/reference/dissertation_values.yaml``), its verdict, and the
known differences (``analysis/reference/known_differences.yaml``,
:mod:`analysis.reference.differences`):

===========================  ==============================================================
``reproduced``               a finding whose rule holds
``known difference``         a finding that differs, covered by an entry for this profile,
                             inside the entry's observed range, whose evidence is all in the package
``hypothesised difference``  the same, but the experiment that would demonstrate the cause
                             is not built yet (an ``issue`` evidence item)
``unexplained``              a finding that differs without an entry for this profile
``out of range``             a known difference whose value left its observed range
``stale``                    a finding that agrees but still has an entry for this profile
``not compared``             a finding the chapter skipped or compares on other profiles only
``missing`` / ``not run``    the chapter lacks the value / has not run
``calibrated input``         a property of the data the cohort was built to match
``by construction``          true because of how the data were generated
``info``                     shown for reference
===========================  ==============================================================

:func:`problems` lists what makes ``python -m analysis.summary check`` fail: unexplained,
out-of-range and stale rows, a known difference for another profile, evidence that does not
resolve (a metric path absent from the chapter's metrics, a figure file absent), results written
on another profile than the one checked, and missing values.

Examples
--------
>>> from analysis.reference.rules import Verdict
>>> from analysis.reference import load_reference_values, by_id
>>> from analysis.summary.table import Row
>>> ref = by_id(load_reference_values())["ch7.lag_s"]
>>> row = Row(ref, Verdict("no", 0.14, "0.14 s", "x"), "synthetic cohort", "default")
>>> status_of(row, None, "default")
'unexplained'
>>> from analysis.reference.differences import KnownDifference
>>> d = KnownDifference(id="ch7.lag_s", profiles=["default"], observed=(0.1, 0.2), cause="the simulated PD loop lags",
...     evidence=[{"figure": "ch7/gain_sweep.png", "shows": "lag falls with stiffness"}])
>>> status_of(row, d, "default"), status_of(row, d, "full")
('known difference', 'unexplained')
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..reference.differences import KnownDifference
from ..reference.metrics import read_chapter, resolve_first
from .table import Row

#: Status of a row, in the order the report lists them.
STATUSES: tuple[str, ...] = (
    "reproduced",
    "known difference",
    "hypothesised difference",
    "unexplained",
    "out of range",
    "stale",
    "not compared",
    "missing",
    "not run",
    "calibrated input",
    "by construction",
    "info",
)
#: Statuses of findings that count as "not reproduced".
NOT_REPRODUCED: tuple[str, ...] = ("known difference", "hypothesised difference", "unexplained", "out of range")


def in_range(value: float | None, diff: KnownDifference) -> bool:
    """Whether ``value`` lies in the difference's observed range (no range or no value: True)."""
    if diff.observed is None or value is None:
        return True
    return diff.observed[0] <= value <= diff.observed[1]


def status_of(row: Row, diff: KnownDifference | None, profile: str) -> str:
    """The ledger status of one row (see the module docstring)."""
    kind = row.ref.kind
    if kind == "calibration":
        return "calibrated input"
    if kind == "by_construction":
        return "by construction"
    if kind == "info":
        return "info"
    agrees = row.agrees
    if agrees == "n/a":
        return "not compared"
    if agrees in ("missing", "not run"):
        return agrees
    covered = diff is not None and diff.covers(profile)
    if agrees == "yes":
        return "stale" if covered else "reproduced"
    if not covered:
        return "unexplained"
    if not in_range(row.verdict.run_value, diff):
        return "out of range"
    return "known difference" if diff.demonstrated else "hypothesised difference"


@dataclass(frozen=True)
class LedgerRow:
    """A summary row with its status and known difference (if any)."""

    row: Row
    status: str
    difference: KnownDifference | None


@dataclass(frozen=True)
class Ledger:
    """The ledger of one run: rows with statuses, the profile and the data sources."""

    rows: tuple[LedgerRow, ...]
    profile: str
    data_source: str

    def by_status(self, *statuses: str) -> list[LedgerRow]:
        return [r for r in self.rows if r.status in statuses]

    def counts(self) -> dict[str, int]:
        """How many rows have each status, and the headline's F (reproduced) and N (findings judged)."""
        c = Counter(r.status for r in self.rows)
        out = {s.replace(" ", "_"): int(c[s]) for s in STATUSES}
        out["n_findings"] = sum(1 for r in self.rows if r.row.ref.kind == "finding")
        out["n_findings_judged"] = out["reproduced"] + out["stale"] + sum(c[s] for s in NOT_REPRODUCED)
        out["n_reproduced"] = out["reproduced"] + out["stale"]
        return out

    def headline(self) -> str:
        """``F of N findings reproduced on the <profile> profile with <data source>`` (N: findings judged)."""
        c = self.counts()
        extra = []
        if c["not_compared"]:
            extra.append(f"{c['not_compared']} not compared on this profile")
        if c["missing"] or c["not_run"]:
            extra.append(f"{c['missing'] + c['not_run']} missing or not run")
        tail = f" ({'; '.join(extra)})" if extra else ""
        return (
            f"{c['n_reproduced']} of {c['n_findings_judged']} findings reproduced on the {self.profile} profile "
            f"with {self.data_source}{tail}."
        )

    def sub_headline(self) -> str:
        """The known differences, hypotheses, unexplained, calibrated inputs and built-in values, counted."""
        c = self.counts()
        return (
            f"Not reproduced: {c['known_difference']} known differences with a demonstrated cause, "
            f"{c['hypothesised_difference']} with a cause not yet demonstrated, {c['unexplained']} unexplained, "
            f"{c['out_of_range']} outside their observed range. Not counted: {c['calibrated_input']} calibrated "
            f"inputs, {c['by_construction']} true by construction, {c['info']} for information."
        )


def build_ledger(
    rows: Sequence[Row], differences: Sequence[KnownDifference], *, profile: str, data_source: str | None = None
) -> Ledger:
    """Give each row its status (``differences``: the known differences, all profiles)."""
    by_id = {d.id: d for d in differences}
    out = tuple(LedgerRow(r, status_of(r, by_id.get(r.ref.id), profile), by_id.get(r.ref.id)) for r in rows)
    if data_source is None:
        # the cohort the chapters run on first, then the data of the reality checks
        parts = sorted(
            {p.strip() for r in rows if r.data_source != "-" for p in r.data_source.split(" + ")},
            key=lambda x: (x != "synthetic cohort", x),
        )
        data_source = " + ".join(parts) or "no data yet"
    return Ledger(out, profile, data_source)


def evidence_problems(
    differences: Sequence[KnownDifference], *, profile: str, results_dir: Path, figures_dir: Path, project_dir: Path
) -> list[str]:
    """Evidence of the known differences for ``profile`` that does not resolve in this run's outputs."""
    out = []
    cache: dict[str, Mapping] = {}
    for d in differences:
        if not d.covers(profile):
            continue
        for e in d.evidence:
            if e.metric is not None:
                chapter, path = e.metric.split(":", 1)
                if chapter not in cache:
                    ch = read_chapter(chapter, results_dir)
                    cache[chapter] = ch.metrics if ch.status == "run" else {}
                found, _ = resolve_first(cache[chapter], [path])
                if found is None:
                    out.append(f"{d.id}: evidence metric {e.metric} is not in results/{chapter}/metrics.json")
            elif e.figure is not None and not (figures_dir / e.figure).is_file():
                out.append(f"{d.id}: evidence figure figures/{e.figure} does not exist")
            elif e.notebook is not None and not (project_dir / e.notebook.split("#")[0]).is_file():
                out.append(f"{d.id}: evidence notebook {e.notebook} does not exist")
    return out


def problems(
    ledger: Ledger,
    differences: Sequence[KnownDifference],
    *,
    require_all: bool = False,
    results_dir: Path | None = None,
    figures_dir: Path | None = None,
    project_dir: Path | None = None,
) -> list[str]:
    """Everything that makes ``python -m analysis.summary check`` fail, one message each."""
    out = []
    profile = ledger.profile
    for lr in ledger.rows:
        r, d = lr.row, lr.difference
        head = f"{r.ref.id}: dissertation {r.ref.display_value()}, this run {r.verdict.run_text}"
        if r.profile not in ("-", profile):
            out.append(
                f"{head}: results/{r.ref.metric.chapter} were written on the {r.profile} profile, checked as {profile}"
            )
        if lr.status == "unexplained":
            if d is not None:
                out.append(
                    f"{head}: the known difference covers the {'/'.join(d.profiles)} profile(s), not {profile} "
                    f"(wrong profile)"
                )
            else:
                out.append(f"{head}: differs without a known difference ({r.verdict.detail})")
        elif lr.status == "out of range":
            out.append(
                f"{head}: value {r.verdict.run_value:.4g} left the known difference's observed range "
                f"[{d.observed[0]:g}, {d.observed[1]:g}]"
            )
        elif lr.status == "stale":
            out.append(f"{head}: agrees now; its known difference for {profile} is stale (remove it)")
        elif lr.status == "missing" or (require_all and lr.status == "not run"):
            out.append(f"{head}: {lr.status} ({r.verdict.detail})")
    if results_dir is not None and figures_dir is not None and project_dir is not None:
        out += evidence_problems(
            differences, profile=profile, results_dir=results_dir, figures_dir=figures_dir, project_dir=project_dir
        )
    return out


def ledger_metrics(ledger: Ledger) -> dict:
    """The ledger's part of the summary's metrics (deterministic)."""
    return {
        "ledger": ledger.counts(),
        "headline": ledger.headline(),
        "status": {lr.row.ref.id: lr.status for lr in ledger.rows},
    }
