"""Readers for the instruments' real formats and the canonical trial model.

Every reader returns an :class:`~analysis.io.trial.Trial` (kinematics indexed
by ``time_s`` with canonical ``(joint, plane)`` columns, see
:mod:`analysis.io.constants`) or a stream attached to one, and raises
:class:`~analysis.io.errors.DataFormatError` naming the file, the place and
what was expected for bad input. Each source layout has a
:class:`~analysis.io.dataset.Dataset` that indexes it and loads lazily.

========================  ==============================================  ==========================
format                    reader                                          dataset
========================  ==============================================  ==========================
Xsens MVNX (v3, v4)       :func:`~analysis.io.mvnx.read_mvnx`             :class:`~analysis.io.mvnx.MvnxDataset`
lab CSV export            :func:`~analysis.io.lab.read_lab_trial`         :class:`~analysis.io.lab.LabDataset`
BVH, ASF/AMC              :func:`~analysis.io.bvh.read_bvh`,              :class:`~analysis.io.public_mocap.PublicMocapDataset`
                          :func:`~analysis.io.acclaim.read_asf_amc`
Pupil Labs Core           :func:`~analysis.io.pupil.read_pupil`
poses (ROS bag, CSV log)  :func:`~analysis.io.poses.read_pose_bag`,
                          :func:`~analysis.io.poses.read_pose_csv`
interim parquet           :func:`~analysis.io.interim.read_trial_parquet`  :class:`~analysis.io.interim.InterimDataset`
========================  ==============================================  ==========================

Suit-camera synchronisation: :func:`~analysis.io.sync.match_video_to_kinematics`.
Rotations, forward kinematics and the canonical joint angles the mocap readers
share: :mod:`analysis.io.kinematics` (and :mod:`analysis.io.mocap_angles` for
a parsed recording); the public mocap's licences and credits:
:data:`~analysis.io.mocap_credits.COLLECTIONS`.
The heavier readers are imported on first use (``from analysis.io import read_mvnx`` works).
"""

from __future__ import annotations

import importlib
from typing import Any

from .constants import JOINTS, PLANES, kinematics_columns
from .dataset import Dataset
from .errors import DataFormatError
from .trial import PoseStreams, Trial, VideoStream, check_timestamps

_LAZY = {
    "read_mvnx": "mvnx",
    "write_mvnx": "mvnx",
    "MvnxDataset": "mvnx",
    "read_lab_trial": "lab",
    "write_lab_trial": "lab",
    "LabDataset": "lab",
    "read_bvh": "bvh",
    "parse_bvh": "bvh",
    "BvhMotion": "bvh",
    "detect_prepended_pose": "bvh",
    "pose_steps_deg": "bvh",
    "read_asf_amc": "acclaim",
    "parse_asf": "acclaim",
    "parse_amc": "acclaim",
    "AsfSkeleton": "acclaim",
    "AmcMotion": "acclaim",
    "euler_matrices": "kinematics",
    "zxy_angles": "kinematics",
    "joint_angles": "mocap_angles",
    "joint_positions": "mocap_angles",
    "segment_alignment": "mocap_angles",
    "PublicMocapDataset": "public_mocap",
    "COLLECTIONS": "mocap_credits",
    "normalise_activity": "public_mocap",
    "read_pupil": "pupil",
    "write_pupil_recording": "pupil",
    "PupilVideo": "pupil",
    "match_video_to_kinematics": "sync",
    "read_pose_bag": "poses",
    "read_pose_csv": "poses",
    "write_pose_bag": "poses",
    "write_pose_csv": "poses",
    "align_poses": "poses",
    "read_trial_parquet": "interim",
    "write_trial_parquet": "interim",
    "InterimDataset": "interim",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "JOINTS",
    "PLANES",
    "Dataset",
    "DataFormatError",
    "PoseStreams",
    "Trial",
    "VideoStream",
    "check_timestamps",
    "kinematics_columns",
    *_LAZY,
]
