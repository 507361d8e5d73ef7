"""Routes and scenes of the deterministic synthetic motion-capture cohort (the public names, in one place).

A *route* is what one synthetic trial walks: a list of :class:`Segment` (level
walking, stair ascent/descent, stops, door openings, side steps, runs, backward
walking, treadmill) whose ``path`` polylines give the floor point under the
pelvis, inside a *scene*: a JSON-serialisable, geometrically complete
description of the place (floors, walls, doors, stair flights with nosings,
landings, handrails, chairs, desks, cones, equipment) that the head-camera
renderer films. :func:`route_for_activity` builds the route of an activity for a
target duration from a random generator; the same seed gives the same route.

Conventions
-----------
Metres; x forward/east, y left/north, z up; headings in radians from +x,
counter-clockwise. A segment's ``path`` is the (k, 3) polyline of the ground
point under the pelvis; consecutive segments share their end/start point
exactly. :func:`path_position` parametrises a path by its polyline arc length
(3-D, so on stairs along the pitch line) and rounds its corners, so the heading
is continuous and its rate bounded (<= 4 rad/m at sharp corners, ~1/R on the
sampled arcs of radius R >= 0.4 m the routes are made of). Body heading =
path heading + ``facing``; it is continuous across consecutive moving segments
(side steps and backward runs reverse the path, not the body). Stationary
segments (``stop``, ``door``, ``treadmill``) have a 1-point path, a
``duration_s`` and an absolute body ``heading`` (for a door: facing the door).

Durations: a path-driven segment lasts ``length_m() / (preferred speed x
speed_factor)`` (:func:`segment_duration_s`); the route is filled to the target
at the ``preferred_speed_m_s`` given (one number for every kind, or a mapping
kind -> speed), so a generator that walks stairs or runs at other speeds will
produce another total.

Scene schema (all lists present in every scene, possibly empty)
----------------------------------------------------------------
``type``        corridor | classroom | stairwell | building | gym | lab
``building``    building id (``"A"``, ``"B"``, ``"C"``; ``"D"`` =
                :data:`GENERALISATION_BUILDING`, only when forced), ``style``
                its look (colours, materials, lighting) for the renderer.
``floors``      ``{id, polygon: [[x, y], ...], z, label}`` walkable horizontal
                slabs (corridors, rooms, the treadmill belt); ``ceilings`` the
                same for ceilings.
``walls``       ``{start: [x, y], end: [x, y], z_bottom, height_m, thickness_m,
                label, doors: [door ids]}``: vertical wall centre-lines; the
                doors listed are openings cut in them.
``doors``       ``{id, position: [x, y, z] (centre of the opening at floor
                level), width_m, height_m, wall (index into walls), facing:
                [nx, ny] (unit normal towards the side the route approaches
                from), leaves (1 or 2), state}``.
``stair_flights`` ``{id, start, direction: [dx, dy], heading, n_steps, riser_m,
                tread_m, width_m, nosing_m, first_nosing, top_nosing, z_bottom,
                z_top, storey, lane}``. ``start`` is the foot of the pitch line
                on the lower level, one going in front of the first nosing; the
                nosing (front edge) of step i = 1..n is at ``start + i * (tread *
                direction, riser)``; step n is the upper landing, so a flight
                has n risers and n - 1 treads of its own. Each riser face is set
                back by ``nosing_m`` behind its nosing edge. ``flight_steps``
                gives the explicit solids. An ascent segment's path is exactly
                the n + 1 points start, nosing 1, ..., nosing n (z rises by a
                riser per tread); a descent segment is the same reversed.
``landings``    ``{id, polygon, z, kind: floor|mid, storey}`` stairwell slabs.
``handrails``   ``{points: [[x, y, z], ...], height_m: 0.9, label, ref}``: the
                points follow the walking surface (the nosing line on flights),
                the rail top is ``height_m`` above them.
``chairs``/``desks`` ``{id, position: [x, y, z], footprint: [length, width]
                (along / across ``yaw``), yaw (direction a sitter faces),
                height_m (backrest top / desk top), seat_height_m (chairs),
                role}``.
``cones``       ``{id, position: [x, y, z], height_m, role, label}``.
``equipment``   treadmill ``{type, position, heading, belt_length_m,
                belt_width_m, deck_height_m, handrail_height_m}``, whiteboard.
``layout``      the main dimensions (corridor, classroom lanes, stairwell,
                CHAMP course) as drawn from the rng.
``bounds``      ``[xmin, ymin, zmin, xmax, ymax, zmax]`` of floors and walls.

Where the code lives
--------------------
:mod:`~analysis.synth.route_model` (segments, routes, ``*.route.json``, paths),
:mod:`~analysis.synth.scene` (scene geometry), :mod:`~analysis.synth.stairwell` and
:mod:`~analysis.synth.classroom` (their builders), :mod:`~analysis.synth.activities` (one route builder per
activity) and :mod:`~analysis.synth.buildings`, which reads the building and layout tables
(``analysis/synth/data/buildings.yaml`` and ``layouts.yaml``). This module re-exports their public names.

Examples
--------
>>> import numpy as np
>>> route = route_for_activity("treadmill", 120.0, np.random.default_rng(0))
>>> [s.kind for s in route.segments], route.segments[0].duration_s
(['treadmill'], 120.0)
>>> Route.from_json(route.to_json()) == route
True
>>> corner = np.array([[0.0, 0, 0], [2, 0, 0], [2, 2, 0]])
>>> pos, heading = path_position(corner, np.array([0.0, 2.0, 4.0]))
>>> np.round(pos, 3).tolist(), np.round(heading, 3).tolist()
([[0.0, 0.0, 0.0], [1.927, 0.073, 0.0], [2.0, 2.0, 0.0]], [0.0, 0.785, 1.571])
"""

