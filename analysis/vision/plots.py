"""Figures of Chapter 6; each function returns a matplotlib figure (:meth:`analysis.vision.chapter.VisionResult.figure`
builds them by name, the notebook saves them under ``figures/ch6``)."""

from __future__ import annotations

import string
import textwrap
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..plotting import new_figure
from .evaluate import lead_kinds
from .labels import CLASS_NAMES, MANUAL, TIME
from .study import MODELS, ROLE, TRIAL

if TYPE_CHECKING:
    from .study import ArmResults

__all__ = [
    "MODEL_TITLES",
    "plot_accuracy_over_seeds",
    "plot_confusions",
    "plot_example_frames",
    "plot_lead_times",
    "plot_learning_curves",
    "plot_timelines",
]

MODEL_TITLES = {
    "pretrained": "transfer learning (ImageNet, fine-tuned)",
    "random_init": "random initialisation (from scratch)",
    "frozen_features": "frozen ImageNet features (head only)",
}
COLOURS = {"pretrained": "#0072B2", "random_init": "#E69F00", "frozen_features": "#009E73"}
_LEVEL = {c: i for i, c in enumerate(CLASS_NAMES)}
_PRETTY = {"flat": "flat ground", "stair_ascent": "stair ascent", "stair_descent": "stair descent"}


