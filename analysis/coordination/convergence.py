"""Convergence evidence from the validation history that training already records (no extra training).

:func:`~analysis.coordination.training.fit_network` evaluates the validation RMSE every ``eval_every`` epochs
(and after the last) and keeps the best weights; the artefact's ``meta["history"]`` is the list of
``[epoch, val_rmse_deg]`` of those evaluations. A model is *still improving* when the last
:data:`TAIL_FRACTION` of its evaluations lowered the best validation RMSE of the evaluations before them by at
least :data:`MIN_GAIN` (relative): more epochs would likely have lowered it further. With fewer than two
evaluations the question has no answer (``None``).

Examples
--------
>>> still_improving([[5, 10.0], [10, 8.0], [15, 7.0], [20, 6.0], [25, 5.0]])
True
>>> still_improving([[5, 10.0], [10, 6.0], [15, 6.0], [20, 6.0], [25, 5.95]])
False
>>> still_improving([[1, 4.0]]) is None
True
>>> model_convergence({"history": [[5, 9.0], [10, 8.0]], "best_epoch": 10})
{'best_epoch': 10, 'last_epoch': 10, 'still_improving': True}
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

#: The final share of the evaluations that is checked for improvement.
TAIL_FRACTION = 0.2
#: The relative improvement of the best validation RMSE (over the tail) that counts as still improving.
MIN_GAIN = 0.02
#: The rule, in words (for tables and prose).
CRITERION = (
    f"the last {TAIL_FRACTION:.0%} of the validation evaluations lowered the best validation RMSE "
    f"by at least {MIN_GAIN:.0%}"
)


def val_curve(history: Sequence[Sequence[float]]) -> list[dict[str, float]]:
    """``[{epoch, val_rmse_deg}, ...]`` of a training history (``[[epoch, val_rmse_deg], ...]``).

    Examples
    --------
    >>> val_curve([[5, 4.5], [10, 4.25]])
    [{'epoch': 5, 'val_rmse_deg': 4.5}, {'epoch': 10, 'val_rmse_deg': 4.25}]
    """
    return [{"epoch": int(e), "val_rmse_deg": float(v)} for e, v in history]


def still_improving(
    history: Sequence[Sequence[float]], *, tail_fraction: float = TAIL_FRACTION, min_gain: float = MIN_GAIN
) -> bool | None:
    """Whether the last ``tail_fraction`` of the evaluations lowered the best RMSE by >= ``min_gain`` (relative).

    The tail is ``ceil(tail_fraction * K)`` of the ``K`` evaluations (at least one); None when ``K < 2``.
    """
    rmse = [float(v) for _, v in history if np.isfinite(v)]
    k = len(rmse)
    if k < 2:
        return None
    tail = min(k - 1, max(1, math.ceil(round(tail_fraction * k, 9))))
    best_before = min(rmse[: k - tail])
    best = min(rmse)
    return bool(best_before - best >= min_gain * best_before)


def model_convergence(meta: Mapping[str, Any]) -> dict[str, Any]:
    """``best_epoch``, ``last_epoch`` (the last evaluation) and ``still_improving`` of one trained model's meta.

    Models without a validation history (the linear baseline) give NaN epochs and ``None``.
    """
    history = list(meta.get("history") or [])
    if not history:
        return {"best_epoch": float("nan"), "last_epoch": float("nan"), "still_improving": None}
    return {
        "best_epoch": int(meta.get("best_epoch", history[int(np.argmin([v for _, v in history]))][0])),
        "last_epoch": int(history[-1][0]),
        "still_improving": still_improving(history),
    }


def summarise_convergence(results: pd.DataFrame, *, model_keys: Sequence[str] = ("repeat",)) -> dict[str, Any]:
    """``{n_models, n_still_improving, n_undetermined, best_epoch_is_last, criterion}`` over a results table's models.

    One model per distinct ``model_keys`` (a repeat; plus the level in experiment 3); models without a
    validation history (NaN ``last_epoch``, the linear baseline) are not counted.

    Examples
    --------
    >>> t = pd.DataFrame({"repeat": [0, 0, 1, 2], "best_epoch": [10, 10, 5, 10], "last_epoch": [10, 10, 10, 10],
    ...                   "still_improving": [True, True, False, None]})
    >>> {k: v for k, v in summarise_convergence(t).items() if k != "criterion"}
    {'n_models': 3, 'n_still_improving': 1, 'n_undetermined': 1, 'best_epoch_is_last': 2}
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
        "n_still_improving": int(sum(known)),
        "n_undetermined": int(len(models) - len(known)),
        "best_epoch_is_last": int((models["best_epoch"].astype(float) == models["last_epoch"].astype(float)).sum()),
        "criterion": CRITERION,
    }
