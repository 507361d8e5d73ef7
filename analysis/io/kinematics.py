"""Rotations, Euler conventions, forward kinematics and canonical joint angles shared by the mocap readers.

* :func:`euler_matrices` and :func:`zxy_angles`: stacks of 3x3 rotation
  matrices from and to Euler angles (intrinsic upper-case, extrinsic
  lower-case sequences, the :mod:`scipy.spatial.transform` convention; scipy
  is the reference in the tests).
* ``_Chain``: local rotations and offsets of a tree of segments, with forward
  kinematics (world orientations and positions). :mod:`analysis.io.bvh` and
  :mod:`analysis.io.acclaim` build one from a parsed file.
* ``_kinematics_frame``: the canonical joint angles (ZXY Euler, degrees,
  flexion / abduction / internal rotation positive, see
  :mod:`analysis.io.constants`) of a chain under a skeleton table of
  :mod:`analysis.io.skeletons`.

:mod:`analysis.io.mocap_angles` offers the same for a parsed recording
(:func:`~analysis.io.mocap_angles.joint_angles`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .constants import COLUMN_LEVELS, JOINTS, PLANES, TIME_INDEX
from .errors import DataFormatError
from .skeletons import SKELETONS, JointMap, SkeletonMap, detect_skeleton

__all__ = ["euler_matrices", "zxy_angles"]


# ---------------------------------------------------------------------------
# rotation helpers (stacks of 3x3 matrices; scipy is the reference in the tests)
# ---------------------------------------------------------------------------
#: Decimals (of a degree) the canonical joint angles are rounded to: 1e-9 deg, far below any motion capture's
#: precision, far above the last-bit differences of numpy's alignment-dependent SIMD loops.
ANGLE_DECIMALS = 9


def _elementary(axis: str, deg: np.ndarray) -> np.ndarray:
    """``(n, 3, 3)`` rotations by ``deg`` about the X, Y or Z axis."""
    r = np.radians(np.asarray(deg, dtype=float))
    c, s = np.cos(r), np.sin(r)
    m = np.zeros((r.size, 3, 3))
    i = "XYZ".index(axis.upper())
    j, k = (i + 1) % 3, (i + 2) % 3
    m[:, i, i] = 1.0
    m[:, j, j] = c
    m[:, k, k] = c
    m[:, j, k] = -s
    m[:, k, j] = s
    return m


def euler_matrices(seq: str, angles_deg: np.ndarray) -> np.ndarray:
    """Rotation matrices for intrinsic Euler angles: ``seq='ZXY'`` gives ``Rz @ Rx @ Ry``.

    ``angles_deg`` is ``(n, len(seq))`` in the order of ``seq``; lower-case
    ``seq`` means extrinsic (fixed) axes, i.e. ``'xyz'`` gives ``Rz @ Ry @ Rx``,
    the same convention as :meth:`scipy.spatial.transform.Rotation.from_euler`.

    Examples
    --------
    >>> m = euler_matrices("ZXY", np.array([[90.0, 0.0, 0.0]]))
    >>> np.round(m[0] @ [1.0, 0.0, 0.0], 6).tolist()
    [0.0, 1.0, 0.0]
    """
    angles = np.asarray(angles_deg, dtype=float)
    if angles.ndim == 1:
        angles = angles[:, None] if len(seq) == 1 else angles[None, :]
    if seq.islower():
        seq, angles = seq[::-1].upper(), angles[:, ::-1]
    out = _elementary(seq[0], angles[:, 0])
    for k in range(1, len(seq)):
        out = out @ _elementary(seq[k], angles[:, k])
    return out


def zxy_angles(m: np.ndarray) -> np.ndarray:
    """Intrinsic ZXY Euler angles (degrees) of ``(n, 3, 3)`` matrices: ``m = Rz(a) @ Rx(b) @ Ry(c)``.

    Returns ``(n, 3)`` columns ``a, b, c`` with ``b`` in [-90, 90]. At
    ``|b| = 90`` (gimbal lock) ``c`` is set to 0.

    Examples
    --------
    >>> zxy_angles(euler_matrices("ZXY", np.array([[30.0, -20.0, 10.0]]))).round(6).tolist()
    [[30.0, -20.0, 10.0]]
    """
    sb = np.clip(m[:, 2, 1], -1.0, 1.0)
    b = np.arcsin(sb)
    a = np.arctan2(-m[:, 0, 1], m[:, 1, 1])
    c = np.arctan2(-m[:, 2, 0], m[:, 2, 2])
    lock = np.abs(sb) > 1.0 - 1e-12
    if lock.any():  # only a + c (or a - c) is defined; put it all in a
        a[lock] = np.arctan2(m[lock, 1, 0], m[lock, 0, 0])
        c[lock] = 0.0
    return np.degrees(np.column_stack([a, b, c]))


# ---------------------------------------------------------------------------
# forward kinematics shared by both formats
# ---------------------------------------------------------------------------
@dataclass
class _Chain:
    """Local rotations of a tree of segments, enough for forward kinematics.

    ``local[name]`` is the ``(n_frames, 3, 3)`` rotation of the segment's
    frame relative to its parent's; ``offset[name]`` the segment origin in
    the parent frame (``(3,)`` or per frame ``(n_frames, 3)``);
    ``root_position`` the root translation per frame. ``dof_axes`` and
    ``dof_values`` describe each segment's rotational DOFs (axes in its own
    frame, values in degrees) and ``fixed`` a constant rotation applied
    before them (ASF: ``C_parent.T @ C_bone``).
    """

    parents: dict[str, str | None]
    local: dict[str, np.ndarray]
    offset: dict[str, np.ndarray]
    root_position: np.ndarray
    n_frames: int
    dof_axes: dict[str, list[np.ndarray]] = field(default_factory=dict)
    dof_values: dict[str, np.ndarray] = field(default_factory=dict)
    fixed: dict[str, np.ndarray] = field(default_factory=dict)

    def global_rotations(self, names: Iterable[str]) -> dict[str, np.ndarray]:
        """World orientation ``(n_frames, 3, 3)`` of each named segment (and its ancestors)."""
        out: dict[str, np.ndarray] = {}

        def get(n: str) -> np.ndarray:
            if n not in out:
                p = self.parents[n]
                out[n] = self.local[n] if p is None else get(p) @ self.local[n]
            return out[n]

        for n in names:
            get(n)
        return out

    def global_positions(self, names: Iterable[str]) -> dict[str, np.ndarray]:
        """Joint origins in the world frame, per frame (file units)."""
        names = list(names)
        needed: list[str] = []
        for n in names:
            chain = [n]
            while self.parents[chain[-1]] is not None:
                chain.append(self.parents[chain[-1]])
            needed.extend(chain)
        rots = self.global_rotations(needed)
        pos: dict[str, np.ndarray] = {}

        def get(n: str) -> np.ndarray:
            if n not in pos:
                p = self.parents[n]
                pos[n] = self.root_position if p is None else get(p) + _apply(rots[p], self.offset[n])
            return pos[n]

        return {n: get(n) for n in names}


def _apply(rot: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate a vector (or one vector per frame) by ``(n, 3, 3)`` matrices."""
    return np.einsum("nij,nj->ni", rot, np.broadcast_to(v, (rot.shape[0], 3)))


