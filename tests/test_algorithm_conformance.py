"""The algorithm objects of the study follow one shape (tpcp / gaitmap style), checked for every one of them.

As gaitmap's ``tests/mixins/test_algorithm_mixin.py`` does for its algorithms:
``__init__`` only stores its parameters, unchanged and under their own names (no
work, no validation, no result yet); the action method returns ``self``; it sets
results whose names end in ``_``, and each of them is documented under the class
docstring's "Attributes"; running the action again on the same input gives the same
results (seeded); the parameters are not changed by the action.

A new algorithm class joins the study by adding one :class:`Case` to :data:`CASES`.
"""

from __future__ import annotations

import inspect
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from analysis.gait import CycleSegmenter
from analysis.localization.cnn import TimeHistoryClassifier
from analysis.modes.clustering import ClusterScan
from tests.gaitlike import gait_trial


@dataclass(frozen=True)
class Case:
    """One algorithm class, parameters to build it with, and how to run its action on small data."""

    cls: type
    params: dict[str, Any]
    action: str
    inputs: Callable[[], tuple[tuple, dict]]


def _kinematics():
    return (gait_trial(duration_s=10.0, seed=4).kinematics,), {}


def _cycles():
    rng = np.random.default_rng(0)
    centres = np.array([[0.0] * 8, [5.0] * 8, [10.0] * 8])
    return (np.concatenate([c + rng.normal(0, 0.3, (10, 8)) for c in centres]),), {}


def _windows():
    rng = np.random.default_rng(1)
    labels = np.repeat(["W", "R"], 30)
    windows = rng.normal(0, 1, (60, 6, 3)).astype(np.float32)
    windows[labels == "R"] += 2.0
    return (windows, labels), {}


CASES: tuple[Case, ...] = (
    Case(
        CycleSegmenter,
        {"min_prominence_deg": 12.0, "min_cycle_s": 0.45, "max_relative_deviation": None, "n_points": 51},
        "segment",
        _kinematics,
    ),
    Case(ClusterScan, {"k_values": (2, 3, 4), "algorithms": ("hac", "kmedoids"), "seed": 7}, "fit", _cycles),
    Case(
        TimeHistoryClassifier,
        {
            "classes": ("W", "R"),
            "window": 6,
            "channels": (4,),
            "hidden_size": 8,
            "epochs": 2,
            "batch_size": 16,
            "seed": 5,
            "device": "cpu",
            "n_threads": 1,
        },
        "fit",
        _windows,
    ),
)


def _ids(case: Case) -> str:
    return case.cls.__name__


def _init_parameter_names(cls: type) -> list[str]:
    sig = inspect.signature(cls.__init__)
    return [n for n, p in sig.parameters.items() if n != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


def _documented_attributes(cls: type) -> set[str]:
    doc = inspect.getdoc(cls) or ""
    m = re.search(r"^Attributes\n-+\n(.*?)(?:^\w[^\n]*\n-+\n|\Z)", doc, flags=re.S | re.M)
    if not m:
        return set()
    names: set[str] = set()
    for line in m.group(1).splitlines():
        if line and not line.startswith(" "):
            names.update(n.strip() for n in line.split(","))
    return names


def _results(obj: Any) -> dict[str, Any]:
    return {k: v for k, v in vars(obj).items() if k.endswith("_") and not k.startswith("_")}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if hasattr(a, "equals") and callable(a.equals):
        return bool(a.equals(b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
    if hasattr(a, "state_dict"):
        sa, sb = a.state_dict(), b.state_dict()
        return sa.keys() == sb.keys() and all(bool((sa[k] == sb[k]).all()) for k in sa)
    if isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b):
        return True
    return a == b


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_init_only_stores_its_parameters_unchanged(case):
    names = _init_parameter_names(case.cls)
    assert set(case.params) <= set(names), "the case passes parameters the class does not take"
    obj = case.cls(**case.params)
    for name in names:
        assert hasattr(obj, name), f"{case.cls.__name__}.__init__ does not store {name!r} under its own name"
    for name, value in case.params.items():
        assert getattr(obj, name) is value, f"{case.cls.__name__}.__init__ changed parameter {name!r}"
    assert not _results(obj), f"{case.cls.__name__}.__init__ computed results: {sorted(_results(obj))}"
    assert set(vars(obj)) - set(names) <= {k for k in vars(obj) if k.startswith("_")}, (
        "__init__ sets public attributes that are not parameters"
    )


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_action_returns_self_with_documented_results_and_keeps_the_parameters(case):
    obj = case.cls(**case.params)
    before = {n: getattr(obj, n) for n in _init_parameter_names(case.cls)}
    args, kwargs = case.inputs()
    out = getattr(obj, case.action)(*args, **kwargs)
    assert out is obj, f"{case.cls.__name__}.{case.action} must return self"
    results = _results(obj)
    assert results, f"{case.cls.__name__}.{case.action} set no result ending in '_'"
    documented = _documented_attributes(case.cls)
    undocumented = sorted(set(results) - documented)
    assert not undocumented, f"{case.cls.__name__}: results {undocumented} are not documented under Attributes"
    for name, value in before.items():
        assert getattr(obj, name) is value, f"{case.cls.__name__}.{case.action} changed parameter {name!r}"


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_action_is_deterministic_for_the_same_parameters_and_input(case):
    args, kwargs = case.inputs()
    a = getattr(case.cls(**case.params), case.action)(*args, **kwargs)
    b = getattr(case.cls(**case.params), case.action)(*args, **kwargs)
    ra, rb = _results(a), _results(b)
    assert ra.keys() == rb.keys()
    differ = [k for k in ra if not _same(ra[k], rb[k])]
    assert not differ, f"{case.cls.__name__}: results {differ} differ between two identical runs"


def test_the_conformance_check_catches_a_class_that_breaks_the_shape():
    class Bad:
        """A class that does work in __init__.

        Attributes
        ----------
        mean_
            A result.
        """

        def __init__(self, scale: float = 1.0):
            self.scale = float(scale) * 2  # changes its parameter
            self.mean_ = 0.0  # and computes a result

        def fit(self, x):
            self.other_ = 1  # undocumented
            return None  # and does not return self

    case = Case(Bad, {"scale": 3.0}, "fit", lambda: ((np.zeros(3),), {}))
    with pytest.raises(AssertionError):
        test_init_only_stores_its_parameters_unchanged(case)
    with pytest.raises(AssertionError):
        test_action_returns_self_with_documented_results_and_keeps_the_parameters(case)
