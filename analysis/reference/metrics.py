"""Reading this run's numbers from ``results/<chapter>/metrics.json``.

A path names a place in a metrics file's ``metrics`` mapping: keys separated by
dots, where ``*`` matches every key (or list index), ``{a,b}`` the keys listed and
``#i`` the i-th entry of a list or mapping. Each match carries its *bindings*
(the keys the wildcards took), so that two paths with the same wildcards can be
compared element by element.

Examples
--------
>>> m = {"rca": {"cnn": {"MAP1": 90.0, "MAP4": 96.0}, "inst": {"MAP1": 80.0, "MAP4": 91.0}}}
>>> [(b, v) for b, v in resolve(m, "rca.cnn.*")]
[(('MAP1',), 90.0), (('MAP4',), 96.0)]
>>> resolve(m, "rca.{cnn,inst}.#1")
[(('cnn', 'MAP4'), 96.0), (('inst', 'MAP4'), 91.0)]
>>> as_number({"mean": 4.2, "std": 0.3})
4.2
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..paths import RESULTS_DIR

_TOKEN = re.compile(r"\{[^}]*\}|[^.]+")


@dataclass(frozen=True)
class ChapterMetrics:
    """One chapter's metrics file, or why it is absent.

    Attributes
    ----------
    chapter
        Results folder name, e.g. ``ch4``.
    status
        ``"run"``, ``"not run"`` (no metrics file) or ``"unreadable"``.
    data_source, profile
        As the metrics file states them.
    metrics
        The file's ``metrics`` mapping.
    error
        Why an unreadable file could not be read.
    """

    chapter: str
    status: str
    data_source: str | None = None
    profile: str | None = None
    metrics: Mapping[str, Any] = field(default_factory=dict)
    error: str | None = None


def read_chapter(chapter: str, results_dir: Path = RESULTS_DIR) -> ChapterMetrics:
    """Read ``<results_dir>/<chapter>/metrics.json``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> read_chapter("ch9", pathlib.Path(tempfile.mkdtemp())).status
    'not run'
    """
    path = Path(results_dir) / chapter / "metrics.json"
    if not path.is_file():
        return ChapterMetrics(chapter, "not run")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(doc, dict) or not isinstance(doc.get("metrics"), dict):
            raise ValueError("expected an object with a `metrics` mapping")
    except (OSError, ValueError) as exc:
        return ChapterMetrics(chapter, "unreadable", error=f"{path}: {exc}")
    return ChapterMetrics(chapter, "run", doc.get("data_source"), doc.get("profile"), doc["metrics"])


def _tokens(path: str) -> list[str]:
    return _TOKEN.findall(path)


def _children(obj: Any, token: str) -> list[tuple[str | None, Any]]:
    """(binding, child) pairs; binding is None for a literal key."""
    items: list[tuple[str, Any]]
    if isinstance(obj, Mapping):
        items = [(str(k), v) for k, v in obj.items()]
    elif isinstance(obj, Sequence) and not isinstance(obj, str):
        items = [(str(i), v) for i, v in enumerate(obj)]
    else:
        return []
    lookup = dict(items)
    if token == "*":
        return items
    if token.startswith("{") and token.endswith("}"):
        keys = [k.strip() for k in token[1:-1].split(",")]
        return [(k, lookup[k]) for k in keys if k in lookup]
    if token.startswith("#") and token[1:].isdigit():
        i = int(token[1:])
        return [items[i]] if i < len(items) else []
    return [(None, lookup[token])] if token in lookup else []


def resolve(metrics: Any, path: str) -> list[tuple[tuple[str, ...], Any]]:
    """All matches of ``path`` in ``metrics`` as ``(bindings, value)`` pairs (empty when none)."""
    matches: list[tuple[tuple[str, ...], Any]] = [((), metrics)]
    for token in _tokens(path):
        nxt = []
        for bindings, obj in matches:
            for binding, child in _children(obj, token):
                nxt.append((bindings + ((binding,) if binding is not None else ()), child))
        matches = nxt
    return matches


def resolve_first(metrics: Any, paths: Sequence[str]) -> tuple[str | None, list[tuple[tuple[str, ...], Any]]]:
    """The first of ``paths`` that matches anything, and its matches."""
    for p in paths:
        found = resolve(metrics, p)
        if found:
            return p, found
    return None, []


def as_number(obj: Any, fields: Sequence[str] | None = None) -> float | None:
    """A number from a metric: a number itself, or a mapping's ``fields`` / ``mean`` / ``value`` entry.

    Booleans, strings, NaN and missing values give ``None``.
    """
    if isinstance(obj, Mapping):
        for key in (*(fields or ()), "mean", "value"):
            if key in obj:
                return as_number(obj[key])
        return None
    if isinstance(obj, bool) or not isinstance(obj, (int, float)):
        return None
    f = float(obj)
    return None if math.isnan(f) else f


def reduce_numbers(values: Sequence[float], how: str | None) -> float:
    """Combine several numbers: ``mean``, ``max``, ``min``, ``absmax`` (the largest magnitude)."""
    if how is None:
        if len(values) != 1:
            raise ValueError(f"{len(values)} values matched and no `reduce` is given")
        return values[0]
    if how == "mean":
        return sum(values) / len(values)
    if how == "max":
        return max(values)
    if how == "min":
        return min(values)
    if how == "absmax":
        return max(abs(v) for v in values)
    raise ValueError(f"unknown reduce {how!r}")
