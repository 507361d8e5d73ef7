"""Experiment 6: the hyperparameter search (Table 4.1), random plus grid, through Ray Tune.

One grid parameter takes all its values (``tune.grid_search``); the others are drawn at
random (choices, or log-uniform for the learning rate and the noise SD) ``num_samples``
times per grid point, with a seeded search algorithm. Each setting is trained on
``repeats_per_setting`` leave-subjects-out repeats; the selection metric is the mean
validation RMSE (the test RMSE is recorded, never used to select).

Ray runs locally (``ray.init(num_cpus=...)``) unless ``RAY_ADDRESS`` is set, in which
case the same code attaches to that cluster (its workers import this package as
:func:`~analysis.coordination.cluster.runtime_env` says). Every trial reports the cluster it
ran on (column ``cluster``: the GCS address of that cluster, or ``local`` when ``RAY_ADDRESS``
is unset and the trials ran on a local Ray instance). Results are written to a temporary folder and returned
as a table.

Examples
--------
>>> space = tune_space({"window": [5, 10], "learning_rate": [1e-4, 1e-2], "hidden_size": [8, 16]}, "window")
>>> sorted(space), type(space["learning_rate"]).__name__
(['hidden_size', 'learning_rate', 'window'], 'Float')
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from .cluster import cluster_address, connected_cluster, ray_init_kwargs
from .experiments import Cohort, run_repeats

#: Parameters drawn log-uniformly from ``[low, high]``.
LOG_UNIFORM: tuple[str, ...] = ("learning_rate", "noise_std")
#: The result columns of :func:`run_search` after the searched parameters (``cluster``: where the trial ran).
RESULT_COLUMNS: tuple[str, ...] = ("val_rmse_deg", "test_rmse_deg", "seconds", "cluster")
#: ``cluster`` of a trial run on a local Ray instance that :func:`run_search` started itself.
LOCAL_CLUSTER = "local"


def tune_space(space: Mapping[str, Sequence[float | int]], grid_parameter: str | None) -> dict[str, Any]:
    """The Ray Tune search space of a ``search.space`` mapping (see the module docstring)."""
    from ray import tune

    out: dict[str, Any] = {}
    for k, v in space.items():
        if k == grid_parameter:
            out[k] = tune.grid_search(list(v))
        elif k in LOG_UNIFORM:
            lo, hi = float(v[0]), float(v[1])
            out[k] = tune.loguniform(lo, hi) if hi > lo else lo
        else:
            out[k] = tune.choice(list(v))
    return out


def _trainable(
    config: dict[str, Any], *, cohort: Cohort, base: dict[str, Any], repeats: int, seed: int, val_fraction: float
) -> None:
    from ray import tune

    training = {
        **base,
        **{
            k: (int(v) if k in ("window", "num_layers", "hidden_size", "batch_size", "epochs", "train_stride") else v)
            for k, v in config.items()
        },
    }
    t0 = time.perf_counter()
    res, _ = run_repeats(cohort, repeats=repeats, training=training, seed=seed, val_fraction=val_fraction)
    tune.report(
        {
            "val_rmse_deg": float(res.groupby("repeat")["best_val_rmse_deg"].first().mean()),
            "test_rmse_deg": float(res["rmse_deg"].mean()),
            "seconds": time.perf_counter() - t0,
            "cluster": connected_cluster(),
        }
    )


def run_search(
    cohort: Cohort,
    *,
    search: Mapping[str, Any],
    training: Mapping[str, Any],
    seed: int = 0,
    val_fraction: float = 0.3,
    storage_path: str | None = None,
) -> pd.DataFrame:
    """Run the search; one row per setting: its parameters, then :data:`RESULT_COLUMNS`.

    Parameters
    ----------
    cohort
        The trials (shared with the trials through Ray's object store).
    search
        The ``coordination.search`` parameters (num_samples, repeats_per_setting, grid_parameter, space,
        num_cpus, max_concurrent, fixed).
    training
        The base training parameters (``coordination.training``); the search overrides some.
    seed
        Seeds the random draws and every trial's training.
    val_fraction
        See :func:`~analysis.coordination.splits.subject_split`.
    storage_path
        Where Ray Tune writes its results (default: a temporary folder, removed after).
    """
    import ray
    from ray import tune
    from ray.tune.search import BasicVariantGenerator

    local = cluster_address() is None
    started = False
    if not ray.is_initialized():
        ray.init(**ray_init_kwargs(cluster_address(), int(search["num_cpus"])))
        started = True
    base = {**dict(training), **dict(search.get("fixed", {})), "num_threads": 1, "progress": False}
    try:
        with tempfile.TemporaryDirectory(prefix="coord_tune_") as tmp:
            trainable = tune.with_resources(
                tune.with_parameters(
                    _trainable,
                    cohort=cohort,
                    base=base,
                    repeats=int(search["repeats_per_setting"]),
                    seed=seed,
                    val_fraction=val_fraction,
                ),
                {"cpu": 1},
            )
            tuner = tune.Tuner(
                trainable,
                param_space=tune_space(search["space"], search.get("grid_parameter")),
                tune_config=tune.TuneConfig(
                    metric="val_rmse_deg",
                    mode="min",
                    num_samples=int(search["num_samples"]),
                    search_alg=BasicVariantGenerator(
                        random_state=seed, max_concurrent=int(search.get("max_concurrent") or 0)
                    ),
                ),
                run_config=tune.RunConfig(name="coordination_search", storage_path=storage_path or tmp, verbose=0),
            )
            grid = tuner.fit()
            df = grid.get_dataframe()
            errors = [r.error for r in grid if r.error is not None]
            if errors:
                raise RuntimeError(f"{len(errors)} search trial(s) failed; first: {errors[0]}")
    finally:
        if started:
            ray.shutdown()
    cols = {c: c.split("/", 1)[1] for c in df.columns if c.startswith("config/")}
    out = df.rename(columns=cols)[[*cols.values(), *RESULT_COLUMNS]]
    if local:  # a local instance's address means nothing after the call (and would change the metrics)
        out = out.assign(cluster=LOCAL_CLUSTER)
    return out.sort_values("val_rmse_deg", kind="stable").reset_index(drop=True)


def best_setting(
    results: pd.DataFrame, training: Mapping[str, Any], fixed: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The training parameters of the setting with the lowest validation RMSE (base values where not searched)."""
    row = results.iloc[0]
    out = {**dict(training), **dict(fixed or {})}
    for k in results.columns:
        if k in RESULT_COLUMNS:
            continue
        v = row[k]
        out[k] = (
            int(v)
            if float(v).is_integer() and k != "learning_rate" and k != "noise_std" and k != "weight_decay"
            else float(v)
        )
    return out