class _LazyRotations(dict):
    """``joint -> (n, 3, 3)`` local rotations computed on first access (a skeleton needs only some joints)."""

    def __init__(self, compute, names: Iterable[str]):
        super().__init__()
        self._compute = compute
        self._names = set(names)

    def __missing__(self, key: str) -> np.ndarray:
        if key not in self._names:
            raise KeyError(key)
        value = self[key] = self._compute(key)
        return value


# ---------------------------------------------------------------------------
# canonical joint angles
# ---------------------------------------------------------------------------
def _unwrap_deg(a: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.radians(a), axis=0))


def _single_dof_angle(chain: _Chain, jm: JointMap) -> tuple[int, np.ndarray] | None:
    """``(plane index, angle)`` when the joint is one DOF about an anatomical axis, else ``None``.

    Then the canonical angle is the raw channel value times a sign: exact and
    never wrapped (CMU knee angles above 180 deg stay above 180 deg).
    """
    d, p = jm.distal.segment, jm.proximal.segment
    if chain.parents.get(d) != p or len(chain.dof_axes.get(d, [])) != 1:
        return None
    pre = chain.fixed.get(d, np.eye(3))
    ap, ad = jm.proximal.matrix(), jm.distal.matrix()
    if not np.allclose(ap.T @ pre @ ad, np.eye(3), atol=1e-6):
        return None
    axis = ad.T @ chain.dof_axes[d][0]  # DOF axis in the distal anatomical frame
    k = int(np.argmax(np.abs(axis)))
    if abs(abs(axis[k]) - 1.0) > 1e-6:
        return None
    # anatomical axis k: 0 anterior (Frontal), 1 superior (Transverse), 2 right (Sagittal)
    return k, np.sign(axis[k]) * chain.dof_values[d][:, 0]