from __future__ import annotations

from .activities import ACTIVITIES, build_route, route_for_activity
from .buildings import (
    BUILDINGS,
    CHAIR_CLEARANCE_M,
    CHAMP_REST_S,
    DOOR_DURATION_S,
    DOOR_STANDOFF_M,
    EDGREN_CONE_SPACING_M,
    EDGREN_N_CONES,
    EDGREN_TEST_S,
    FOOT_M,
    GENERALISATION_BUILDING,
    HANDRAIL_HEIGHT_M,
    ILLINOIS_CONE_SPACING_M,
    ILLINOIS_LENGTH_M,
    ILLINOIS_WIDTH_M,
    STOP_DURATION_S,
    TRAINING_BUILDINGS,
    TTEST_FORWARD_M,
    TTEST_SIDE_M,
    TTEST_TOUCH_OFFSET_M,
    TURN_RADIUS_M,
)
from .route_model import (
    CORNER_RADIUS_M,
    GENTLE_RADIUS_M,
    GENTLE_TURN_RAD,
    MAX_HEADING_RATE_RAD_PER_M,
    ROUTE_FORMAT,
    SEGMENT_KINDS,
    STAIR_KINDS,
    STATIONARY_KINDS,
    TERRAINS,
    Route,
    Segment,
    path_position,
    segment_duration_s,
)
from .scene import flight_steps

__all__ = [
    "ACTIVITIES",
    "BUILDINGS",
    "CHAIR_CLEARANCE_M",
    "CHAMP_REST_S",
    "CORNER_RADIUS_M",
    "DOOR_DURATION_S",
    "DOOR_STANDOFF_M",
    "EDGREN_CONE_SPACING_M",
    "EDGREN_N_CONES",
    "EDGREN_TEST_S",
    "FOOT_M",
    "GENERALISATION_BUILDING",
    "GENTLE_RADIUS_M",
    "GENTLE_TURN_RAD",
    "HANDRAIL_HEIGHT_M",
    "ILLINOIS_CONE_SPACING_M",
    "ILLINOIS_LENGTH_M",
    "ILLINOIS_WIDTH_M",
    "MAX_HEADING_RATE_RAD_PER_M",
    "ROUTE_FORMAT",
    "SEGMENT_KINDS",
    "STAIR_KINDS",
    "STATIONARY_KINDS",
    "STOP_DURATION_S",
    "TERRAINS",
    "TRAINING_BUILDINGS",
    "TTEST_FORWARD_M",
    "TTEST_SIDE_M",
    "TTEST_TOUCH_OFFSET_M",
    "TURN_RADIUS_M",
    "Route",
    "Segment",
    "build_route",
    "flight_steps",
    "path_position",
    "route_for_activity",
    "segment_duration_s",
]
