"""Head-camera renderer: poses, geometry of the picture, stairs lead time, colour statistics, video I/O."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.io.pupil import read_pupil
from analysis.io.sync import match_video_to_kinematics
from analysis.synth import camera as cam
from analysis.synth.generator import generate

STAIRS = ("stair_ascent", "stair_descent")


@pytest.fixture(scope="module")
def building():
    return generate("building_route", 60, seed=1)


@pytest.fixture(scope="module")
def poses(building):
    t = np.arange(0.0, building.truth.index[-1], 1 / 15)
    return cam.camera_poses(building.truth, building.hd.metadata["height_m"], t, seed=0)


def corridor_scene() -> dict:
    keys = (
        "floors",
        "ceilings",
        "walls",
        "doors",
        "stair_flights",
        "landings",
        "handrails",
        "chairs",
        "desks",
        "cones",
        "equipment",
    )
    s = {k: [] for k in keys}
    s.update(type="corridor", building="A", style={}, layout={}, bounds=[0, -1.2, 0, 12, 1.2, 2.8])
    s["floors"] = [{"id": "f", "polygon": [[0, -1.2], [12, -1.2], [12, 1.2], [0, 1.2]], "z": 0.0, "label": "corridor"}]
    s["ceilings"] = [{"id": "c", "polygon": [[0, -1.2], [12, -1.2], [12, 1.2], [0, 1.2]], "z": 2.8, "label": "c"}]
    for y in (-1.2, 1.2):
        s["walls"].append(
            {
                "start": [0, y],
                "end": [12, y],
                "z_bottom": 0.0,
                "height_m": 2.8,
                "thickness_m": 0.15,
                "label": "corridor",
                "doors": [],
            }
        )
    for x in (0.0, 12.0):
        s["walls"].append(
            {
                "start": [x, -1.2],
                "end": [x, 1.2],
                "z_bottom": 0.0,
                "height_m": 2.8,
                "thickness_m": 0.15,
                "label": "end",
                "doors": [],
            }
        )
    return s


def one_pose(x=2.0, y=0.0, z=1.65, yaw=0.0, pitch_deg=20.0) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "x_m": [x],
            "y_m": [y],
            "z_m": [z],
            "yaw_rad": [yaw],
            "pitch_rad": [np.radians(pitch_deg)],
            "roll_rad": [0.0],
            "floor_z_m": [0.0],
        },
        index=pd.Index([0.0], name="time_s"),
    )


def test_corridor_view_floor_below_walls_at_sides():
    frame, kinds = next(cam.render(corridor_scene(), one_pose(), width=80, height=60, return_ids=True))
    assert frame.shape == (60, 80, 3) and frame.dtype == np.uint8 and kinds.shape == (60, 80)
    bottom = kinds[45:, 25:55]
    assert np.mean(bottom == cam.FLOOR) > 0.95
    assert np.mean(kinds[10:50, :4] == cam.WALL) > 0.9 and np.mean(kinds[10:50, -4:] == cam.WALL) > 0.9
    assert np.mean(kinds[:3, 30:50] == cam.CEILING) > 0.9
    assert not np.any(kinds == cam.NONE)  # a closed corridor: every ray hits something within 15 m
    # the far end of the corridor sits near the horizon, above the image centre when pitched down
    assert np.mean(kinds[:30] == cam.FLOOR) < np.mean(kinds[30:] == cam.FLOOR)


def test_same_seed_same_frames_other_seed_other(building, poses):
    sel = poses.iloc[100:106]
    a = np.stack(list(cam.render(building.route.scene, sel, seed=3)))
    b = np.stack(list(cam.render(building.route.scene, sel, seed=3)))
    c = np.stack(list(cam.render(building.route.scene, sel, seed=4)))
    assert a.shape == (6, 120, 160, 3) and a.dtype == np.uint8
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.std() > 10  # texture, shading and noise: not a flat colour


def test_camera_height_and_pitch_plausible(building, poses):
    h = building.hd.metadata["height_m"]
    above = poses["z_m"] - poses["floor_z_m"]
    assert abs(above.median() - 0.93 * h) < 0.03
    moving = poses["speed_m_s"] > 0.8
    bob = (above[moving] - above[moving].rolling(15, center=True, min_periods=1).mean()).abs()
    assert 0.005 < bob.quantile(0.9) < 0.04  # cm-scale bob, not more
    pitch = np.degrees(poses["pitch_rad"])
    assert pitch.between(5, 50).all()
    assert 20 < pitch[moving].median() < 45
    standing = poses["speed_m_s"] < 0.05
    if standing.any():
        assert abs(pitch[standing].median() - 15) < 4
    # the camera z follows the stairs: it spans the storeys of the route
    assert poses["floor_z_m"].max() - poses["floor_z_m"].min() > 2.0
    np.testing.assert_allclose(np.interp(poses.index, building.truth.index, building.truth["z_m"]), poses["floor_z_m"])


def _leads(truth: pd.DataFrame, t: np.ndarray, visible: np.ndarray) -> list[float]:
    terr = truth["terrain"].to_numpy()
    tt = truth.index.to_numpy()
    stair = np.isin(terr, STAIRS)
    out = []
    for i in np.flatnonzero(stair[1:] & ~stair[:-1]) + 1:
        if tt[i] < 2.0:
            continue
        j = np.searchsorted(t, tt[i]) - 1
        while j >= 0 and visible[j]:
            j -= 1
        out.append(float(tt[i] - t[j + 1]))
    return out


def test_stairs_visible_before_the_terrain_switch(building, poses):
    vis = cam.stairs_visible(building.route.scene, poses)
    leads = _leads(building.truth, poses.index.to_numpy(), vis)
    assert len(leads) >= 2
    assert leads[0] > 0.8 and max(leads) > 1.5  # entering the stairwell: stairs seen well before the first step
    assert min(leads) > 0.5  # also after the turn on a mid landing
    flat = np.isin(np.asarray(building.truth["terrain"].reindex(poses.index, method="nearest")), ["flat_classroom"])
    assert vis[flat].mean() < 0.2  # in the classroom, stairs are (almost) never in view


def test_stair_colours_overlap_flat_colours_across_buildings():
    stair_means, flat_means = [], []
    for b, seed in (("A", 21), ("B", 22), ("C", 23)):
        g = generate("building_route", 60, seed=seed, building=b)
        t = np.arange(0.0, g.truth.index[-1], 1 / 3)
        p = cam.camera_poses(g.truth, g.hd.metadata["height_m"], t, seed=seed)
        frac = cam.stairs_visible(g.route.scene, p, width=40, height=30, return_fraction=True)
        frames = np.stack(list(cam.render(g.route.scene, p, width=64, height=48, seed=seed))).astype(float)
        means = frames.reshape(len(p), -1, 3).mean(1)
        assert (frac > 0.3).sum() >= 3 and (frac == 0).sum() >= 3
        stair_means.append(means[frac > 0.3].mean(0))
        flat_means.append(means[frac == 0].mean(0))
    stair_means, flat_means = np.array(stair_means), np.array(flat_means)
    gap = np.abs(stair_means.mean(0) - flat_means.mean(0))  # per channel, pooled over buildings
    spread = np.concatenate([stair_means, flat_means]).std(0)  # across buildings
    assert np.all(gap < spread), (gap, spread)


def test_write_trial_video_round_trip(tmp_path):
    g = generate("corridor_walking", 20, seed=3)
    folder, offset = cam.write_trial_video(g, tmp_path / "rec", fps=15.0, width=64, height=48, seed=5)
    assert 0.5 <= offset <= 1.5
    video = read_pupil(folder)
    n = int(np.floor((g.truth.index[-1] + offset) * 15.0)) + 1
    assert len(video) == n and video.shape == (48, 64, 3)
    np.testing.assert_allclose(video.timestamps_s, np.arange(n) / 15.0, atol=1e-9)
    # re-render the same frames and compare with the decoded video
    kin_t = np.arange(n) / 15.0 - offset
    p = cam.camera_poses(g.truth, g.hd.metadata["height_m"], kin_t, seed=5)
    frames = list(cam.render(g.route.scene, p.iloc[:40], width=64, height=48, seed=5))
    for k in (0, 20, 39):
        assert np.abs(video.frame(k).astype(float) - frames[k]).mean() < 8
    # camera started before the suit: after removing the offset, video frames match the kinematics
    res = match_video_to_kinematics(video.timestamps_s - offset, g.truth.index.to_numpy())
    assert res is not None
    _, offset2 = cam.write_trial_video(g, tmp_path / "rec2", fps=15.0, width=64, height=48, seed=5)
    assert offset2 == offset
    video.close()