def _kinematics_frame(chain: _Chain, skeleton: SkeletonMap, frame_time_s: float) -> tuple[pd.DataFrame, list[str]]:
    """Canonical joint angles (degrees) for every table joint whose segments exist."""
    present = [
        jm for jm in skeleton.joints if jm.proximal.segment in chain.parents and jm.distal.segment in chain.parents
    ]
    skipped = [jm.joint for jm in skeleton.joints if jm not in present]
    rots = chain.global_rotations({s for jm in present for s in (jm.proximal.segment, jm.distal.segment)})
    cols: dict[tuple[str, str], np.ndarray] = {}
    for jm in present:
        direct = _single_dof_angle(chain, jm)
        # J = F_prox.T @ F_dist with F = G @ A (anatomical frames in world coordinates)
        rel = np.swapaxes(rots[jm.proximal.segment], 1, 2) @ rots[jm.distal.segment]
        zxy = zxy_angles(jm.proximal.matrix().T @ rel @ jm.distal.matrix())  # a: right, b: anterior, c: superior
        by_plane = _unwrap_deg(np.column_stack([zxy[:, 1], zxy[:, 2], zxy[:, 0]]))  # Frontal, Transverse, Sagittal
        if direct is not None:
            k, values = direct
            by_plane = np.zeros_like(by_plane)
            by_plane[:, k] = values
        for k, plane in enumerate(PLANES):
            if plane in jm.planes:
                cols[(jm.joint, plane)] = jm.signs[k] * by_plane[:, k]
    order = [(j, p) for j in JOINTS for p in PLANES if (j, p) in cols]
    index = pd.Index(np.arange(chain.n_frames) * frame_time_s, name=TIME_INDEX)
    columns = pd.MultiIndex.from_arrays([[c[0] for c in order], [c[1] for c in order]], names=list(COLUMN_LEVELS))
    data = np.column_stack([cols[c] for c in order]) if order else np.zeros((chain.n_frames, 0))
    # numpy's SIMD loops (matmul, trigonometry) round the elements they peel for memory alignment differently,
    # so the same file read twice can differ in the last bit (seen: 1e-16 deg); rounding far below any mocap
    # precision makes the angles, and everything computed from them, the same on every run
    data = np.round(data, ANGLE_DECIMALS) + 0.0  # + 0.0: no negative zeros
    return pd.DataFrame(data, index=index, columns=columns), skipped


def _resolve_skeleton(skeleton: str | SkeletonMap, names: Iterable[str], fmt: str, path) -> SkeletonMap:
    if isinstance(skeleton, SkeletonMap):
        return skeleton
    if skeleton == "auto":
        try:
            return detect_skeleton(names, fmt)
        except ValueError as exc:
            raise DataFormatError(path, "hierarchy", "the joint names of a known skeleton", str(exc)) from None
    if skeleton not in SKELETONS:
        raise ValueError(f"unknown skeleton {skeleton!r}; known: {sorted(SKELETONS)}")
    sk = SKELETONS[skeleton]
    missing = sorted(sk.signature - set(names))
    if missing:
        raise DataFormatError(path, "hierarchy", f"the joints of skeleton {sk.name!r}", f"no {missing}")
    return sk
