# The one home of every parameter of the study.
#
# `profile` selects the sizes each section defines under `by_profile`:
#   smoke   - minutes on a laptop; what `make test` and CI run
#   default - what `make reproduce` runs (2-core machine, well under an hour per chapter)
#   full    - the dissertation's sizes (e.g. 500 LSTM epochs, leave-one-trial-out)
# Switch with `make reproduce PROFILE=full` or `dvc exp run -S profile=full`.
# Each stage depends on `profile` and on its own section only.
# Schemas, ranges and meanings: analysis/params.py.
profile: default

# Chapter-independent statistics (notebooks/00_methods_statistics.ipynb):
# the worked examples are fixed; the seeded simulation shows how often TOST
# with the dissertation's +/-3 deg bounds declares equivalence with 10 subjects.
methods:
  alpha: 0.05
  tost_low_deg: -3.0
  tost_high_deg: 3.0
  n_subjects: 10
  sd_diff_deg: 2.0
  n_simulations: 4000
  true_diff_step_deg: 0.25
  seed: 20240614
  by_profile:
    smoke:
      n_simulations: 300
      true_diff_step_deg: 0.75
    full:
      n_simulations: 40000

# The synthetic cohort (python -m analysis.synth generate -> data/raw/synthetic), the embedded default data.
# Calibrated to published biomechanics only. full = the dissertation's sizes: 65 subjects (11 level walking
# with stops, 44 stairs, 10 CHAMP), 10-15 min trials, one unseen treadmill subject; 10 terrain subjects.
synth:
  seed: 20240501
  n_jobs: 2
  coordination:
    n_corridor: 4
    n_stairs: 6
    n_champ: 4
    trial_minutes: [2.5, 3.5]
    treadmill_minutes: 3.0
  terrain:
    n_subjects: 5
    trial_minutes: [3.0, 4.0]
    formats: [lab, mvnx]
    reserve_generalisation_subject: true
    video_fps: 10.0      # the real world camera: 30 Hz; Chapter 6 samples 5 Hz
    video_width: 160
    video_height: 120
  course:
    n_subjects: 3
    n_trials: 2
    laps: 2
    # Tango-like error model (analysis.synth.course.TangoErrorModel; full derivation in its docstring).
    # Calibrated to a well-mapped visual-inertial system on EuRoC V1_02 (Burri et al. 2016; ~1 m/s):
    # 6-8 cm RMS, 6-10 mm per-axis jitter, p99 frame-to-frame change 18-40 mm, jumps 8-18 cm.
    # map_factor (1 lap >> 4 ~ 8 laps) and speed_exponent follow the dissertation's qualitative
    # findings (judgements, not fits); latency and swing terms are assumptions.
    error_model:
      jitter_sd_m: 0.006
      drift_rw_m_per_sqrt_s: 0.012
      reloc_rate_hz: 0.2
      reloc_residual_sd_m: 0.02
      map_bias_sd_m: 0.02
      map_bias_tau_s: 6.0
      latency_s: 0.02
      swing_omega_threshold_rad_s: 5.0
      swing_error_m_per_rad_s: 0.004
      swing_error_smoothing_s: 0.05
      swing_dropout_prob: 0.15
      orientation_noise_deg: 0.5
      reference_speed_m_s: 1.0
      speed_exponent: 1.0
      map_factor: {"1": 2.2, "4": 1.08, "8": 1.0}
  by_profile:
    smoke:
      coordination: {n_corridor: 2, n_stairs: 2, n_champ: 2, trial_minutes: [0.5, 0.6], treadmill_minutes: 0.5}
      terrain: {n_subjects: 3, trial_minutes: [0.8, 1.0], formats: [lab, mvnx], reserve_generalisation_subject: true,
                video_fps: 5.0, video_width: 160, video_height: 120}
      course: {n_subjects: 1, n_trials: 1, laps: 1}
    full:
      coordination: {n_corridor: 11, n_stairs: 44, n_champ: 10, trial_minutes: [10.0, 15.0], treadmill_minutes: 10.0}
      terrain: {n_subjects: 10, trial_minutes: [10.0, 15.0], formats: [lab, mvnx], reserve_generalisation_subject: true,
                video_fps: 30.0, video_width: 320, video_height: 240}
      course: {n_subjects: 8, n_trials: 10, laps: 2}

# Raw sources -> data/interim (python -m analysis.io.ingest; one DVC stage per source).
# Point a new source at real recordings (layout mvnx or lab) and `make reproduce` reads them.
ingest:
  sources:
    synthetic_coordination_hd:
      layout: mvnx
      root: data/raw/synthetic/coordination/hd
      data_source: synthetic cohort
    synthetic_coordination_realtime:
      layout: mvnx
      root: data/raw/synthetic/coordination/realtime
      data_source: synthetic cohort
    synthetic_terrain:
      layout: lab
      root: data/raw/synthetic/terrain/lab
      data_source: synthetic cohort
    public_mocap:
      layout: public_mocap
      root: ../shared/data/mocap
  max_trials_per_source: null
  on_error: raise
  gap_factor: 1.5
  by_profile:
    smoke:
      max_trials_per_source: 8

# Data overview and QC (notebooks/01_data.ipynb).
data:
  sources: [synthetic_coordination_hd, synthetic_terrain, public_mocap]
  overview_channels:
    - [jRightHip, Sagittal]
    - [jRightKnee, Sagittal]
    - [jRightAnkle, Sagittal]
    - [jRightHip, Frontal]
    - [jLeftKnee, Sagittal]
    - [jRightShoulder, Sagittal]
  cycle_reference: [jLeftKnee, Sagittal]
  min_peak_distance_s: null   # null: 0.7 x the stride period from the autocorrelation
  min_prominence_deg: 15.0
  min_cycle_s: 0.4
  max_cycle_s: 2.5
  max_relative_deviation: 0.3
  max_missing_pct: 1.0
  max_gap_s: 0.1
  rate_tolerance: 0.02
  reference_subjects: 6
  reference_seed: 7
  reference_walk_m: 60.0
  reference_run_m: 120.0
  by_profile:
    smoke:
      reference_subjects: 2
      reference_walk_m: 25.0
      reference_run_m: 40.0

# >>> localization
# <<< localization

# >>> coordination
# <<< coordination

# >>> modes
# <<< modes

# >>> vision
# <<< vision

# >>> realtime
# <<< realtime

# >>> summary
# <<< summary
