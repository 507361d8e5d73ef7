"""The classroom builder: rows of desks with chairs, walking lanes between them, random walks over the lanes."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping

import numpy as np

from .buildings import CLASSROOM, TURN_RADIUS_M
from .route_builder import RouteBuilder, uniform_rounded
from .scene import Frame, SceneBuilder

__all__ = ["Classroom"]

_DIRS = ((1, 0), (-1, 0), (0, 1), (0, -1))


class Classroom:
    """Classroom in a local frame: x from the front wall (teacher, whiteboard) to the back wall (door), y
    across. Desks (pairs, 1.2 x 0.6 m) in 3 columns x 3 rows face the front, two chairs behind each. Walking
    lanes: 4 aisles along x, 4 cross lanes along y (front, two row gaps, back); the path goes along lanes
    and turns at their crossings with radius 0.4 m, so it keeps >= 0.49 m from desks and chairs."""

    R = TURN_RADIUS_M
    DESK = CLASSROOM["desk_m"]  # (depth, width) of a desk pair
    CHAIR = CLASSROOM["chair_m"]
    CHAIR_BACK = CLASSROOM["chair_back_m"]  # extreme of a (jittered) chair behind its desk centre
    N_ROWS, N_COLS = CLASSROOM["n_rows"], CLASSROOM["n_columns"]

    @classmethod
    def draw_dims(cls, rng: np.random.Generator) -> dict:
        """Aisle width, row gap, door side; the lanes and room size follow from them."""
        dd, dw = cls.DESK
        a, g = uniform_rounded(rng, (1.0, 1.2)), uniform_rounded(rng, (1.1, 1.3))
        pitch = 0.3 + cls.CHAIR_BACK + g
        desk_x = [2.75 + k * pitch for k in range(cls.N_ROWS)]
        X = [1.9] + [x + cls.CHAIR_BACK + g / 2 for x in desk_x[:-1]] + [desk_x[-1] + cls.CHAIR_BACK + 0.6]
        return {
            "a": a,
            "g": g,
            "desk_x": desk_x,
            "X": X,
            "Y": [a / 2 + j * (a + dw) for j in range(cls.N_COLS + 1)],
            "Lx": round(X[-1] + 1.1, 6),
            "Wy": round(cls.N_COLS * dw + (cls.N_COLS + 1) * a, 6),
            "j_door": int(rng.choice([0, cls.N_COLS])),
        }

    def __init__(
        self,
        scene: SceneBuilder,
        dims: Mapping,
        frame: Frame,
        rng: np.random.Generator,
        *,
        door_wall: int | None = None,
        door_facing_local: tuple[float, float] = (1.0, 0.0),
    ):
        dd, dw = self.DESK
        self.a, self.g, self.X, self.Y = dims["a"], dims["g"], list(dims["X"]), list(dims["Y"])
        self.Lx, self.Wy, self.j_door = dims["Lx"], dims["Wy"], dims["j_door"]
        desk_x = dims["desk_x"]
        self.frame = f = frame
        Lx, Wy = self.Lx, self.Wy
        scene.floor("classroom", f.poly([(0, 0), (Lx, 0), (Lx, Wy), (0, Wy)]), 0.0, "classroom")
        ceiling = 3.0
        scene.ceiling(f.poly([(0, 0), (Lx, 0), (Lx, Wy), (0, Wy)]), ceiling)
        corners = [f.xy(0, 0).tolist(), f.xy(Lx, 0).tolist(), f.xy(Lx, Wy).tolist(), f.xy(0, Wy).tolist()]
        scene.wall(corners[3], corners[0], 0.0, ceiling, "classroom_front")
        scene.wall(corners[0], corners[1], 0.0, ceiling, "classroom_side")
        scene.wall(corners[2], corners[3], 0.0, ceiling, "classroom_side")
        if door_wall is None:
            door_wall = scene.wall(corners[1], corners[2], 0.0, ceiling, "classroom_back")
        self.door_xy = f.xy(Lx, self.Y[self.j_door])
        self.door = scene.door("classroom_door", door_wall, self.door_xy, 0.0, 0.95, f.vec(*door_facing_local))
        k = 0
        for row, xd in enumerate(desk_x):
            for col in range(self.N_COLS):
                yc = self.a + dw / 2 + col * (self.a + dw)
                scene.d["desks"].append(
                    {
                        "id": f"desk{row}_{col}",
                        "position": f.xyz(xd, yc),
                        "footprint": [dd, dw],
                        "yaw": f.heading(math.pi),
                        "height_m": 0.75,
                        "role": "student",
                    }
                )
                for side in (-1, 1):
                    cx = xd + 0.65 + float(rng.uniform(-0.08, 0.08))
                    cy = yc + side * 0.3 + float(rng.uniform(-0.04, 0.04))
                    yaw = f.heading(math.pi + float(rng.uniform(-0.15, 0.15)))
                    scene.d["chairs"].append(
                        {
                            "id": f"chair{k}",
                            "position": f.xyz(cx, cy),
                            "footprint": list(self.CHAIR),
                            "yaw": yaw,
                            "height_m": 0.85,
                            "seat_height_m": 0.45,
                            "role": "student",
                        }
                    )
                    k += 1
        yt = float(rng.uniform(1.5, Wy - 1.5))
        scene.d["desks"].append(
            {
                "id": "teacher_desk",
                "position": f.xyz(1.0, yt),
                "footprint": [0.7, 1.4],
                "yaw": f.heading(0.0),
                "height_m": 0.75,
                "role": "teacher",
            }
        )
        scene.d["chairs"].append(
            {
                "id": "teacher_chair",
                "position": f.xyz(0.35, yt),
                "footprint": list(self.CHAIR),
                "yaw": f.heading(0.0),
                "height_m": 0.95,
                "seat_height_m": 0.47,
                "role": "teacher",
            }
        )
        scene.d["equipment"].append(
            {
                "type": "whiteboard",
                "position": f.xyz(0.02, Wy / 2, 0.9),
                "width_m": 3.0,
                "height_m": 1.2,
                "facing": f.vec(1.0, 0.0).tolist(),
            }
        )

    def layout(self) -> dict:
        return {
            "origin": [self.frame.x0, self.frame.y0],
            "heading": self.frame.phi,
            "size_m": [self.Lx, self.Wy],
            "n_rows": self.N_ROWS,
            "n_columns": self.N_COLS,
            "aisle_width_m": self.a,
            "row_gap_m": self.g,
            "lanes_x_m": self.X,
            "lanes_y_m": self.Y,
            "door": self.door["id"],
        }

    @property
    def door_node(self) -> tuple[int, int]:
        return (len(self.X) - 1, self.j_door)

    def _valid(self, i: int, j: int) -> bool:
        return 0 <= i < len(self.X) and 0 <= j < len(self.Y)

    def _xy(self, node: tuple[int, int]) -> np.ndarray:
        return self.frame.xy(self.X[node[0]], self.Y[node[1]])

    def _edge(self, a: tuple[int, int], b: tuple[int, int]) -> float:
        return abs(self.X[a[0]] - self.X[b[0]]) + abs(self.Y[a[1]] - self.Y[b[1]])

    def random_nodes(
        self,
        rng: np.random.Generator,
        start: tuple[int, int],
        d_in: tuple[int, int],
        length_m: float,
        min_moves: int = 3,
    ) -> tuple[list[tuple[int, int]], tuple[int, int]]:
        """A random walk over the lane crossings from ``start`` (reached heading ``d_in``), never reversing."""
        node, d = start, d_in
        nodes = [node]
        total = 0.0
        while total < length_m or len(nodes) - 1 < min_moves:
            opts = [e for e in _DIRS if e != (-d[0], -d[1]) and self._valid(node[0] + e[0], node[1] + e[1])]
            e = opts[int(rng.integers(len(opts)))]
            nxt = (node[0] + e[0], node[1] + e[1])
            total += self._edge(node, nxt)
            nodes.append(nxt)
            node, d = nxt, e
        return nodes, d

    def back_to_door(self, node: tuple[int, int], d: tuple[int, int]) -> list[tuple[int, int]]:
        """Shortest non-reversing walk (>= 1 move) from state (node, d) to the door node (excluding node)."""
        start = (node, d)
        prev: dict = {start: None}
        queue = deque([start])
        while queue:
            st = queue.popleft()
            (i, j), dd = st
            for e in _DIRS:
                if e == (-dd[0], -dd[1]) or not self._valid(i + e[0], j + e[1]):
                    continue
                nxt = ((i + e[0], j + e[1]), e)
                if nxt in prev:
                    continue
                prev[nxt] = st
                if nxt[0] == self.door_node:
                    out = []
                    cur = nxt
                    while cur != start:
                        out.append(cur[0])
                        cur = prev[cur]
                    return out[::-1]
                queue.append(nxt)
        raise AssertionError("door node unreachable")  # pragma: no cover

    def render(
        self,
        b: RouteBuilder,
        rng: np.random.Generator,
        nodes: list[tuple[int, int]],
        d_entry: tuple[int, int],
        d_exit: tuple[int, int] | None,
        *,
        stop_p: float = 0.08,
    ) -> float:
        """Draw the walk over ``nodes`` (the turtle is on the entry lane, heading to nodes[0]). Segments are cut
        at mid-edge with new speed factors (0.7-0.9), sometimes with a short stop. With ``d_exit`` the turtle is
        left heading out of the last node (the caller goes on straight); returns the current speed factor."""
        t = b.turtle
        dirs = [(q[0] - p[0], q[1] - p[1]) for p, q in zip(nodes[:-1], nodes[1:], strict=True)]
        d_in_list = [d_entry] + dirs
        d_out_list = dirs + [d_exit]
        sf = uniform_rounded(rng, (0.7, 0.9))
        for k, node in enumerate(nodes):
            d_in, d_out = d_in_list[k], d_out_list[k]
            P = self._xy(node)
            if d_out is None:
                t.advance_to(*P)
                break
            if d_out != d_in:
                t.advance_to(*(P - self.R * self.frame.vec(*d_in)))
                cross = d_in[0] * d_out[1] - d_in[1] * d_out[0]
                t.arc(self.R, cross * math.pi / 2)
            if k == len(nodes) - 1:
                break
            vout = self.frame.vec(*d_out)
            start_free = P + (self.R if d_out != d_in else 0.0) * vout
            nxt_out = d_out_list[k + 1]
            end_free = self._xy(nodes[k + 1]) - (self.R if (nxt_out is not None and nxt_out != d_out) else 0.0) * vout
            t.advance_to(*(0.5 * (start_free + end_free)))
            if rng.random() < 0.45:
                b.path("walk", "flat_classroom", speed_factor=sf)
                sf = uniform_rounded(rng, (0.7, 0.9))
                if rng.random() < stop_p:
                    b.stay("stop", "standing", uniform_rounded(rng, (2.0, 5.0), 2), flexible=True)
        if d_exit is None:
            b.path("walk", "flat_classroom", speed_factor=sf)
        return sf