def transition_letters(n: int) -> list[str]:
    """``a, b, ..., z, aa, ab, ...``: the names of Table 6.2's transitions.

    Examples
    --------
    >>> transition_letters(3), transition_letters(28)[-2:]
    (['a', 'b', 'c'], ['ab', 'ac'])
    """
    letters = string.ascii_lowercase
    return [letters[i] if i < 26 else letters[i // 26 - 1] + letters[i % 26 + 1] for i in range(n)]


def _level(labels, classes) -> np.ndarray:
    order = {c: i for i, c in enumerate(classes)}
    return np.array([order.get(x, np.nan) for x in labels], dtype=float)


def plot_timelines(res: ArmResults):
    """Fig 6.4: actual (manual) and predicted (filtered) mode over time for the unseen subject, every arm.

    Transitions are marked with their letter (as in Table 6.2; ``?``: missed) and an arrow from the kinematic
    change to the vision switch; the lead times themselves are in :func:`plot_lead_times`.
    """
    pred = res.predictions[res.predictions[ROLE] == "test"]
    trial = pred[TRIAL].iloc[0]
    pred = pred[pred[TRIAL] == trial]
    fig, axes = new_figure(len(MODELS), 1, aspect=0.75, sharex=True)
    t = pred[TIME].to_numpy()
    classes = res.classes
    for ax, model in zip(np.atleast_1d(axes), MODELS, strict=True):
        ax.step(t, _level(pred[MANUAL], classes), where="post", color="0.2", lw=1.6, label="actual (manual label)")
        ax.step(
            t,
            _level(pred[f"filtered_{model}"], classes) + 0.08,
            where="post",
            color="#D55E00",
            lw=1.0,
            label="vision (majority-filtered)",
        )
        tab = res.lead_tables[model]
        tab = tab[np.isclose(tab["time_s"].to_numpy()[:, None], t[None, :]).any(axis=1)] if len(tab) else tab
        for i, (letter, r) in enumerate(zip(transition_letters(len(tab)), tab.itertuples(), strict=True)):
            ax.axvline(r.time_s, color="0.6", lw=0.6, ls=":")
            y = len(classes) - 0.6 + 0.28 * (i % 3)  # staggered so close transitions stay readable
            if r.missed:
                ax.text(r.time_s, y, f"{letter}?", fontsize=6.5, ha="center", va="bottom", color="#CC0000")
            else:
                ax.annotate(
                    "",
                    xy=(r.vision_switch_s, y),
                    xytext=(r.time_s, y),
                    arrowprops={"arrowstyle": "->", "color": "#0072B2", "lw": 0.8},
                )
                ax.text(r.time_s, y + 0.03, letter, fontsize=6.5, ha="center", va="bottom")  # values: lead-time figure
        ax.set_yticks(range(len(classes)), [_PRETTY.get(c, c) for c in classes])
        ax.set_ylim(-0.4, len(classes) + 0.45)
        ax.set_title(f"{MODEL_TITLES[model]}: subject {pred['subject'].iloc[0]}", fontsize=9)
    np.atleast_1d(axes)[0].legend(loc="upper left", fontsize=7, ncol=2)
    np.atleast_1d(axes)[-1].set_xlabel("time on the kinematics clock (s)")
    return fig


def plot_confusions(res: ArmResults, *, role: str = "test"):
    """Row-normalised confusion matrices (percent of each actual class) of every arm; counts in brackets."""
    fig, axes = new_figure(1, len(MODELS), aspect=0.36)
    key = f"{role}_overall"
    for ax, model in zip(np.atleast_1d(axes), MODELS, strict=True):
        conf = res.summaries[model][key]["confusion"]
        counts = conf.to_numpy().astype(float)
        pct = 100 * counts / np.maximum(counts.sum(axis=1, keepdims=True), 1)
        ax.imshow(pct, vmin=0, vmax=100, cmap="Greens")
        for (i, j), v in np.ndenumerate(pct):
            ax.text(
                j,
                i,
                f"{v:.1f}%\n({int(counts[i, j])})",
                ha="center",
                va="center",
                fontsize=6.5,
                color="white" if v > 60 else "black",
            )
        names = [_PRETTY.get(c, c) for c in conf.columns]
        ax.set_xticks(range(len(names)), names, rotation=25, ha="right")
        ax.set_yticks(range(len(names)), names)
        ax.set_xlabel("predicted")
        ax.set_ylabel("actual (manual label)")
        acc = res.summaries[model][key]["accuracy"]
        ax.set_title(f"{MODEL_TITLES[model]}\naccuracy {100 * acc:.1f}%", fontsize=8)
    return fig


def plot_example_frames(res: ArmResults, images: dict[str, list[tuple[np.ndarray, str, str]]]):
    """Example test frames per actual class with the pretrained model's prediction (green: right, red: wrong).

    ``images``: class -> list of ``(image, actual, predicted)``.
    """
    n_cols = max((len(v) for v in images.values()), default=1)
    rows = [c for c in res.classes if images.get(c)]
    cell_h_in = 6.5 / n_cols * 0.75 + 0.4  # image (4:3) plus its two-line title
    fig, axes = new_figure(max(len(rows), 1), n_cols, aspect=max(len(rows), 1) * cell_h_in / 6.5, squeeze=False)
    for r, cls in enumerate(rows):
        for c in range(n_cols):
            ax = axes[r, c]
            ax.axis("off")
            if c < len(images[cls]):
                img, actual, predicted = images[cls][c]
                ax.imshow(img)
                ax.set_title(
                    f"actual {_PRETTY.get(actual, actual)}\npredicted {_PRETTY.get(predicted, predicted)}",
                    fontsize=6.5,
                    color="#007A3D" if actual == predicted else "#CC0000",
                )
    return fig


def plot_lead_times(res: ArmResults):
    """Lead time per transition of the unseen subject (first seed), the arms side by side.

    Missed: a cross at zero; clipped (the lead is the window's limit, not a measurement): a hatched bar.
    The legend's mean is that of the measured leads (:func:`~analysis.vision.evaluate.lead_kinds`).
    """
    tabs = {m: res.lead_tables[m] for m in MODELS}
    n = max(len(t) for t in tabs.values())
    fig, ax = new_figure(aspect=0.4)
    x = np.arange(n)
    width = 0.8 / len(MODELS)
    offset = (len(MODELS) - 1) / 2
    for k, model in enumerate(MODELS):
        tab = tabs[model]
        lead = tab["lead_s"].to_numpy(float)
        kinds = lead_kinds(tab)
        measured = lead[kinds == "measured"]
        bars = ax.bar(
            x[: len(tab)] + (k - offset) * width,
            np.nan_to_num(lead),
            width,
            color=COLOURS[model],
            label=f"{MODEL_TITLES[model]} (mean of measured "
            f"{measured.mean() if measured.size else np.nan:.2f} s; hatched: clipped)",
        )
        for bar, kind in zip(bars, kinds, strict=True):
            if kind == "clipped":
                bar.set_hatch("///")
                bar.set_edgecolor("0.2")
        miss = tab["missed"].to_numpy(bool)
        ax.plot(x[: len(tab)][miss] + (k - offset) * width, np.zeros(miss.sum()), "x", color="#CC0000", ms=5)
    ref = tabs[MODELS[0]]
    ax.set_xticks(
        x,
        [
            f"{a}\n{_short(r.from_mode)}>{_short(r.to_mode)}"
            for a, r in zip(transition_letters(n), ref.itertuples(), strict=False)
        ],
        fontsize=6.5,
    )
    ax.axhline(0, color="0.3", lw=0.6)
    ax.set_ylabel("lead time (s)\n(+: vision first)")
    ax.legend(fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=1, frameon=False)
    return fig


def _short(mode: str) -> str:
    return {"flat": "F", "stair_ascent": "SA", "stair_descent": "SD"}.get(mode, mode)


def plot_accuracy_over_seeds(per_seed: pd.DataFrame):
    """Overall, steady-state and new-building accuracy of every arm, one dot per seed, bar = mean."""
    measures = [
        ("overall_accuracy", "overall\n(test subject)"),
        ("steady_state_accuracy", "steady state\n(test subject)"),
        ("new_building_accuracy", "overall\n(new building)"),
    ]
    fig, ax = new_figure(aspect=0.45, width_in=5.0)
    width = 0.8 / len(MODELS)
    for k, model in enumerate(MODELS):
        d = per_seed[per_seed["model"] == model]
        for j, (col, _) in enumerate(measures):
            xpos = j + (k - (len(MODELS) - 1) / 2) * width
            ax.bar(
                xpos,
                100 * d[col].mean(),
                0.95 * width,
                color=COLOURS[model],
                alpha=0.6,
                label=MODEL_TITLES[model] if j == 0 else None,
            )
            ax.plot(np.full(len(d), xpos), 100 * d[col], "o", color=COLOURS[model], ms=3)
    ax.set_xticks(range(len(measures)), [m[1] for m in measures], fontsize=7)
    ax.set_ylabel("accuracy (%)")
    lo = 100 * float(per_seed[[m[0] for m in measures]].min().min())
    ax.set_ylim(max(0.0, lo - 10), 100)
    ax.legend(fontsize=7, loc="lower left")
    return fig


def plot_learning_curves(curves: pd.DataFrame, *, criterion: str = ""):
    """Validation balanced accuracy against the epoch, one panel per arm, one line per seed (dot: kept epoch).

    ``curves``: :attr:`~analysis.vision.study.ArmResults.curves` (``model``, ``seed``, ``epoch``,
    ``val_balanced_accuracy``); the dot marks each run's best epoch, whose weights were kept.
    """
    fig, axes = new_figure(1, len(MODELS), aspect=0.42, sharey=True)
    for ax, model in zip(np.atleast_1d(axes), MODELS, strict=True):
        part = curves[curves["model"] == model]
        for seed, run in part.groupby("seed", sort=True):
            y = 100 * run["val_balanced_accuracy"].to_numpy(float)
            (line,) = ax.plot(run["epoch"], y, lw=1, color=COLOURS[model], alpha=0.8, label=f"seed {seed}")
            best = int(np.nanargmax(y))
            ax.plot(run["epoch"].iloc[best], y[best], "o", ms=3, color=line.get_color())
        ax.set_title(MODEL_TITLES[model].replace(" (", "\n("), fontsize=8)
        ax.set_xlabel("epoch")
        ax.xaxis.get_major_locator().set_params(integer=True)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("validation balanced\naccuracy (%)")
    if criterion:
        fig.suptitle(textwrap.fill(criterion, 110), fontsize=6.5)
    return fig
