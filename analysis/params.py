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
# <<< localization


# >>> coordination: schemas of Chapter 4 (only its own block is edited by that chapter's work)
# <<< coordination


# >>> modes: schemas of Chapter 5 (only its own block is edited by that chapter's work)
# <<< modes


# >>> vision: schemas of Chapter 6 (only its own block is edited by that chapter's work)
# <<< vision


# >>> realtime: schemas of Chapter 7 (only its own block is edited by that chapter's work)
# <<< realtime


# >>> summary: schemas of the summary stage (only its own block is edited by that chapter's work)
# <<< summary


#: Section name -> schema. Each stage's section is registered here, so that
#: every parameter of the study is documented and validated in one module.
SECTIONS: dict[str, type[_Section]] = {
    "methods": MethodsParams,
    "ingest": IngestParams,
    "data": DataParams,
    "synth": SynthParams,
    # >>> chapter sections (one line each)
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


def validate_section(section: str, values: dict[str, Any] | None, *, profile: str, path: str | Path = PARAMS_FILE) -> Any:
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
        raise ParameterError(f"{section}.{unknown[0]}: unknown parameter (known: {sorted(SECTIONS[section].model_fields)})")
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
