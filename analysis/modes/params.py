"""The parameter schema of the ``modes`` section of ``params.yaml``.

Read by the Chapter 5 stage (``notebooks/05_unsupervised_modes.ipynb``).
Only this stage imports this module (``analysis.params.REGISTRY`` names it and
imports it when the section is validated), so editing it reruns only this stage.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from ..params_base import Channel, Section

__all__ = ["ModesParams"]


ManualClass = Literal["flat", "stair_ascent", "stair_descent"]


PercentRange = Annotated[tuple[float, float], Field(strict=False)]


class ModesParams(Section):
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
        from ..io.constants import JOINTS, PLANES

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
