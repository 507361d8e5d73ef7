"""Convergence from the validation curve that training records (no extra training).

:func:`~analysis.coordination.training.fit_network` evaluates the validation RMSE every ``eval_every`` epochs
(and after the last) and keeps the best weights; the artefact's ``meta["history"]`` is the validation curve, one
row per evaluation (``epoch``, ``step``: optimiser steps so far, ``wall_s``, ``val_rmse_deg``, ``lr``; older
artefacts hold ``[epoch, val_rmse_deg]`` pairs, read with the epoch as the step). A model is **converged** when
the last :data:`TAIL_FRACTION` of its optimiser steps lowered the best validation RMSE reached before them by
less than :data:`MIN_GAIN` (relative); otherwise it is *still improving* (more steps would likely have lowered
it further). Without an evaluation before the tail the question has no answer (``None``). Training can stop on
this rule (``stop_when_converged``), so the stopping rule and the reported convergence are the same rule.

Examples
--------
>>> curve = [{"epoch": e, "step": 100 * e, "val_rmse_deg": 20.0 - e} for e in range(1, 16)]
>>> converged(curve), still_improving(curve)
(False, True)
>>> converged([[e, 6.0 if e > 5 else 10.0] for e in range(5, 80, 5)])
True
>>> converged([[5, 10.0], [10, 6.0], [15, 6.0], [20, 6.0], [25, 5.95]]) is None  # a one-evaluation tail
True
>>> converged([[1, 4.0]]) is None
True
>>> model_convergence({"history": [[e, 20.0 - e] for e in range(1, 16)], "best_epoch": 15})
{'best_epoch': 15, 'last_epoch': 15, 'steps': 15, 'still_improving': True, 'converged': False}
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

#: The final share of the optimiser steps that is checked for improvement.
TAIL_FRACTION = 0.2
#: The relative improvement of the best validation RMSE (over the tail) below which a model is converged.
MIN_GAIN = 0.02
#: The fewest evaluations the tail must hold for the rule to answer (one noisy evaluation is no evidence).
MIN_TAIL_EVALUATIONS = 3
#: The rule, in words (for tables and prose).
CRITERION = (
    f"converged: the last {TAIL_FRACTION:.0%} of the optimiser steps (at least {MIN_TAIL_EVALUATIONS} "
    f"validation evaluations) lowered the best validation RMSE by less than {MIN_GAIN:.0%}"
)


def val_curve(history: Sequence[Any]) -> list[dict[str, float]]:
    """The validation curve as ``[{epoch, step, wall_s, val_rmse_deg, lr}, ...]`` (pairs: epoch and RMSE only).

    Examples
    --------
    >>> val_curve([[5, 4.5], [10, 4.25]])
    [{'epoch': 5, 'step': 5, 'val_rmse_deg': 4.5}, {'epoch': 10, 'step': 10, 'val_rmse_deg': 4.25}]
    """
    out = []
    for row in history:
        if isinstance(row, Mapping):
            d = {"epoch": int(row["epoch"]), "step": int(row.get("step", row["epoch"]))}
            d.update({k: float(row[k]) for k in ("wall_s", "val_rmse_deg", "lr") if k in row})
        else:
            d = {"epoch": int(row[0]), "step": int(row[0]), "val_rmse_deg": float(row[1])}
        out.append(d)
    return out


def converged(
    history: Sequence[Any],
    *,
    tail_fraction: float = TAIL_FRACTION,
    min_gain: float = MIN_GAIN,
    min_tail_evaluations: int = MIN_TAIL_EVALUATIONS,
) -> bool | None:
    """Whether the last ``tail_fraction`` of the steps lowered the best RMSE by less than ``min_gain`` (relative).

    The tail is the evaluations after ``(1 - tail_fraction)`` of the last evaluation's step; None when no
    (finite) evaluation precedes the tail or fewer than ``min_tail_evaluations`` are in it.
    """
    pts = [(c["step"], c["val_rmse_deg"]) for c in val_curve(history) if np.isfinite(c["val_rmse_deg"])]
    if len(pts) < 2:
        return None
    cut = (1.0 - tail_fraction) * pts[-1][0]
    before = [v for s, v in pts if s <= cut + 1e-9]
    if not before or len(pts) - len(before) < min_tail_evaluations:
        return None
    best_before = min(before)
    return bool(best_before - min(v for _, v in pts) < min_gain * best_before)


def still_improving(history: Sequence[Any], **kw: float) -> bool | None:
    """The opposite of :func:`converged` (None stays None)."""
    c = converged(history, **kw)
    return None if c is None else not c


def model_convergence(meta: Mapping[str, Any]) -> dict[str, Any]:
    """``best_epoch``, ``last_epoch``, ``steps``, ``still_improving`` and ``converged`` of one trained model's meta.

    Models without a validation history (the linear baseline) give NaN epochs and ``None``.
    """
    curve = val_curve(meta.get("history") or [])
    if not curve:
        return {
            "best_epoch": float("nan"),
            "last_epoch": float("nan"),
            "steps": float("nan"),
            "still_improving": None,
            "converged": None,
        }
    c = converged(curve)
    return {
        "best_epoch": int(meta.get("best_epoch", curve[int(np.argmin([r["val_rmse_deg"] for r in curve]))]["epoch"])),
        "last_epoch": int(curve[-1]["epoch"]),
        "steps": int(curve[-1]["step"]),
        "still_improving": None if c is None else not c,
        "converged": c,
    }


def summarise_convergence(results: pd.DataFrame, *, model_keys: Sequence[str] = ("repeat",)) -> dict[str, Any]:
    """``{n_models, n_converged, n_still_improving, n_undetermined, best_epoch_is_last, criterion}`` over the models.

    One model per distinct ``model_keys`` (a repeat; plus the level in experiment 3); models without a
    validation history (NaN ``last_epoch``, the linear baseline) are not counted.

    Examples
    --------
    >>> t = pd.DataFrame({"repeat": [0, 0, 1, 2], "best_epoch": [10, 10, 5, 10], "last_epoch": [10, 10, 10, 10],
    ...                   "still_improving": [True, True, False, None]})
    >>> {k: v for k, v in summarise_convergence(t).items() if k != "criterion"}
    {'n_models': 3, 'n_converged': 1, 'n_still_improving': 1, 'n_undetermined': 1, 'best_epoch_is_last': 2}
    """
    cols = ["best_epoch", "last_epoch", "still_improving"]
    if results.empty or any(c not in results.columns for c in cols):
        models = pd.DataFrame(columns=cols)
    else:
        models = results.groupby(list(model_keys), sort=True)[cols].first()
        models = models[pd.to_numeric(models["last_epoch"], errors="coerce").notna()]
    known = [bool(v) for v in models["still_improving"] if isinstance(v, (bool, np.bool_))]
    return {
        "n_models": int(len(models)),
        "n_converged": int(len(known) - sum(known)),
        "n_still_improving": int(sum(known)),
        "n_undetermined": int(len(models) - len(known)),
        "best_epoch_is_last": int((models["best_epoch"].astype(float) == models["last_epoch"].astype(float)).sum()),
        "criterion": CRITERION,
    }
