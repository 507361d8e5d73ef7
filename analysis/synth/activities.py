"""The activities of the synthetic cohort: one route builder per activity, and :func:`build_route`.

Each builder draws the scene of its activity (corridor, classroom, stairwell, CHAMP gym, treadmill lab, a
whole building) from the random generator and fills the target duration with segments through it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from .buildings import (
    BUILDINGS,
    CHAMP_REST_S,
    DOOR_DURATION_S,
    DOOR_STANDOFF_M,
    EDGREN_CONE_SPACING_M,
    EDGREN_N_CONES,
    EDGREN_TEST_S,
    ILLINOIS_CONE_SPACING_M,
    ILLINOIS_LENGTH_M,
    ILLINOIS_WIDTH_M,
    STOP_DURATION_S,
    TRAINING_BUILDINGS,
    TTEST_FORWARD_M,
    TTEST_SIDE_M,
    TTEST_TOUCH_OFFSET_M,
)
from .classroom import Classroom
from .route_builder import RouteBuilder, uniform_rounded
from .route_model import Route, Segment, speed_for, wrap_angle
from .scene import Frame, SceneBuilder, rect
from .stairwell import Stairwell

__all__ = ["ACTIVITIES", "build_route", "route_for_activity"]

ACTIVITIES = (
    "corridor_walking",
    "classroom_walking",
    "stairs",
    "champ_edgren",
    "champ_illinois",
    "champ_ttest",
    "treadmill",
    "building_route",
)


def _door_time(rng: np.random.Generator) -> float:
    return uniform_rounded(rng, DOOR_DURATION_S, 2)


def _corridor_walking(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    p = BUILDINGS[building]
    L = round(float(rng.uniform(30.0, 60.0)), 1)
    W = uniform_rounded(rng, p["corridor_width_m"], 2)
    ceil = uniform_rounded(rng, p["ceiling_m"], 2)
    sc = SceneBuilder("corridor", building)
    sc.floor("corridor", rect(0.0, -W / 2, L, W / 2), 0.0, "corridor")
    sc.ceiling(rect(0.0, -W / 2, L, W / 2), ceil)
    south = sc.wall([0.0, -W / 2], [L, -W / 2], 0.0, ceil, "corridor_side")
    north = sc.wall([L, W / 2], [0.0, W / 2], 0.0, ceil, "corridor_side")
    sc.wall([0.0, W / 2], [0.0, -W / 2], 0.0, ceil, "corridor_end")
    sc.wall([L, -W / 2], [L, W / 2], 0.0, ceil, "corridor_end")
    sc.side_doors(rng, south, 1.5, L - 2.0, -W / 2, 0.0, 1.0, "S")
    sc.side_doors(rng, north, 1.5, L - 2.0, W / 2, 0.0, -1.0, "N")
    r = W / 4
    x_lo, x_hi = 0.6 + r, L - 0.6 - r
    sc.d["layout"] = {
        "corridor": {
            "origin": [0.0, 0.0],
            "heading": 0.0,
            "length_m": L,
            "width_m": W,
            "ceiling_m": ceil,
            "lanes_y_m": [-W / 4, W / 4],
            "u_turn_radius_m": r,
            "u_turn_x_m": [x_lo, x_hi],
        }
    }
    doors = {
        "S": [d for d in sc.d["doors"] if d["id"].startswith("S")],
        "N": [d for d in sc.d["doors"] if d["id"].startswith("N")],
    }

    b = RouteBuilder(x_lo, -W / 4, 0.0, 0.0, speed)
    t = b.turtle
    stop_mean = float(rng.uniform(12.0, 25.0))
    p_door = float(rng.uniform(0.15, 0.3))
    sf = uniform_rounded(rng, (0.9, 1.1))
    next_stop = float(rng.exponential(stop_mean))
    east = True
    done = False
    while not done and b.elapsed("walk", sf) < T:
        y = -W / 4 if east else W / 4
        dirn = 1.0 if east else -1.0
        x0 = float(t.xy[0])
        x_end = x_hi if east else x_lo
        pass_len = abs(x_end - x0)
        events: list[tuple[float, str, str | None]] = []
        pos = next_stop
        while pos < pass_len:
            events.append((pos, "stop", None))
            pos += float(rng.exponential(stop_mean))
        next_stop = pos - pass_len
        for door in doors["S" if east else "N"]:
            s = (door["position"][0] - x0) * dirn
            if 0.0 < s < pass_len and rng.random() < p_door:
                events.append((s, "door", door["id"]))
        events.sort(key=lambda e: e[0])
        last = -math.inf
        for s, kind, ref in events:
            if s < 0.8 or s > pass_len - 0.8 or s - last < 1.5:
                continue
            last = s
            t.advance_to(x0 + dirn * s, y)
            b.path("walk", "flat_corridor", speed_factor=sf)
            sf = uniform_rounded(rng, (0.9, 1.1))
            if kind == "stop":
                b.stay("stop", "standing", uniform_rounded(rng, STOP_DURATION_S, 2), flexible=True)
            else:
                b.stay("door", "door", _door_time(rng), heading=t.heading - math.pi / 2, ref=ref)
            if b.time >= T:
                done = True
                break
        if not done:
            t.advance_to(x_end, y)
            t.arc(r, math.pi)
            east = not east
    b.path("walk", "flat_corridor", speed_factor=sf)
    b.trim(T, min_stationary_s=STOP_DURATION_S[0])
    return sc.finish(), b.segments


def _classroom_walking(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    sc = SceneBuilder("classroom", building)
    cls = Classroom(sc, Classroom.draw_dims(rng), Frame(), rng)
    sc.d["layout"] = {"classroom": cls.layout()}
    b = RouteBuilder(*cls.door_xy, 0.0, cls.frame.heading(math.pi), speed)
    v = speed_for("walk", speed)
    nodes, _ = cls.random_nodes(rng, cls.door_node, (-1, 0), length_m=T * v * 0.95 + 10.0)
    cls.render(b, rng, nodes, (-1, 0), None)
    b.trim(T)
    return sc.finish(), b.segments


def _stairs(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    p = BUILDINGS[building]
    ceil = uniform_rounded(rng, p["ceiling_m"], 2)
    n_storeys = int(rng.integers(3, 6))
    sc = SceneBuilder("stairwell", building)
    sw = Stairwell(sc, Frame(), Stairwell.draw_geometry(rng, p), n_storeys=n_storeys, prefix="S", ceiling_m=ceil)
    W, c, D_f, H = sw.W, sw.c, sw.D_f, sw.H
    Lcs = uniform_rounded(rng, (9.0, 14.0), 2)
    x_end = -D_f - Lcs
    for k in range(n_storeys + 1):
        z = k * H
        top = k == n_storeys
        hgt = ceil if top else H
        sc.floor(f"corridor{k}", rect(x_end, -W / 2, -D_f, W / 2), z, "corridor")
        sc.ceiling(rect(x_end, -W / 2, -D_f, W / 2), z + (ceil if top else H - 0.2))
        s = sc.wall([x_end, -W / 2], [-D_f, -W / 2], z, hgt, "corridor_side")
        n = sc.wall([-D_f, W / 2], [x_end, W / 2], z, hgt, "corridor_side")
        sc.wall([x_end, W / 2], [x_end, -W / 2], z, hgt, "corridor_end")
        sc.side_doors(rng, s, x_end + 0.5, -D_f - 1.5, -W / 2, z, 1.0, f"F{k}S")
        sc.side_doors(rng, n, x_end + 0.5, -D_f - 1.5, W / 2, z, -1.0, f"F{k}N")
    sc.d["layout"] = {
        "stairwell": sw.layout(),
        "corridors": {"length_m": Lcs, "width_m": W, "x_range_m": [x_end, -D_f], "ceiling_m": ceil},
    }

    ell = 3.5  # lane change length
    out_lo, out_hi = ell + 1.2, Lcs - c - 0.8

    b = RouteBuilder(x_end + 1.5, -c, 0.0, 0.0, speed)
    t = b.turtle

    def approach_a0() -> None:
        t.advance_to(-D_f, -c)
        b.path("walk", "flat_corridor", speed_factor=uniform_rounded(rng, (0.9, 1.1)))
        t.advance_to(0.0, -c)
        b.path("walk", "landing")

    def bottom_loop() -> None:
        # at the foot of A_0 heading -x (after a descent): out into the corridor, U-turn right, back, change lane
        t.advance_to(-D_f, -c)
        b.path("walk", "landing")
        d_out = float(rng.uniform(out_lo, out_hi))
        t.advance_to(-D_f - d_out, -c)
        t.arc(c, -math.pi)
        t.advance_to(-D_f - ell - 0.3, c)
        t.shift(-2 * c, ell)
        approach_a0()

    def cycle(k: int) -> None:
        sw.ascend(b, 0, k)
        z = t.z
        t.advance_to(-D_f, c)
        b.path("walk", "landing")
        d_out = float(rng.uniform(out_lo, out_hi))
        t.advance_to(-D_f - d_out, c)
        t.arc(c, math.pi)
        t.advance_to(-D_f - ell - 0.3, -c)
        t.shift(2 * c, ell)
        t.advance_to(-D_f, c)
        b.path("walk", "flat_corridor", speed_factor=uniform_rounded(rng, (0.9, 1.1)))
        t.advance_to(sw.tread, c)
        b.path("walk", "landing")
        assert abs(t.z - z) < 1e-9
        sw.descend(b, k, 0)

    def laps() -> None:
        # corridor laps from the foot of A_0 heading -x (after a descent), until the target (then trimmed)
        t.advance_to(-D_f, -c)
        b.path("walk", "landing")
        sf = uniform_rounded(rng, (0.9, 1.1))
        x_w, x_e = x_end + 0.8 + c, -D_f - 0.3 - c
        while b.elapsed("walk", sf) < T:
            t.advance_to(x_w, -c)
            t.arc(c, -math.pi)
            t.advance_to(x_e, c)
            t.arc(c, -math.pi)
        b.path("walk", "flat_corridor", speed_factor=sf)

    approach_a0()
    first = True
    while b.time < T:
        cp0 = b.checkpoint()
        if not first:
            bottom_loop()
        rem = T - b.time
        chosen = None
        for k in range(n_storeys, 0, -1):
            cp = b.checkpoint()
            cycle(k)
            if b.time - cp[-1] <= rem:  # whole cycles only: the remainder is filled by corridor laps
                chosen = k
                break
            b.restore(cp)
        if chosen is None:
            if not first:
                b.restore(cp0)
                break
            cycle(1)
        first = False
    if b.time < T:
        laps()
    b.trim(T)
    return sc.finish(), b.segments


def _gym(building: str, box: tuple[float, float, float, float], course: dict) -> SceneBuilder:
    x0, y0, x1, y1 = box
    sc = SceneBuilder("gym", building)
    sc.floor("gym", rect(x0, y0, x1, y1), 0.0, "gym")
    sc.ceiling(rect(x0, y0, x1, y1), 6.0)
    for a, b in (((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))):
        sc.wall(list(a), list(b), 0.0, 6.0, "gym")
    sc.d["layout"] = {"course": course}
    return sc


def _fill_trials(b: RouteBuilder, T: float, rng: np.random.Generator, trial: Callable[[], None]) -> None:
    """Trials separated by rests (15-45 s); the last rest is stretched so that the route ends at T."""
    t0 = b.time
    trial()
    tau = b.time - t0
    while True:
        rem = T - b.time
        if rem <= 1e-9:
            break
        if rem < 5.0 + 0.75 * tau:  # not worth another trial: stretch the last rest instead
            last = b.segments[-1]
            if last.kind == "stop":  # lengthen the trial's final stop into the rest
                last.duration_s += rem
                b.flexible[-1] = True
                b.time += rem
            else:
                b.stay("stop", "standing", rem, heading=_body_heading_end(b), flexible=True)
            break
        rest = min(float(rng.uniform(*CHAMP_REST_S)), max(5.0, rem - tau))
        b.stay("stop", "standing", round(rest, 2), flexible=True, heading=_body_heading_end(b))
        trial()


def _body_heading_end(b: RouteBuilder) -> float:
    seg = b.segments[-1]
    if seg.stationary:
        return seg.heading
    return wrap_angle(b.turtle.heading + seg.facing)


def _champ_edgren(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    sp = EDGREN_CONE_SPACING_M
    half = (EDGREN_N_CONES - 1) / 2 * sp
    course = {
        "test": "edgren_side_step",
        "n_cones": EDGREN_N_CONES,
        "cone_spacing_m": sp,
        "line_start": [0.0, -half],
        "line_direction": [0.0, 1.0],
        "start": [0.0, 0.0],
        "facing": 0.0,
        "test_duration_s": EDGREN_TEST_S,
        "turn_points_y_m": [-half, half],
    }
    sc = _gym(building, (-6.0, -6.0, 6.0, 6.0), course)
    for k in range(EDGREN_N_CONES):
        sc.cone((0.0, -half + k * sp), "edgren_line", f"E{k + 1}", height=0.15)
    b = RouteBuilder(0.0, 0.0, 0.0, 0.0, speed)
    v = speed_for("side_step", speed)

    def trial() -> None:
        b.stay("stop", "standing", uniform_rounded(rng, (2.0, 4.0), 2), heading=0.0)
        left = EDGREN_TEST_S * v
        target = -half  # to the right first
        while left > 1e-9:
            y = float(b.turtle.xy[1])
            step = min(abs(target - y), left)
            if step < 1e-9:
                target = -target
                continue
            b.straight_to(0.0, y + math.copysign(step, target - y), "side_step", "side_step", body_heading=0.0)
            left -= step
            if abs(float(b.turtle.xy[1]) - target) < 1e-9:
                target = -target
        b.stay("stop", "standing", uniform_rounded(rng, (1.0, 2.0), 2), heading=0.0)
        b.straight_to(0.0, 0.0, "side_step", "side_step", body_heading=0.0)

    _fill_trials(b, T, rng, trial)
    return sc.finish(), b.segments


def _champ_illinois(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    Lc, Wc, sp = ILLINOIS_LENGTH_M, ILLINOIS_WIDTH_M, ILLINOIS_CONE_SPACING_M
    xs = [Lc / 2 + sp * (k - 1.5) for k in range(4)]
    yc = Wc / 2
    posture = str(rng.choice(["prone", "standing"]))
    course = {
        "test": "illinois_agility",
        "length_m": Lc,
        "width_m": Wc,
        "centre_cone_spacing_m": sp,
        "start": [0.0, 0.5],
        "finish": [0.0, Wc - 0.5],
        "facing": 0.0,
        "start_posture": posture,
        "weave_offset_m": 0.6,
        "turn_radius_m": 0.5,
    }
    sc = _gym(building, (-4.0, -3.0, Lc + 4.0, Wc + 3.0), course)
    for xy, role, label in (
        ((0.0, 0.0), "start", "start"),
        ((Lc, 0.0), "turn", "turn1"),
        ((Lc, Wc), "turn", "turn2"),
        ((0.0, Wc), "finish", "finish"),
    ):
        sc.cone(xy, role, label)
    for k, x in enumerate(xs):
        sc.cone((x, yc), "centre", f"C{k + 1}")
    A, r = 0.6, 0.5
    b = RouteBuilder(0.0, 0.5, 0.0, 0.0, speed)
    t = b.turtle

    def trial() -> None:
        b.stay("stop", "standing", uniform_rounded(rng, (2.0, 4.0), 2), heading=0.0)
        t.set_heading(0.0)
        t.advance_to(Lc - r, 0.5)
        t.arc(r, math.pi)
        t.shift(-(yc - A - 0.5 - 2 * r), 2.0)
        t.advance_to(xs[0], yc - A)
        t.arc(A, -math.pi)
        for k in range(3):
            t.shift(-2 * A if k % 2 == 0 else 2 * A, sp)
        t.arc(A, math.pi)
        for k in range(3):
            t.shift(2 * A if k % 2 == 0 else -2 * A, sp)
        t.arc(A, -math.pi / 2)
        t.advance_to(xs[0] - A, Wc - 0.5 - 2 * r - r)
        t.arc(r, -math.pi / 2)
        t.advance_to(Lc - r, Wc - 0.5 - 2 * r)
        t.arc(r, math.pi)
        t.advance_to(0.0, Wc - 0.5)
        b.path("run", "run", flexible=False)
        b.stay("stop", "standing", uniform_rounded(rng, (2.0, 4.0), 2))
        # walk back behind the start line to the start, arriving facing the course
        t.forward(0.3)
        t.arc(1.0, math.pi / 2)
        t.advance_to(-1.3, 1.5)
        t.arc(1.0, math.pi / 2)
        t.advance_to(0.0, 0.5)
        b.path("walk", "flat_corridor", speed_factor=uniform_rounded(rng, (0.8, 1.0)), flexible=False)

    _fill_trials(b, T, rng, trial)
    return sc.finish(), b.segments


def _champ_ttest(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    F, S, o = TTEST_FORWARD_M, TTEST_SIDE_M, TTEST_TOUCH_OFFSET_M
    course = {
        "test": "t_test",
        "forward_m": F,
        "side_m": S,
        "touch_offset_m": o,
        "start": [-o, 0.0],
        "facing": 0.0,
        "sequence": [
            "run forward A-B",
            "shuffle left B-C",
            "shuffle right C-D",
            "shuffle left D-B",
            "run backward B-A",
        ],
    }
    sc = _gym(building, (-4.0, -S - 3.0, F + 4.0, S + 3.0), course)
    for xy, label in (((0.0, 0.0), "A"), ((F, 0.0), "B"), ((F, S), "C"), ((F, -S), "D")):
        sc.cone(xy, "start_finish" if label == "A" else "touch", label)
    b = RouteBuilder(-o, 0.0, 0.0, 0.0, speed)
    xb = F - o

    def trial() -> None:
        b.stay("stop", "standing", uniform_rounded(rng, (2.0, 4.0), 2), heading=0.0)
        b.straight_to(xb, 0.0, "run", "run", body_heading=0.0)
        b.straight_to(xb, S, "side_step", "side_step", body_heading=0.0)
        b.straight_to(xb, -S, "side_step", "side_step", body_heading=0.0)
        b.straight_to(xb, 0.0, "side_step", "side_step", body_heading=0.0)
        b.straight_to(-o, 0.0, "walk_backward", "backward", body_heading=0.0)
        b.stay("stop", "standing", uniform_rounded(rng, (2.0, 3.0), 2), heading=0.0)

    _fill_trials(b, T, rng, trial)
    return sc.finish(), b.segments


def _treadmill(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    Lx, Wy = uniform_rounded(rng, (7.0, 10.0), 2), uniform_rounded(rng, (5.0, 8.0), 2)
    deck = uniform_rounded(rng, (0.18, 0.25))
    belt_l, belt_w = uniform_rounded(rng, (1.5, 1.8), 2), uniform_rounded(rng, (0.5, 0.6), 2)
    x, y = round(Lx / 2, 6), round(Wy / 2, 6)
    sc = SceneBuilder("lab", building)
    sc.floor("lab", rect(0.0, 0.0, Lx, Wy), 0.0, "lab")
    sc.floor(
        "treadmill_belt", rect(x - belt_l / 2, y - belt_w / 2, x + belt_l / 2, y + belt_w / 2), deck, "treadmill_belt"
    )
    sc.ceiling(rect(0.0, 0.0, Lx, Wy), 3.2)
    for a, c in (((0, 0), (Lx, 0)), ((Lx, 0), (Lx, Wy)), ((Lx, Wy), (0, Wy)), ((0, Wy), (0, 0))):
        sc.wall(list(a), list(c), 0.0, 3.2, "lab")
    sc.d["equipment"].append(
        {
            "type": "treadmill",
            "position": [x, y, 0.0],
            "heading": 0.0,
            "belt_length_m": belt_l,
            "belt_width_m": belt_w,
            "deck_height_m": deck,
            "handrail_height_m": 1.0,
        }
    )
    sc.d["layout"] = {"lab": {"size_m": [Lx, Wy]}, "treadmill": {"position": [x, y, deck], "heading": 0.0}}
    seg = Segment(
        "treadmill", "treadmill", np.array([[x, y, deck]]), speed_factor=1.0, duration_s=float(T), heading=0.0
    )
    return sc.finish(), [seg]


def _building_route(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    p = BUILDINGS[building]
    ceil = uniform_rounded(rng, p["ceiling_m"], 2)
    sc = SceneBuilder("building", building)
    geom = Stairwell.draw_geometry(rng, p)
    dims = Classroom.draw_dims(rng)
    dims["j_door"] = Classroom.N_COLS  # door at the classroom's west end, towards stairwell A
    c = 0.5 * (geom["flight_width_m"] + geom["well_m"])
    W = 2 * geom["flight_width_m"] + geom["well_m"]
    D_f = round(max(1.2, c + Stairwell.E + 0.5), 3)  # as in Stairwell
    x0_cls = uniform_rounded(rng, (2.0, 4.0), 2)
    Lx, Wy = dims["Lx"], dims["Wy"]
    Lc = round(x0_cls + Wy + 7.0 + float(rng.uniform(0.0, 15.0)), 1)
    swA = Stairwell(sc, Frame(-D_f, 0.0, math.pi), geom, n_storeys=1, prefix="A", ceiling_m=ceil)
    swB = Stairwell(sc, Frame(Lc + D_f, 0.0, 0.0), geom, n_storeys=1, prefix="B", ceiling_m=ceil)
    assert swA.D_f == D_f
    H = swA.H
    floors_walls: dict[int, dict[str, int]] = {}
    for k in range(2):
        z = k * H
        sc.floor(f"corridor{k}", rect(0.0, -W / 2, Lc, W / 2), z, "corridor")
        sc.ceiling(rect(0.0, -W / 2, Lc, W / 2), z + min(ceil, H - 0.2))
        hgt = H if k == 0 else ceil
        floors_walls[k] = {
            "S": sc.wall([0.0, -W / 2], [Lc, -W / 2], z, hgt, "corridor_side"),
            "N": sc.wall([Lc, W / 2], [0.0, W / 2], z, hgt, "corridor_side"),
            "W": sc.wall([0.0, W / 2], [0.0, -W / 2], z, hgt, "stairwell_partition"),
            "E": sc.wall([Lc, -W / 2], [Lc, W / 2], z, hgt, "stairwell_partition"),
        }
    # classroom south of the ground corridor, its back wall (door) on the corridor's south wall
    cls = Classroom(sc, dims, Frame(x0_cls + Wy, -W / 2 - Lx, math.pi / 2), rng, door_wall=floors_walls[0]["S"])
    X_d = float(cls.door_xy[0])
    dw = round(W - 0.3, 3)
    doorA = [
        sc.door(f"stairA{k}", floors_walls[k]["W"], (0.0, 0.0), k * H, dw, (1.0, 0.0), leaves=2)["id"] for k in range(2)
    ]
    doorB = [
        sc.door(f"stairB{k}", floors_walls[k]["E"], (Lc, 0.0), k * H, dw, (-1.0, 0.0), leaves=2)["id"] for k in range(2)
    ]
    cls_span = (x0_cls, x0_cls + Wy)
    sc.side_doors(rng, floors_walls[0]["S"], 1.0, Lc - 1.5, -W / 2, 0.0, 1.0, "G_S", exclude=[cls_span])
    sc.side_doors(rng, floors_walls[0]["N"], 1.0, Lc - 1.5, W / 2, 0.0, -1.0, "G_N")
    sc.side_doors(rng, floors_walls[1]["S"], 1.0, Lc - 1.5, -W / 2, H, 1.0, "F1_S")
    sc.side_doors(rng, floors_walls[1]["N"], 1.0, Lc - 1.5, W / 2, H, -1.0, "F1_N")
    sc.d["layout"] = {
        "corridor": {
            "origin": [0.0, 0.0],
            "heading": 0.0,
            "length_m": Lc,
            "width_m": W,
            "ceiling_m": ceil,
            "floors_z_m": [0.0, H],
        },
        "classroom": cls.layout(),
        "stairwells": {"A": swA.layout(), "B": swB.layout()},
        "loop": [
            "classroom",
            "classroom_door",
            "corridor0 west",
            "stairA0",
            "stairs up A",
            "stairA1",
            "corridor1 east",
            "stairB1",
            "stairs down B",
            "stairB0",
            "corridor0 west",
            "classroom_door",
        ],
    }

    r_c = 0.5
    ell = 3.5
    v = speed_for("walk", speed)
    y_in = -W / 2 + DOOR_STANDOFF_M  # corridor-side standoff of the classroom door
    y_out = -W / 2 - DOOR_STANDOFF_M  # classroom-side standoff

    # the route starts standing in the door-side aisle, one lane in from the door, heading to the back
    j_d = cls.j_door
    start_xy = cls.frame.xy(0.5 * (cls.X[-3] + cls.X[-2]), cls.Y[j_d])
    b = RouteBuilder(*start_xy, 0.0, cls.frame.heading(0.0), speed)
    t = b.turtle

    def corridor_sf() -> float:
        return uniform_rounded(rng, (0.9, 1.1))

    def weave_and_exit(budget_s: float, first: bool) -> None:
        start, d_in = ((len(cls.X) - 2, j_d), (1, 0)) if first else (cls.door_node, (-1, 0))
        nodes, d = cls.random_nodes(rng, start, d_in, max(0.0, budget_s) * v * 0.8, min_moves=0 if first else 3)
        nodes = nodes + cls.back_to_door(nodes[-1], d)
        sf = cls.render(b, rng, nodes, d_in, (1, 0))
        t.advance_to(X_d, y_out)
        b.path("walk", "flat_classroom", speed_factor=sf)

    def loop(budget_s: float, first: bool) -> None:
        if not first:
            b.stay("door", "door", _door_time(rng), ref=cls.door["id"])
        weave_and_exit(budget_s, first)
        b.stay("door", "door", _door_time(rng), ref=cls.door["id"])
        t.advance_to(X_d, c - r_c)
        t.arc(r_c, math.pi / 2)
        t.advance_to(DOOR_STANDOFF_M, c)
        b.path("walk", "flat_corridor", speed_factor=corridor_sf())
        b.stay("door", "door", _door_time(rng), ref=doorA[0])
        t.advance_to(*swA.foot_a())
        b.path("walk", "landing", ref=swA.landing_ids[("floor", 0)])
        swA.ascend(b, 0, 1)
        t.advance_to(-DOOR_STANDOFF_M, -c)
        b.path("walk", "landing", ref=swA.landing_ids[("floor", 1)])
        b.stay("door", "door", _door_time(rng), ref=doorA[1])
        x_mid = float(rng.uniform(1.5, Lc - ell - 2.0))
        t.advance_to(x_mid, -c)
        t.shift(2 * c, ell)
        t.advance_to(Lc - DOOR_STANDOFF_M, c)
        b.path("walk", "flat_corridor", speed_factor=corridor_sf())
        b.stay("door", "door", _door_time(rng), ref=doorB[1])
        t.advance_to(*swB.top_b())
        b.path("walk", "landing", ref=swB.landing_ids[("floor", 1)])
        swB.descend(b, 1, 0)
        t.advance_to(Lc + DOOR_STANDOFF_M, -c)
        b.path("walk", "landing", ref=swB.landing_ids[("floor", 0)])
        b.stay("door", "door", _door_time(rng), ref=doorB[0])
        t.advance_to(Lc - 0.5, -c)
        t.shift(-2 * c, ell)
        t.advance_to(X_d + r_c, c)
        t.arc(r_c, math.pi / 2)
        t.advance_to(X_d, y_in)
        b.path("walk", "flat_corridor", speed_factor=corridor_sf())

    cp = b.checkpoint()
    loop(0.0, True)  # dry run: the time of a loop without classroom weaving
    F = b.time - cp[-1]
    b.restore(cp)
    n_loops = max(1, round(T / (F + 45.0)))
    first = True
    while b.time < T:
        rem = T - b.time
        if not first and rem < 0.5 * F:
            break
        loops_left = max(1, round(rem / (F + 45.0))) if not first else n_loops
        loop(max(0.0 if first else 10.0, rem / loops_left - F), first)
        first = False
    if b.time < T:  # finish in the classroom
        b.stay("door", "door", _door_time(rng), ref=cls.door["id"])
        nodes, _ = cls.random_nodes(rng, cls.door_node, (-1, 0), length_m=(T - b.time) * v + 10.0)
        cls.render(b, rng, nodes, (-1, 0), None)
    b.trim(T)
    return sc.finish(), b.segments


_ACTIVITY_BUILDERS: dict[str, Callable] = {
    "corridor_walking": _corridor_walking,
    "classroom_walking": _classroom_walking,
    "stairs": _stairs,
    "champ_edgren": _champ_edgren,
    "champ_illinois": _champ_illinois,
    "champ_ttest": _champ_ttest,
    "treadmill": _treadmill,
    "building_route": _building_route,
}


def build_route(
    activity: str,
    duration_s: float,
    seed: int,
    *,
    preferred_speed_m_s: float | Mapping[str, float] = 1.3,
    building: str | None = None,
) -> Route:
    """The route of ``activity`` for ``seed`` (what :func:`route_for_activity` builds after drawing the seed)."""
    if activity not in _ACTIVITY_BUILDERS:
        raise ValueError(f"unknown activity {activity!r}; expected one of {ACTIVITIES}")
    if not duration_s > 0:
        raise ValueError("duration_s must be positive")
    if building is not None and building not in BUILDINGS:
        raise ValueError(f"unknown building {building!r}; expected one of {tuple(BUILDINGS)}")
    rng = np.random.default_rng(seed)
    drawn = str(rng.choice(TRAINING_BUILDINGS))
    bid = building if building is not None else drawn
    scene, segments = _ACTIVITY_BUILDERS[activity](float(duration_s), rng, preferred_speed_m_s, bid)
    return Route(name=f"{activity}_{bid}_{seed}", activity=activity, scene=scene, segments=segments, seed=int(seed))


def route_for_activity(
    activity: str,
    duration_s: float,
    rng: np.random.Generator,
    *,
    preferred_speed_m_s: float | Mapping[str, float] = 1.3,
    building: str | None = None,
) -> Route:
    """Route of ``activity`` filling about ``duration_s`` at the preferred speed.

    One integer seed is drawn from ``rng`` (kept in ``Route.seed``; :func:`build_route` rebuilds the route
    from it); the building is drawn among :data:`TRAINING_BUILDINGS` unless ``building`` forces one (e.g.
    :data:`GENERALISATION_BUILDING`). ``preferred_speed_m_s`` is one speed for all kinds or a mapping kind ->
    speed (missing kinds use ``"walk"``), used to size the route.
    """
    seed = int(rng.integers(0, 2**31 - 1))
    return build_route(activity, duration_s, seed, preferred_speed_m_s=preferred_speed_m_s, building=building)
