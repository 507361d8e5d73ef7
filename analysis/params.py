"""Loading and validating ``params.yaml``, the one home of every parameter.

Layout of ``params.yaml``::

    profile: default          # smoke | default | full
    methods:                  # one section per stage (chapter)
      alpha: 0.05
      n_simulations: 2000
      by_profile:             # optional per-profile overrides of this section
        smoke: {n_simulations: 200}
        full: {n_simulations: 20000}

A stage reads ``profile`` and its own section only, so changing another
section never reruns it. :func:`stage_parameters` resolves the section for the
active profile (base values, then the profile's overrides) and validates it;
``python -m analysis.params <section>`` prints the same as JSON (which is
YAML) for papermill's ``-y``. Notebooks validate what they receive with
:func:`validate_section`: an unknown key, a wrong type or an out-of-range
value raises :class:`ParameterError` naming the key.

Examples
--------
>>> raw = {"profile": "smoke", "methods": {"alpha": 0.05, "tost_low_deg": -3.0, "tost_high_deg": 3.0,
...        "n_subjects": 10, "sd_diff_deg": 2.0, "n_simulations": 2000, "true_diff_step_deg": 0.5, "seed": 1,
...        "by_profile": {"smoke": {"n_simulations": 100}}}}
>>> stage_parameters("methods", raw=raw)["methods"]["n_simulations"]
100
>>> validate_section("methods", {"alpha": 0.7}, profile="smoke")
Traceback (most recent call last):
...
analysis.params.ParameterError: methods.alpha: Input should be less than 0.5 (got 0.7)
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .paths import PARAMS_FILE

PROFILES: tuple[str, ...] = ("smoke", "default", "full")
Profile = Literal["smoke", "default", "full"]
#: A ``[joint, plane]`` pair; YAML has lists, not tuples, so this one field type is not strict.
Channel = Annotated[tuple[str, str], Field(strict=False)]


class ParameterError(ValueError):
    """A parameter is unknown, of the wrong type or out of range; the message names the key."""


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class MethodsParams(_Section):
    """Parameters of the methods-and-statistics stage (``notebooks/00_methods_statistics.ipynb``).

    Attributes
    ----------
    alpha
        Significance level of every test; TOST reports the ``1 - 2 alpha`` CI.
    tost_low_deg, tost_high_deg
        Equivalence bounds in degrees: the dissertation used +/-3 deg, the
        best-case minimum detectable change of sagittal ankle kinematics.
    n_subjects
        Subjects per simulated study (the dissertation had 10).
    sd_diff_deg
        SD across subjects of the paired difference in RMSE (degrees) used in
        the simulation of TOST's operating characteristic.
    n_simulations
        Simulated studies per true difference.
    true_diff_step_deg
        Grid step of the true mean differences simulated (from 0 to 1.5 x the
        upper bound).
    seed
        Seed of the simulation (numpy ``default_rng``).
    """

    alpha: float = Field(gt=0, lt=0.5)
    tost_low_deg: float
    tost_high_deg: float
    n_subjects: int = Field(ge=3, le=10_000)
    sd_diff_deg: float = Field(gt=0)
    n_simulations: int = Field(ge=10, le=1_000_000)
    true_diff_step_deg: float = Field(gt=0)
    seed: int = Field(ge=0)

    @model_validator(mode="after")
    def _bounds_ordered(self) -> MethodsParams:
        if not self.tost_low_deg < 0 < self.tost_high_deg:
            raise ValueError("tost_low_deg < 0 < tost_high_deg is required")
        return self


class SourceSpec(_Section):
    """One raw data source of the ingest stage.

    Attributes
    ----------
    layout
        How the source is organised: ``mvnx`` (Xsens MVN Analyze exports),
        ``lab`` (the lab's exported CSV tree), ``public_mocap`` (the BVH and
        ASF/AMC collections in ``../shared/data/mocap``).
    root
        Folder of the source; relative paths are relative to the project root.
    data_source
        What every output derived from it is labelled: ``synthetic cohort``,
        ``real public mocap`` or ``user data`` (default: the layout's own).
    options
        Extra keyword arguments of the layout's Dataset class.
    """

    layout: Literal["mvnx", "lab", "public_mocap"]
    root: str = Field(min_length=1)
    data_source: Literal["synthetic cohort", "real public mocap", "user data"] | None = None
    options: dict[str, Any] = Field(default_factory=dict)


class IngestParams(_Section):
    """Parameters of the ingest stage (``python -m analysis.io.ingest``).

    Attributes
    ----------
    sources
        Source name -> :class:`SourceSpec`; each becomes ``data/interim/<name>/``.
    max_trials_per_source
        Keep at most this many trials per source, spread over its index
        (``null``: all); the smoke profile uses it to stay fast.
    on_error
        ``raise``: a file a reader rejects stops the stage; ``skip``: it is
        listed in the index with its error and left out.
    gap_factor
        A sampling interval longer than ``gap_factor`` x the nominal one counts as a gap in the QC table.
    """

    sources: dict[str, SourceSpec]
    max_trials_per_source: int | None = Field(default=None, ge=1)
    on_error: Literal["raise", "skip"] = "raise"
    gap_factor: float = Field(default=1.5, gt=1.0)


class DataParams(_Section):
    """Parameters of the data-overview stage (``notebooks/01_data.ipynb``).

    Attributes
    ----------
    sources
        Interim sources to show (``null``: all ingested sources).
    overview_channels
        ``[joint, plane]`` pairs drawn as mean +/- SD gait cycles per activity.
    cycle_reference
        ``[joint, plane]`` whose peaks delimit cycles (contralateral knee flexion).
    min_peak_distance_s, min_prominence_deg, min_cycle_s, max_cycle_s, max_relative_deviation
        Cycle segmentation (:class:`analysis.gait.CycleSegmenter`); a null
        peak distance is estimated per trial from the stride period.
    max_missing_pct, max_gap_s, rate_tolerance
        QC flags: a trial is flagged when it has more missing values, a longer
        gap, or a measured rate further from the stated one than this fraction.
    reference_subjects, reference_seed, reference_walk_m, reference_run_m
        The synthetic reference walks and runs (straight walkway) generated in
        the notebook to compare with the real public mocap cycles.
    """

    sources: list[str] | None = None
    overview_channels: list[Channel]
    cycle_reference: Channel = ("jLeftKnee", "Sagittal")
    min_peak_distance_s: float | None = Field(default=None, gt=0)
    min_prominence_deg: float = Field(default=15.0, gt=0)
    min_cycle_s: float = Field(default=0.4, gt=0)
    max_cycle_s: float = Field(default=2.5, gt=0)
    max_relative_deviation: float | None = Field(default=0.3, gt=0)
    max_missing_pct: float = Field(default=1.0, ge=0, le=100)
    max_gap_s: float = Field(default=0.1, gt=0)
    rate_tolerance: float = Field(default=0.02, gt=0, lt=1)
    reference_subjects: int = Field(default=6, ge=1, le=100)
    reference_seed: int = Field(default=0, ge=0)
    reference_walk_m: float = Field(default=60.0, gt=5)
    reference_run_m: float = Field(default=120.0, gt=5)

    @model_validator(mode="after")
    def _check(self) -> DataParams:
        from .io.constants import JOINTS, PLANES

        for joint, plane in [*self.overview_channels, self.cycle_reference]:
            if joint not in JOINTS or plane not in PLANES:
                raise ValueError(f"unknown channel [{joint}, {plane}]; joints from analysis.io.JOINTS, planes {PLANES}")
        if not self.min_cycle_s < self.max_cycle_s:
            raise ValueError("min_cycle_s < max_cycle_s is required")
        return self


MinutesRange = Annotated[tuple[float, float], Field(strict=False)]


class CoordinationCohortParams(_Section):
    """Sizes of the coordination cohort (Chapters 4 and 7).

    Attributes
    ----------
    n_corridor, n_stairs, n_champ
        Subjects doing level walking with stops, stairs with flat sections, and
        the three CHAMP agility tests (each test one trial of a third of the duration).
    trial_minutes
        ``[min, max]`` trial duration, drawn uniformly per subject.
    treadmill_minutes
        Duration of the unseen subject's treadmill trial (0: none).
    """

    n_corridor: int = Field(ge=0)
    n_stairs: int = Field(ge=0)
    n_champ: int = Field(ge=0)
    trial_minutes: MinutesRange
    treadmill_minutes: float = Field(ge=0)


class TerrainCohortParams(_Section):
    """Sizes of the terrain cohort (Chapters 5 and 6): every subject walks the building route.

    Attributes
    ----------
    n_subjects
        Subjects.
    trial_minutes
        ``[min, max]`` trial duration.
    formats
        Raw formats written: ``lab`` (the lab's CSV export) and/or ``mvnx``.
    reserve_generalisation_subject
        Film the last subject in the building reserved for the generalisation test.
    video_fps, video_width, video_height
        Head-camera recording (Pupil Labs Core layout) of every trial; 0 fps: no video.
        The real world camera runs at 30 Hz; the lab extracted 320x240 frames.
    """

    n_subjects: int = Field(ge=1)
    trial_minutes: MinutesRange
    formats: list[Literal["lab", "mvnx"]] = Field(min_length=1)
    reserve_generalisation_subject: bool = True
    video_fps: float = Field(default=10.0, ge=0, le=60)
    video_width: int = Field(default=160, ge=32, le=1280)
    video_height: int = Field(default=120, ge=24, le=1024)


class CourseParams(_Section):
    """The localisation course (Chapter 3): subjects x 2 speeds x 3 maps x ``n_trials``.

    Attributes
    ----------
    n_subjects, n_trials
        Design size (the dissertation: 8 subjects, 10 trials per speed and map).
    laps
        Clockwise laps per trial.
    error_model
        Overrides of the Tango error model (``analysis.synth.course.TangoErrorModel``;
        its docstring gives the source of every default: EuRoC V1_02 statistics
        of a well-mapped visual-inertial system, and the map-exposure and speed
        effects the dissertation describes). Unknown keys are refused when the
        stage runs.
    """

    n_subjects: int = Field(ge=1)
    n_trials: int = Field(ge=1)
    laps: int = Field(default=2, ge=1, le=20)
    error_model: dict[str, Any] = Field(default_factory=dict)


class SynthParams(_Section):
    """Parameters of the generate stage (``python -m analysis.synth generate``).

    Attributes
    ----------
    seed
        Base seed; every subject, route and trial seed derives from it.
    coordination, terrain, course
        Cohort sizes (per-profile overrides are merged key by key).
    n_jobs
        Worker processes (the output does not depend on it).
    """

    seed: int = Field(ge=0)
    coordination: CoordinationCohortParams
    terrain: TerrainCohortParams
    course: CourseParams
    n_jobs: int = Field(default=2, ge=1, le=64)

    @model_validator(mode="after")
    def _ranges(self) -> SynthParams:
        for name in ("coordination", "terrain"):
            lo, hi = getattr(self, name).trial_minutes
            if not 0 < lo <= hi:
                raise ValueError(f"{name}.trial_minutes must be [min, max] with 0 < min <= max")
        return self


# >>> localization: schemas of Chapter 3 (only its own block is edited by that chapter's work)
class LocalizationCNNParams(_Section):
    """The time-history classifier (:class:`analysis.localization.cnn.TimeHistoryClassifier`).

    Attributes
    ----------
    channels
        Filters of each Conv1d block (``same`` padding, ReLU).
    kernel_size
        Temporal kernel of every convolution (timesteps).
    hidden_size, dropout
        Dense layer after the convolutions and its dropout.
    epochs, batch_size, learning_rate, weight_decay
        Adam training with cross-entropy (fixed number of epochs).
    device
        ``cpu``, ``cuda`` or null (CUDA when available).
    """

    channels: list[int] = Field(min_length=1)
    kernel_size: int = Field(ge=1, le=21)
    hidden_size: int = Field(ge=1, le=4096)
    dropout: float = Field(ge=0, lt=1)
    epochs: int = Field(ge=1, le=1000)
    batch_size: int = Field(ge=1)
    learning_rate: float = Field(gt=0, lt=1)
    weight_decay: float = Field(default=0.0, ge=0)
    device: Literal["cpu", "cuda"] | None = None

    @model_validator(mode="after")
    def _positive(self) -> LocalizationCNNParams:
        if any(c < 1 for c in self.channels):
            raise ValueError("channels must be positive")
        return self


class LocalizationParams(_Section):
    """Parameters of the Chapter 3 stage (``notebooks/03_localization.ipynb``).

    Attributes
    ----------
    course_dir
        The course recordings (``trials.csv`` and per-subject folders); relative to the output root.
    source
        Read the ROS bags (``bag``) or the logger CSVs (``csv``).
    estimate_topic, truth_topic
        Bag topics of the Tango estimate and the Vicon truth.
    max_gap_s
        Truth gaps wider than this are not interpolated across.
    subjects
        Subjects to analyse (null: all).
    truth_use_z, device_height_m, z_tol_m
        True regions from the Vicon (X, Y) only (false), or also checking the regions' floor heights
        with the Vicon Z minus the device height (+/- ``z_tol_m``).
    window
        Timesteps of history of the CNN (20 at 60 Hz ~ 320 ms, less than half a gait cycle).
    cnn
        Architecture and training of the CNN.
    train_stride
        Train on every n-th window of the training trials (neighbours share all but one timestep).
    split, n_folds
        ``loto``: each trial of a subject and map is the test trial once (the dissertation);
        ``group_kfold``: ``n_folds`` groups of trials.
    seed
        Base seed of the folds and the networks (fold ``i`` uses ``seed + i``).
    n_threads
        torch CPU threads (null: torch's default).
    match_max_lag_s
        Largest time between a true transition and the estimated one it is matched with.
    transition_alias
        Region renaming for the transition types (``{P: W}``: the platform counts as level walking, giving the
        dissertation's six types W<->R, W<->SA, W<->SD).
    anticipation_horizons_s
        Horizons of the anticipatory CNN (trained to predict the region this far ahead; empty: none).
    min_subjects_for_tests
        Fewest subjects for the ANOVAs and t-tests (fewer: reported as skipped).
    example_map, example_speed
        Condition of the example trajectory (Fig 3.4: MAP8, fast).
    progress
        tqdm progress bars.
    data_source
        What the outputs are labelled.
    """

    course_dir: str = Field(min_length=1)
    source: Literal["bag", "csv"] = "bag"
    estimate_topic: str = "/tango/pose"
    truth_topic: str = "/vicon/shank"
    max_gap_s: float = Field(default=0.1, gt=0)
    subjects: list[str] | None = None
    truth_use_z: bool = False
    device_height_m: float = Field(default=0.4, ge=0)
    z_tol_m: float = Field(default=0.0, ge=0)
    window: int = Field(ge=2, le=600)
    cnn: LocalizationCNNParams
    train_stride: int = Field(default=1, ge=1, le=60)
    split: Literal["loto", "group_kfold"] = "loto"
    n_folds: int | None = Field(default=None, ge=2)
    seed: int = Field(ge=0)
    n_threads: int | None = Field(default=None, ge=1, le=64)
    match_max_lag_s: float = Field(gt=0)
    transition_alias: dict[str, str] = Field(default_factory=dict)
    anticipation_horizons_s: list[float] = Field(default_factory=list)
    min_subjects_for_tests: int = Field(default=3, ge=2)
    example_map: Literal["MAP1", "MAP4", "MAP8"] = "MAP8"
    example_speed: Literal["fast", "comfortable"] = "fast"
    progress: bool = True
    data_source: Literal["synthetic cohort", "real public mocap", "user data"] = "synthetic cohort"

    @model_validator(mode="after")
    def _check(self) -> LocalizationParams:
        if self.split == "group_kfold" and self.n_folds is None:
            raise ValueError("split group_kfold needs n_folds")
        if any(h <= 0 for h in self.anticipation_horizons_s):
            raise ValueError("anticipation_horizons_s must be > 0")
        return self


# <<< localization


# >>> coordination: schemas of Chapter 4 (only its own block is edited by that chapter's work)
class CoordinationTrainingParams(_Section):
    """Training of the coordination LSTM (:func:`analysis.coordination.training.fit_coordination_model`).

    Attributes
    ----------
    window
        Sequence length L in frames (60 Hz; dissertation optimum 10).
    hidden_size, num_layers
        LSTM units per layer and layers (optimum 64 and 2).
    learning_rate, weight_decay
        Adam learning rate and L2 penalty (optimum 1e-3 and 0).
    batch_size, epochs
        Windows per batch and passes over the training windows (optimum 50,000 and 500).
    eval_every
        Validation every this many epochs; the best model is kept (the dissertation: 5).
    noise_std
        Gaussian noise added to every training batch, normalised units (optimum 0.02).
    train_stride
        Every n-th training window (1: all); the small profiles thin the heavily overlapping windows.
    num_threads
        Torch CPU threads (null: torch's default).
    device
        ``cpu``, ``cuda`` or null (CUDA when available).
    """

    window: int = Field(ge=1, le=120)
    hidden_size: int = Field(ge=1, le=1024)
    num_layers: int = Field(ge=1, le=16)
    learning_rate: float = Field(gt=0, lt=1)
    batch_size: int = Field(ge=1, le=1_000_000)
    epochs: int = Field(ge=1, le=10_000)
    eval_every: int = Field(default=5, ge=1)
    noise_std: float = Field(default=0.02, ge=0, le=1)
    weight_decay: float = Field(default=0.0, ge=0)
    train_stride: int = Field(default=1, ge=1, le=100)
    num_threads: int | None = Field(default=None, ge=1, le=256)
    device: Literal["cpu", "cuda"] | None = None


class CoordinationSearchParams(_Section):
    """The hyperparameter search (experiment 6, Table 4.1) run through Ray Tune.

    Attributes
    ----------
    num_samples
        Random draws of the non-grid parameters (Ray Tune ``num_samples``), per grid point.
    repeats_per_setting
        Leave-subjects-out repeats per setting; selection on the mean validation RMSE.
    grid_parameter
        The parameter searched on a grid (all its ``space`` values); the others are drawn at random.
    space
        Values tried per parameter: lists are choices; ``learning_rate`` and ``noise_std`` are
        ``[low, high]`` log-uniform ranges. Keys: the training parameters.
    num_cpus
        CPUs of the local Ray instance (ignored when ``RAY_ADDRESS`` names a cluster).
    max_concurrent
        Trials run at once (null: as many as the CPUs allow).
    fixed
        Training parameters held fixed during the search (e.g. a shorter ``epochs`` in small profiles).
    """

    num_samples: int = Field(ge=1, le=10_000)
    repeats_per_setting: int = Field(ge=1, le=100)
    grid_parameter: Literal["window", "num_layers", "hidden_size", "batch_size", "epochs", "weight_decay"] | None
    space: dict[str, list[float | int]]
    num_cpus: int = Field(default=2, ge=1, le=512)
    max_concurrent: int | None = Field(default=None, ge=1)
    fixed: dict[str, float | int] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _keys(self) -> CoordinationSearchParams:
        allowed = set(CoordinationTrainingParams.model_fields) - {"num_threads", "device", "eval_every"}
        bad = (set(self.space) | set(self.fixed)) - allowed
        if bad:
            raise ValueError(f"unknown search parameter(s) {sorted(bad)}; allowed: {sorted(allowed)}")
        for k in ("learning_rate", "noise_std"):
            if k in self.space and (len(self.space[k]) != 2 or not 0 < self.space[k][0] <= self.space[k][1]):
                raise ValueError(f"space.{k} must be [low, high] with 0 < low <= high")
        if self.grid_parameter is not None and self.grid_parameter not in self.space:
            raise ValueError(f"grid_parameter {self.grid_parameter!r} has no values in space")
        return self


class CoordinationRealMocapParams(_Section):
    """Experiment 7: the pipeline on the real public mocap (labelled ``real public mocap``).

    Attributes
    ----------
    source
        Interim source of the ingested BVH/ASF-AMC files.
    collections
        Collections used, each evaluated on its own (skeletons differ, so angles are not pooled across them).
    group_by
        Index column whose values are left out together (``style`` for Bandai Namco, ``subject`` for CMU),
        per collection.
    n_folds
        Folds of the left-out groups (at most the number of groups).
    rate_hz
        Every trial is resampled (linear interpolation) to this rate so the window spans the same time as in
        the synthetic cohort.
    training
        Overrides of the section's ``training`` for this experiment.
    """

    source: str = "public_mocap"
    collections: list[str] = Field(min_length=1)
    group_by: dict[str, str]
    n_folds: int = Field(ge=2, le=100)
    rate_hz: float = Field(default=60.0, gt=0)
    training: dict[str, float | int] = Field(default_factory=dict)


class CoordinationParams(_Section):
    """Parameters of the Chapter 4 stage (``notebooks/04_coordinated_movement.ipynb``).

    Attributes
    ----------
    source
        Interim source of the HD coordination cohort.
    unseen_subjects
        Never used here (the Chapter 7 treadmill subject).
    seed
        Base seed; repeat r uses ``seed + r``.
    repeats
        Models per configuration (held-out subjects rotate; the dissertation: 30).
    val_fraction
        Fraction of a held-out single trial that validates (the rest tests).
    compare_validation_subject
        Also run experiment 1 with a separate validation subject per activity and report both.
    eval_input_scaling
        Test inputs normalised per trial (``per_trial``, the dissertation) or with the training average.
    training
        The LSTM's training (:class:`CoordinationTrainingParams`).
    default_model_epochs, default_model_val_fraction
        The model saved for Chapter 7: epochs, and the last fraction of every trial that validates.
    alpha, tost_low_deg, tost_high_deg
        Significance level and TOST bounds (+/-3 deg: the smallest MDC of sagittal ankle kinematics).
    data_subjects
        Numbers of training subjects on stairs (experiment 3; full profile 10, 20, 30, 40).
    data_percent
        Percent of each training subject's stairs data (experiment 3).
    baselines
        Baseline models on the same windows: ``linear`` (multivariate linear regression), ``mlp``.
    mlp_hidden
        Hidden widths of the fully connected baseline.
    figure_seconds
        Seconds of measured vs predicted trajectory shown per activity (Fig 4.3).
    transition_before, transition_after, transition_window_s
        Labels of the transition shown (Fig 4.5) and the seconds shown on each side.
    search
        Experiment 6 (:class:`CoordinationSearchParams`).
    real_mocap
        Experiment 7 (:class:`CoordinationRealMocapParams`).
    progress
        tqdm progress bars.
    """

    source: str = "synthetic_coordination_hd"
    unseen_subjects: list[str] = Field(default_factory=lambda: ["U001"])
    seed: int = Field(ge=0)
    repeats: int = Field(ge=1, le=1000)
    val_fraction: float = Field(default=0.3, gt=0, lt=1)
    compare_validation_subject: bool = True
    eval_input_scaling: Literal["per_trial", "training"] = "per_trial"
    training: CoordinationTrainingParams
    default_model_epochs: int = Field(ge=1, le=10_000)
    default_model_val_fraction: float = Field(default=0.2, gt=0, lt=1)
    alpha: float = Field(default=0.05, gt=0, lt=0.5)
    tost_low_deg: float = -3.0
    tost_high_deg: float = 3.0
    data_subjects: list[int] = Field(min_length=1)
    data_percent: list[float] = Field(min_length=1)
    baselines: list[Literal["linear", "mlp"]] = Field(default_factory=lambda: ["linear", "mlp"])
    mlp_hidden: list[int] = Field(default_factory=lambda: [64, 64])
    figure_seconds: float = Field(default=3.0, gt=0)
    transition_before: str = "walk"
    transition_after: str = "stair_descent"
    transition_window_s: float = Field(default=4.0, gt=0)
    search: CoordinationSearchParams
    real_mocap: CoordinationRealMocapParams
    progress: bool = False

    @model_validator(mode="after")
    def _check(self) -> CoordinationParams:
        if not self.tost_low_deg < 0 < self.tost_high_deg:
            raise ValueError("tost_low_deg < 0 < tost_high_deg is required")
        if any(n < 1 for n in self.data_subjects) or any(not 0 < p <= 100 for p in self.data_percent):
            raise ValueError("data_subjects must be >= 1 and data_percent in (0, 100]")
        return self


# <<< coordination


# >>> modes: schemas of Chapter 5 (only its own block is edited by that chapter's work)
ManualClass = Literal["flat", "stair_ascent", "stair_descent"]
PercentRange = Annotated[tuple[float, float], Field(strict=False)]


class ModesParams(_Section):
    """Parameters of the unsupervised-modes stage (``notebooks/05_unsupervised_modes.ipynb``, Chapter 5).

    Attributes
    ----------
    source
        Interim source of the terrain cohort (every subject walks the building route).
    channel, cycle_reference
        ``[joint, plane]`` cut into cycles (right knee flexion) and the one whose
        peaks delimit them (contralateral = left knee flexion), section 5.2.3.
    min_peak_distance_s, min_prominence_deg, min_cycle_s, max_cycle_s, max_relative_deviation, n_points
        ``scipy.signal.find_peaks`` distance (null: 0.7 x the stride period from
        the autocorrelation) and prominence; plausible cycle durations (absolute,
        and relative to the trial's median); samples per normalised cycle (101 = 0..100 %).
    test_subject, new_building_subject
        The unseen test subject and the one filmed in the held-out building D;
        ``auto``: the last subject is in building D, the one before it is the
        test subject, the rest train (the clustering sees only those).
    k_min, k_max
        Numbers of clusters tried (the dissertation: 2..10).
    chosen_k
        K whose labels are handed over; ``auto``: the K with the largest HAC R-ratio.
    pattern_ks
        K values whose cluster patterns, ANOVA and Tukey tests are shown (Fig 5.5: 3 and 4).
    label_map
        Ground-truth terrain -> manual label (the three dominant classes). Doors
        and landings are flat ground (the dissertation assigned such in-between
        sections to a neighbouring dominant class).
    n_external
        Random training cycles compared with their manual labels (the dissertation: 300).
    knn_neighbors
        k of the KNN classifier that labels new subjects.
    kmedoids_max_iter
        FasterPAM iteration limit.
    stance_window_pct
        Part of the cycle (in %) whose mean flexion is the stance-phase feature
        (the cycle starts in this knee's mid-stance).
    alpha
        Significance level of ANOVA and Tukey HSD.
    seed
        Seed of the external sample, k-medoids' initialisation and the DTW subsample.
    dtw, dtw_window, dtw_max_cycles
        Also cluster with dynamic time warping (future work of section 5.4);
        Sakoe-Chiba band in samples (null: none); at most this many training
        cycles (null: all; DTW distances are quadratic in the number of cycles).
    mocap_source, mocap_label_map, mocap_min_prominence_deg, mocap_max_relative_deviation
        Real public mocap (null: skip), its activities -> class (activities not
        listed are left out), and the segmentation's prominence and relative
        duration limit for those shorter, more varied recordings.
    progress
        Show tqdm progress bars.
    """

    source: str = Field(default="synthetic_terrain", min_length=1)
    channel: Channel = ("jRightKnee", "Sagittal")
    cycle_reference: Channel = ("jLeftKnee", "Sagittal")
    min_peak_distance_s: float | None = Field(default=None, gt=0)
    min_prominence_deg: float = Field(default=15.0, gt=0)
    min_cycle_s: float = Field(default=0.5, gt=0)
    max_cycle_s: float = Field(default=2.5, gt=0)
    max_relative_deviation: float | None = Field(default=0.3, gt=0)
    n_points: int = Field(default=101, ge=11, le=1001)
    test_subject: str = Field(default="auto", min_length=1)
    new_building_subject: str = Field(default="auto", min_length=1)
    k_min: int = Field(default=2, ge=2, le=50)
    k_max: int = Field(default=10, ge=2, le=50)
    chosen_k: int | Literal["auto"] = "auto"
    pattern_ks: list[int] = Field(default_factory=lambda: [3, 4])
    label_map: dict[str, ManualClass]
    n_external: int = Field(default=300, ge=10)
    knn_neighbors: int = Field(default=5, ge=1, le=100)
    kmedoids_max_iter: int = Field(default=100, ge=1)
    stance_window_pct: PercentRange = (0.0, 30.0)
    alpha: float = Field(default=0.05, gt=0, lt=0.5)
    seed: int = Field(default=0, ge=0)
    dtw: bool = True
    dtw_window: int | None = Field(default=None, ge=1)
    dtw_max_cycles: int | None = Field(default=None, ge=20)
    mocap_source: str | None = "public_mocap"
    mocap_label_map: dict[str, str] = Field(default_factory=dict)
    mocap_min_prominence_deg: float = Field(default=10.0, gt=0)
    mocap_max_relative_deviation: float | None = Field(default=0.4, gt=0)
    progress: bool = False

    @model_validator(mode="after")
    def _check(self) -> ModesParams:
        from .io.constants import JOINTS, PLANES

        for joint, plane in (self.channel, self.cycle_reference):
            if joint not in JOINTS or plane not in PLANES:
                raise ValueError(f"unknown channel [{joint}, {plane}]; joints from analysis.io.JOINTS, planes {PLANES}")
        if not self.min_cycle_s < self.max_cycle_s:
            raise ValueError("min_cycle_s < max_cycle_s is required")
        if not self.k_min <= self.k_max:
            raise ValueError("k_min <= k_max is required")
        if self.chosen_k != "auto" and not self.k_min <= self.chosen_k <= self.k_max:
            raise ValueError(f"chosen_k must be 'auto' or in k_min..k_max ({self.k_min}..{self.k_max})")
        lo, hi = self.stance_window_pct
        if not 0 <= lo < hi <= 100:
            raise ValueError("stance_window_pct must be [lo, hi] with 0 <= lo < hi <= 100")
        if self.test_subject != "auto" and self.test_subject == self.new_building_subject:
            raise ValueError("test_subject and new_building_subject must differ")
        return self


# <<< modes


# >>> vision: schemas of Chapter 6 (only its own block is edited by that chapter's work)
class VisionParams(_Section):
    """Parameters of the vision stage (``notebooks/06_vision.ipynb``, Chapter 6).

    Attributes
    ----------
    source
        Interim source of the terrain cohort (its index gives the trials).
    video_root
        Head-camera recordings, ``<video_root>/<subject>/<activity>/<trial>/`` (relative: to the output root).
    sample_rate_hz
        Rate the world camera is sampled at (the dissertation: 5 Hz, about 5 frames per gait cycle).
    transition_window_s
        Frames this long before a change of the label are transition frames: left out of
        training and of the steady-state accuracy (the dissertation: about 3 s).
    test_subject, new_building_subject
        Subject roles; ``auto``: the last terrain subject is the one filmed in the held-out
        building, the one before it the unseen test subject (Chapter 5's rule).
    backbone
        ``auto`` (ResNet-18 when ``resnet18_weights`` is given, else EfficientNet-Lite0),
        ``resnet18`` or ``efficientnet_lite0``; the random-initialisation baseline uses the same.
    resnet18_weights
        A torchvision ``resnet18`` ImageNet ``state_dict`` file the user provides (null: none;
        nothing is downloaded).
    image_size
        Square input size in pixels (the dissertation: 224; smaller on the 2-core CPU).
    batch_size
        Frames per forward pass when extracting features and predicting.
    bn_calibration_frames
        The random-initialisation backbone's batch-norm statistics are set from this many
        training frames before its features are frozen (with the initial 0/1 statistics a
        random deep network's activations vanish).
    head_epochs, head_learning_rate, head_batch_size, head_weight_decay
        Training of the linear head on the frozen, cached features (Adam).
    balance_classes
        Weight the loss by inverse class frequency (80 %+ of frames are flat ground).
    finetune_epochs, finetune_learning_rate, scratch_learning_rate, finetune_batch_size
        Then unfreeze and train the whole network (SGD, momentum 0.9) for this many epochs
        (0: head only) at a low learning rate (pretrained) or ``scratch_learning_rate``
        (random initialisation).
    n_seeds, seed
        Seeds ``seed .. seed + n_seeds - 1``: random initialisation, head and minibatch order;
        the two arms are paired by seed in the t-tests.
    filter_frames
        Causal majority filter over this many frames before switches are detected.
    max_lead_s, max_lag_s
        Window around each actual transition searched for the vision switch.
    alpha
        Significance level of the paired t-tests.
    num_threads
        torch CPU threads.
    cache_features
        Cache frozen features under ``data/processed/vision_features`` (keyed by backbone,
        weights, image size, rate, video content and frame selection).
    example_frames
        Example frames per class in the figure.
    progress
        Show tqdm progress bars.
    """

    source: str = Field(min_length=1)
    video_root: str = Field(min_length=1)
    sample_rate_hz: float = Field(default=5.0, gt=0, le=60)
    transition_window_s: float = Field(default=3.0, ge=0, le=30)
    test_subject: str = Field(default="auto", min_length=1)
    new_building_subject: str = Field(default="auto", min_length=1)
    backbone: Literal["auto", "resnet18", "efficientnet_lite0"] = "auto"
    resnet18_weights: str | None = None
    image_size: int = Field(default=96, ge=32, le=512)
    batch_size: int = Field(default=64, ge=1, le=4096)
    bn_calibration_frames: int = Field(default=512, ge=2, le=100_000)
    head_epochs: int = Field(default=40, ge=1, le=10_000)
    head_learning_rate: float = Field(default=1e-3, gt=0, le=1)
    head_batch_size: int = Field(default=256, ge=1)
    head_weight_decay: float = Field(default=1e-4, ge=0)
    balance_classes: bool = True
    finetune_epochs: int = Field(default=0, ge=0, le=1000)
    finetune_learning_rate: float = Field(default=1e-4, gt=0, le=1)
    scratch_learning_rate: float = Field(default=1e-2, gt=0, le=1)
    finetune_batch_size: int = Field(default=32, ge=2)
    n_seeds: int = Field(default=3, ge=1, le=100)
    seed: int = Field(default=0, ge=0)
    filter_frames: int = Field(default=3, ge=1, le=100)
    max_lead_s: float = Field(default=6.0, gt=0)
    max_lag_s: float = Field(default=3.0, ge=0)
    alpha: float = Field(default=0.05, gt=0, lt=0.5)
    num_threads: int = Field(default=2, ge=1, le=256)
    cache_features: bool = True
    example_frames: int = Field(default=3, ge=1, le=10)
    progress: bool = False

    @model_validator(mode="after")
    def _check(self) -> VisionParams:
        if self.backbone == "resnet18" and not self.resnet18_weights:
            # the random arm alone would be meaningless: the pretrained arm needs the file
            raise ValueError(
                "backbone resnet18 needs resnet18_weights (a torchvision resnet18 .pth); use auto otherwise"
            )
        return self


# <<< vision


# >>> realtime: schemas of Chapter 7 (only its own block is edited by that chapter's work)
class RealtimePlantParams(_Section):
    """Simulated OSL joint (:class:`analysis.realtime.actuator.SimulatedJointActuator`).

    Attributes
    ----------
    inertia_kg_m2, damping_nm_s_per_rad
        Joint-side inertia (shank + foot + reflected rotor) and viscous damping.
    kp_nm_per_rad, damping_ratio
        Position stiffness and the damping ratio that sets ``kd = 2 zeta sqrt(kp J)``.
    max_velocity_rad_s, max_torque_nm
        Joint velocity and torque limits.
    encoder_noise_deg
        SD of the position reading noise.
    gear_ratio
        Motor turns per joint turn.
    substeps
        Plant integration steps per control period.
    """

    inertia_kg_m2: float = Field(gt=0)
    damping_nm_s_per_rad: float = Field(ge=0)
    kp_nm_per_rad: float = Field(gt=0)
    damping_ratio: float = Field(gt=0, le=5)
    max_velocity_rad_s: float = Field(gt=0)
    max_torque_nm: float = Field(gt=0)
    encoder_noise_deg: float = Field(ge=0)
    gear_ratio: float = Field(gt=0)
    substeps: int = Field(ge=1, le=100)


class RealtimeSafetyParams(_Section):
    """Safety layer (:class:`analysis.realtime.safety.SafetyLayer`).

    Attributes
    ----------
    knee_range_deg, ankle_range_deg
        Range of motion the commands are clamped to.
    max_rate_deg_s
        Largest command change per second.
    input_timeout_s
        Watchdog: longer without a good frame is a fault (hold).
    max_abs_angle_deg
        Input angles beyond +-this are implausible.
    knee_safe_deg, ankle_safe_deg
        Safe posture while faulted (both ``null``: hold the last safe command).
    """

    knee_range_deg: Annotated[tuple[float, float], Field(strict=False)]
    ankle_range_deg: Annotated[tuple[float, float], Field(strict=False)]
    max_rate_deg_s: float = Field(gt=0)
    input_timeout_s: float = Field(gt=0)
    max_abs_angle_deg: float = Field(gt=0)
    knee_safe_deg: float | None = None
    ankle_safe_deg: float | None = None


class RealtimeTrainingParams(_Section):
    """Models the notebook trains with ``fit_coordination_model`` (the noise-trained model, its clean twin,
    and the HD model when the Chapter 4 model file is absent).

    Attributes
    ----------
    train_activities
        Activities of the HD training trials (``null``: all but the test subject's).
    max_train_trials, n_val_trials
        Training trials kept (spread over the list) and how many of them validate instead.
    window, hidden_size, num_layers, learning_rate, batch_size, epochs, eval_every, weight_decay
        ``fit_coordination_model`` arguments.
    noise_std_deg, drift_deg_per_sqrt_min, latency_frames
        Real-time-like corruption of the HD inputs of the noise-trained model.
    """

    train_activities: list[str] | None = None
    max_train_trials: int | None = Field(default=None, ge=2)
    n_val_trials: int = Field(ge=1)
    window: int = Field(ge=2, le=200)
    hidden_size: int = Field(ge=1, le=1024)
    num_layers: int = Field(ge=1, le=8)
    learning_rate: float = Field(gt=0)
    batch_size: int = Field(ge=1)
    epochs: int = Field(ge=1)
    eval_every: int = Field(ge=1)
    weight_decay: float = Field(ge=0)
    noise_std_deg: float = Field(ge=0)
    drift_deg_per_sqrt_min: float = Field(ge=0)
    latency_frames: int = Field(ge=0, le=60)


class RealtimeFaultParams(_Section):
    """The fault-injection run (loopback UDP).

    Attributes
    ----------
    nan_at_s, nan_frames
        A burst of NaN input frames.
    spike_at_s, spike_deg
        One frame with an implausible angle.
    dropout_at_s, dropout_s
        Frames not sent at all (stale input).
    duplicate_every, swap_every, truncate_every, wrong_id_every, wrong_count_every
        Every k-th datagram duplicated, sent out of order, truncated, with a wrong id or item count (0: never).
    """

    nan_at_s: float = Field(ge=0)
    nan_frames: int = Field(ge=0)
    spike_at_s: float = Field(ge=0)
    spike_deg: float
    dropout_at_s: float = Field(ge=0)
    dropout_s: float = Field(ge=0)
    duplicate_every: int = Field(ge=0)
    swap_every: int = Field(ge=0)
    truncate_every: int = Field(ge=0)
    wrong_id_every: int = Field(ge=0)
    wrong_count_every: int = Field(ge=0)


class RealtimeParams(_Section):
    """Parameters of the real-time controller stage (``notebooks/07_realtime.ipynb``, ``python -m analysis.realtime``).

    Attributes
    ----------
    seed
        Seed of training, encoder noise and the augmentation.
    torch_threads
        Torch intra-op threads (1: the controller's one core).
    subject, activity
        The unseen treadmill trial used as live input.
    realtime_source, hd_source
        Interim sources of its real-time and HD variants (HD trials also train).
    model_file
        Coordination model to run (``null``: ``analysis.paths.COORDINATION_MODEL_FILE``).
    replay_s
        Seconds of the trial replayed in the experiments (``null``: all).
    skip_s
        Seconds at the start left out of the errors (window filling, actuator leaving its start posture).
    control_rate_hz
        The OSL control loop rate.
    udp_s
        Seconds of the loopback-UDP latency run and of the fault-injection run (real-time pace).
    gain_sweep_kp
        Position stiffnesses (N m / rad) of the stiffness-vs-response sweep.
    max_lag_s
        Search range of the cross-correlation lag.
    progress
        tqdm bars.
    """

    seed: int = Field(ge=0)
    torch_threads: int = Field(ge=1, le=64)
    subject: str = Field(min_length=1)
    activity: str = Field(min_length=1)
    realtime_source: str = Field(min_length=1)
    hd_source: str = Field(min_length=1)
    model_file: str | None = None
    replay_s: float | None = Field(default=None, gt=0)
    skip_s: float = Field(ge=0)
    control_rate_hz: int = Field(ge=10, le=10_000)
    udp_s: float = Field(gt=0)
    gain_sweep_kp: list[float] = Field(min_length=1)
    max_lag_s: float = Field(gt=0)
    progress: bool = False
    plant: RealtimePlantParams
    safety: RealtimeSafetyParams
    training: RealtimeTrainingParams
    faults: RealtimeFaultParams

    @model_validator(mode="after")
    def _check(self) -> RealtimeParams:
        for name in ("knee_range_deg", "ankle_range_deg"):
            lo, hi = getattr(self.safety, name)
            if not lo < hi:
                raise ValueError(f"safety.{name}: lower bound must be below upper bound")
        if any(k <= 0 for k in self.gain_sweep_kp):
            raise ValueError("gain_sweep_kp: stiffnesses must be positive")
        return self


# <<< realtime


# >>> summary: schemas of the summary stage (only its own block is edited by that chapter's work)
class SummaryParams(_Section):
    """Parameters of the summary stage (``python -m analysis.summary build``), the last stage.

    Attributes
    ----------
    allowed_disagreements
        Reference-value id (``analysis/reference/dissertation_values.yaml``) -> the documented reason
        why this run differs from the dissertation there. ``python -m analysis.summary check`` fails on
        every other disagreement, so a value that drifts out of its agreed range is caught.
    require_all_chapters
        ``check`` also fails when a chapter has not written its metrics yet.
    hide_code
        Render the chapter notebooks in the HTML report without their code cells.
    thumb_width_px
        Width of a figure in the report's gallery.
    software_packages
        Packages whose installed versions the report lists.
    nondeterministic
        ``<chapter>.<metric key prefix>`` (e.g. ``ch5.timings_s``) -> why those metrics differ between
        two runs with the same parameters (wall-clock times, latencies). The report lists them, and
        ``python -m analysis.summary diff --known`` leaves them out.
    """

    allowed_disagreements: dict[str, str] = Field(default_factory=dict)
    require_all_chapters: bool = False
    hide_code: bool = False
    thumb_width_px: int = Field(default=360, ge=100, le=1200)
    software_packages: list[str] = Field(default_factory=list)
    nondeterministic: dict[str, str] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _reasons(self) -> SummaryParams:
        # the ids are checked against the reference values by the summary stage itself
        # (importing them here would make every stage depend on them)
        for name in ("allowed_disagreements", "nondeterministic"):
            if any(not reason.strip() for reason in getattr(self, name).values()):
                raise ValueError(f"every entry of {name} needs its reason")
        if any("." not in key for key in self.nondeterministic):
            raise ValueError("nondeterministic keys are <chapter>.<metric key prefix>, e.g. ch5.timings_s")
        return self


# <<< summary


#: Section name -> schema. Each stage's section is registered here, so that
#: every parameter of the study is documented and validated in one module.
SECTIONS: dict[str, type[_Section]] = {
    "methods": MethodsParams,
    "ingest": IngestParams,
    "data": DataParams,
    "synth": SynthParams,
    # >>> chapter sections (one line each)
    "coordination": CoordinationParams,
    "vision": VisionParams,
    "localization": LocalizationParams,
    "modes": ModesParams,
    "realtime": RealtimeParams,
    "summary": SummaryParams,
    # <<< chapter sections
}


def load_raw(path: str | Path = PARAMS_FILE) -> dict[str, Any]:
    """Read ``params.yaml`` as a plain dict; errors name the file and line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise ParameterError(f"{path}: parameter file not found") from exc
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        raise ParameterError(f"{path}:{where}: not valid YAML ({exc})") from exc
    if not isinstance(raw, dict):
        raise ParameterError(f"{path}: expected a mapping at the top level, found {type(raw).__name__}")
    unknown = sorted(set(raw) - set(SECTIONS) - {"profile"})
    if unknown:
        raise ParameterError(f"{path}: unknown top-level key(s) {unknown}; known: ['profile', *{sorted(SECTIONS)}]")
    return raw


def _check_profile(profile: Any) -> str:
    if profile not in PROFILES:
        raise ParameterError(f"profile: expected one of {list(PROFILES)}, got {profile!r}")
    return str(profile)


def resolve(section_values: dict[str, Any], profile: str, section: str = "") -> dict[str, Any]:
    """Base values of a section overlaid with its ``by_profile[profile]`` overrides (nested mappings merged)."""
    values = copy.deepcopy(section_values)
    by_profile = values.pop("by_profile", None) or {}
    if not isinstance(by_profile, dict):
        raise ParameterError(f"{section}.by_profile: expected a mapping of profile -> overrides")
    bad = sorted(set(by_profile) - set(PROFILES))
    if bad:
        raise ParameterError(f"{section}.by_profile: unknown profile(s) {bad}; expected {list(PROFILES)}")
    override = by_profile.get(profile) or {}
    unknown = sorted(set(override) - set(values))
    if unknown:
        raise ParameterError(f"{section}.by_profile.{profile}: override(s) {unknown} for keys not in {section}")
    return _deep_merge(values, copy.deepcopy(override))


def _deep_merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """``override`` on top of ``base``; nested mappings are merged key by key, everything else replaced."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def validate_section(
    section: str, values: dict[str, Any] | None, *, profile: str, path: str | Path = PARAMS_FILE
) -> Any:
    """Validate one section's values and return the typed, frozen parameter object.

    ``values`` may be the resolved section (as papermill injects it) or a raw
    one with ``by_profile``. When ``values`` is ``None`` the section is read
    from ``params.yaml``, so a notebook also runs interactively. Keys missing
    from ``values`` are taken from ``params.yaml``, so a student can override
    a single value.
    """
    profile = _check_profile(profile)
    if section not in SECTIONS:
        raise ParameterError(f"unknown section {section!r}; known: {sorted(SECTIONS)}")
    base = resolve(load_raw(path).get(section, {}), profile, section) if Path(path).exists() else {}
    given = resolve(values, profile, section) if values else {}
    unknown = sorted(set(given) - set(SECTIONS[section].model_fields))
    if unknown:
        raise ParameterError(
            f"{section}.{unknown[0]}: unknown parameter (known: {sorted(SECTIONS[section].model_fields)})"
        )
    return _build(section, {**base, **given})


def _build(section: str, values: dict[str, Any]) -> Any:
    try:
        return SECTIONS[section](**values)
    except ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(p) for p in err["loc"]) or "(section)"
        got = f" (got {err['input']!r})" if "input" in err and not isinstance(err["input"], dict) else ""
        raise ParameterError(f"{section}.{key}: {err['msg']}{got}") from None


def stage_parameters(
    section: str, *, raw: dict[str, Any] | None = None, path: str | Path = PARAMS_FILE, profile: str | None = None
) -> dict[str, Any]:
    """The exact parameters a stage receives: ``{"profile": ..., section: {...resolved...}}``.

    ``profile`` overrides the file's ``profile`` (the notebook smoke tests use
    ``"smoke"`` without editing ``params.yaml``).
    """
    raw = load_raw(path) if raw is None else raw
    profile = _check_profile(raw.get("profile", "default") if profile is None else profile)
    if section not in raw:
        raise ParameterError(f"{path}: section {section!r} missing")
    if section not in SECTIONS:
        raise ParameterError(f"unknown section {section!r}; known: {sorted(SECTIONS)}")
    model = _build(section, resolve(raw[section], profile, section))
    return {"profile": profile, section: model.model_dump(mode="json")}


def set_profile(profile: str, path: str | Path = PARAMS_FILE) -> None:
    """Rewrite only the top-level ``profile:`` line of ``params.yaml`` (comments and layout are kept)."""
    import re

    profile = _check_profile(profile)
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    new, n = re.subn(r"^profile:[^\n#]*", f"profile: {profile}", text, count=1, flags=re.M)
    if n != 1:
        raise ParameterError(f"{path}: no top-level 'profile:' line to set")
    from .atomic import write_text_atomic

    write_text_atomic(path, new)
    load_raw(path)  # still valid


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m analysis.params",
        description="Print a stage's resolved, validated parameters as JSON (valid YAML) for papermill -y; "
        "or, with --set-profile, switch params.yaml to another profile.",
    )
    parser.add_argument("section", nargs="?", choices=sorted(SECTIONS))
    parser.add_argument("--params", default=str(PARAMS_FILE), help="parameter file (default: params.yaml)")
    parser.add_argument("--profile", choices=PROFILES, default=None, help="override the file's profile")
    parser.add_argument("--set-profile", choices=PROFILES, default=None, help="write this profile into the file")
    args = parser.parse_args(argv)
    if args.set_profile:
        set_profile(args.set_profile, args.params)
        print(f"{args.params}: profile: {args.set_profile}")
        return 0
    if args.section is None:
        parser.error("a section is required (or --set-profile)")
    try:
        print(json.dumps(stage_parameters(args.section, path=args.params, profile=args.profile), sort_keys=True))
    except ParameterError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
