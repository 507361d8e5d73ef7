"""The validation curve of every model Chapter 4 trains: collected, tabulated, written as DVC plots.

:func:`~analysis.coordination.training.fit_network` records one row per validation evaluation in the artefact's
``meta["history"]`` (epoch, optimiser step, wall seconds, validation RMSE, learning rate). A :class:`CurveLog`
collects them by experiment and model (``on_model`` callbacks of
:func:`~analysis.coordination.experiments.run_repeats`), :meth:`CurveLog.frame` is the long table the notebook
plots, and :meth:`CurveLog.write` writes one CSV per model into ``results/ch4/val_curves/`` - the folder
``dvc.yaml`` declares as plots (x: ``step``, y: ``val_rmse_deg``), so ``dvc plots show`` draws every model's
curve and ``dvc plots diff`` compares them between runs. The files leave out the wall seconds (they differ from
run to run; the metrics' ``default_model.val_curve`` and :meth:`CurveLog.summary` keep them), so the files are
byte-identical for the same parameters.

Examples
--------
>>> log = CurveLog()
>>> log.add("exp1", "r0", {"history": [{"epoch": 1, "step": 10, "wall_s": 0.5, "val_rmse_deg": 9.0, "lr": 0.003}]})
>>> log.frame()[["experiment", "model", "step", "val_rmse_deg"]].to_dict("records")
[{'experiment': 'exp1', 'model': 'r0', 'step': 10, 'val_rmse_deg': 9.0}]
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from ..atomic import write_text_atomic
from .convergence import converged, val_curve

#: Columns of :meth:`CurveLog.frame` (and of each written CSV, less ``experiment`` and ``model``).
CURVE_COLUMNS: tuple[str, ...] = ("experiment", "model", "epoch", "step", "wall_s", "val_rmse_deg", "lr")
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


class CurveLog:
    """Validation curves by ``(experiment, model)``, in the order they were added."""

    def __init__(self) -> None:
        self.curves: dict[tuple[str, str], list[dict[str, float]]] = {}

    def add(self, experiment: str, model: str, meta: Mapping[str, Any]) -> None:
        """Record the curve of one trained model (its artefact's ``meta``); a model without one is skipped."""
        for name in (experiment, model):
            if not _NAME.match(name):
                raise ValueError(f"curve names may hold letters, digits, '_', '.', '-' only: {name!r}")
        curve = val_curve(meta.get("history") or [])
        if curve:
            self.curves[(experiment, model)] = curve

    def recorder(self, experiment: str, then: Callable[[int, Any, Any], None] | None = None) -> Callable:
        """An ``on_model(repeat, artefact, split)`` that records the curve as model ``r<repeat>``, then calls ``then``."""

        def on_model(r: int, art: Any, split: Any) -> None:
            self.add(experiment, f"r{r}", art.meta)
            if then is not None:
                then(r, art, split)

        return on_model

    def frame(self) -> pd.DataFrame:
        """One row per evaluation: :data:`CURVE_COLUMNS` (``wall_s``/``lr`` NaN where not recorded)."""
        rows = [{"experiment": e, "model": m, **row} for (e, m), curve in self.curves.items() for row in curve]
        return pd.DataFrame(rows).reindex(columns=list(CURVE_COLUMNS))

    def summary(self) -> pd.DataFrame:
        """Per model: evaluations, steps, wall seconds, best and last RMSE, and whether it converged."""
        rows = []
        for (e, m), curve in self.curves.items():
            v = [c["val_rmse_deg"] for c in curve]
            rows.append(
                {
                    "experiment": e,
                    "model": m,
                    "evaluations": len(curve),
                    "steps": curve[-1]["step"],
                    "wall_s": curve[-1].get("wall_s", float("nan")),
                    "best_val_rmse_deg": min(v),
                    "last_val_rmse_deg": v[-1],
                    "converged": converged(curve),
                }
            )
        return pd.DataFrame(rows)

    def write(self, folder: str | Path) -> list[Path]:
        """One CSV per model, ``<folder>/<experiment>__<model>.csv``, without the wall seconds (earlier files removed)."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for old in folder.glob("*.csv"):
            old.unlink()
        frame = self.frame()
        out = []
        for (e, m), g in frame.groupby(["experiment", "model"], sort=False):
            path = folder / f"{e}__{m}.csv"
            body = g.drop(columns=["experiment", "model", "wall_s"]).to_csv(
                index=False, float_format="%.6g", lineterminator="\n"
            )
            write_text_atomic(path, body)
            out.append(path)
        return out
