"""Comparing two runs' metrics: which values differ (the determinism check, without DVC).

``python -m analysis.summary diff RESULTS_A RESULTS_B`` lists every number that
differs between ``RESULTS_A/<chapter>/metrics.json`` and the same file under
``RESULTS_B`` (what ``dvc metrics diff`` shows for two revisions), and exits 1
when anything differs. Two runs with the same parameters should show nothing.

Examples
--------
>>> diff_values({"a": {"x": 1.0, "y": [1, 2]}, "t": "s"}, {"a": {"x": 1.5, "y": [1, 2]}, "t": "s"})
[('a.x', 1.0, 1.5)]
>>> diff_values({"a": 1}, {"b": 1})
[('a', 1, '<absent>'), ('b', '<absent>', 1)]
"""

from __future__ import annotations

import fnmatch
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

ABSENT = "<absent>"


def _flatten(obj: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(obj, Mapping):
        out: dict[str, Any] = {}
        for k, v in obj.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    if isinstance(obj, list) and any(isinstance(v, (Mapping, list)) for v in obj):
        out = {}
        for i, v in enumerate(obj):
            out.update(_flatten(v, f"{prefix}.{i}" if prefix else str(i)))
        return out
    return {prefix: obj}


def _same(a: Any, b: Any, rel_tol: float) -> bool:
    if (
        isinstance(a, (int, float))
        and isinstance(b, (int, float))
        and not isinstance(a, bool)
        and not isinstance(b, bool)
    ):
        return math.isclose(a, b, rel_tol=rel_tol, abs_tol=0.0) if rel_tol else a == b
    return a == b


def diff_values(a: Any, b: Any, *, rel_tol: float = 0.0) -> list[tuple[str, Any, Any]]:
    """``(path, value_a, value_b)`` for every leaf that differs (``rel_tol`` 0: exactly)."""
    fa, fb = _flatten(a), _flatten(b)
    out = []
    for key in sorted(set(fa) | set(fb)):
        va, vb = fa.get(key, ABSENT), fb.get(key, ABSENT)
        if not _same(va, vb, rel_tol):
            out.append((key, va, vb))
    return out


def is_known(chapter: str, key: str, known: Mapping[str, str] | None) -> bool:
    """Whether ``<chapter>.<key>`` (a key of metrics.json without its ``metrics.`` prefix) is a known
    nondeterministic metric: it matches a pattern (``*`` wildcards) or lies below one.

    Examples
    --------
    >>> known = {"ch5.timings_s": "wall clock", "ch5.dtw.*.total_s": "wall clock"}
    >>> [is_known("ch5", k, known) for k in ("timings_s.total", "dtw.dtw.total_s", "dtw.dtw.r_ratio", "chosen_k")]
    [True, True, False, False]
    """
    name = f"{chapter}.{key}"
    return any(fnmatch.fnmatchcase(name, pat) or fnmatch.fnmatchcase(name, pat + ".*") for pat in (known or {}))


def diff_results(
    results_a: Path, results_b: Path, *, rel_tol: float = 0.0, known: Mapping[str, str] | None = None
) -> dict[str, list[tuple[str, Any, Any]]]:
    """Per chapter (a folder with ``metrics.json`` in either tree), the values that differ.

    A chapter present in only one tree is reported as one difference ``("<file>", ...)``. Metrics
    matching ``known`` (``summary.nondeterministic``: pattern -> reason) are left out.
    """
    chapters = sorted({p.parent.name for root in (results_a, results_b) for p in Path(root).glob("*/metrics.json")})
    out = {}
    for ch in chapters:
        pa, pb = Path(results_a) / ch / "metrics.json", Path(results_b) / ch / "metrics.json"
        if not (pa.is_file() and pb.is_file()):
            out[ch] = [("<file>", str(pa) if pa.is_file() else ABSENT, str(pb) if pb.is_file() else ABSENT)]
            continue
        d = diff_values(json.loads(pa.read_text()), json.loads(pb.read_text()), rel_tol=rel_tol)
        d = [x for x in d if not is_known(ch, x[0].removeprefix("metrics."), known)]
        if d:
            out[ch] = d
    return out
