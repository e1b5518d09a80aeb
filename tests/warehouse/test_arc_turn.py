"""Drive-through arcs: inside the lane corridor, continuous in heading, within their room."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.affinity import rotate, translate
from shapely.geometry import LineString, box

from warehouse.agv import AGV, Turns, VehicleTiming
from warehouse.arc_turn import fit_arc, turn_between
from warehouse.clearance import minimum_radius

ARCS = VehicleTiming(turns=Turns.ARC)


def _footprint(x: float, y: float, heading: float):
    body = box(-AGV.length_m / 2, -AGV.width_m / 2, AGV.length_m / 2, AGV.width_m / 2)
    return translate(rotate(body, heading, origin=(0, 0), use_radians=True), x, y)


@settings(max_examples=150, deadline=None)
@given(
    heading_in=st.floats(-math.pi, math.pi),
    bend_deg=st.floats(45.5, 120.0),
    left=st.booleans(),
    room_in=st.floats(0.05, 6.0),
    room_out=st.floats(0.05, 6.0),
)
def test_the_swept_footprint_stays_in_the_corridor_of_the_two_lanes(
    heading_in: float, bend_deg: float, left: bool, room_in: float, room_out: float
) -> None:
    bend = math.radians(bend_deg) * (1 if left else -1)
    corner = (3.0, -2.0)
    arc = fit_arc(corner, heading_in, heading_in + bend, room_in, room_out, AGV, ARCS)
    if arc is None:  # only for want of room: an arc tighter than the minimum radius
        room = min(room_in, room_out) / math.tan(abs(bend) / 2)
        assert room < 0.1
        return
    assert arc.tangent_m <= min(room_in, room_out) + 1e-9
    heading_out = heading_in + bend
    reach = 10.0
    lanes = LineString(
        [
            (corner[0] - reach * math.cos(heading_in), corner[1] - reach * math.sin(heading_in)),
            corner,
            (corner[0] + reach * math.cos(heading_out), corner[1] + reach * math.sin(heading_out)),
        ]
    )
    corridor = lanes.buffer(minimum_radius(AGV), quad_segs=64)
    steps = 60
    poses = [arc.pose(arc.length * k / steps) for k in range(steps + 1)]
    for x, y, heading in poses:
        assert corridor.buffer(1e-6).contains(_footprint(x, y, heading))
    # tangent to both lanes: the arc leaves and joins them in their own direction, and turns
    # a little at a time in between
    steps_turned = [abs(turn_between(a[2], b[2])) for a, b in zip(poses, poses[1:], strict=False)]
    assert max(steps_turned) <= abs(bend) / steps + 1e-9
    assert abs(turn_between(poses[0][2], heading_in)) < 1e-9
    assert abs(turn_between(poses[-1][2], heading_out)) < 1e-9
    assert math.dist(poses[0][:2], arc.start) < 1e-9 and math.dist(poses[-1][:2], arc.end) < 1e-9
    assert arc.speed_m_s(1.0, 2.0) <= math.sqrt(arc.radius) + 1e-12


def test_spot_turns_and_bends_beyond_the_limit_get_no_arc() -> None:
    spot = VehicleTiming(turns=Turns.SPOT)
    assert fit_arc((0, 0), 0.0, math.pi / 2, 2.0, 2.0, AGV, spot) is None
    assert fit_arc((0, 0), 0.0, math.radians(125), 2.0, 2.0, AGV, ARCS) is None
    assert fit_arc((0, 0), 0.0, math.radians(40), 2.0, 2.0, AGV, ARCS) is None
    right = fit_arc((0, 0), 0.0, math.pi / 2, 2.0, 2.0, AGV, ARCS)
    assert right is not None and right.shortening_m > 0
