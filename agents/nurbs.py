"""Points along a VDA 5050 edge trajectory (a NURBS curve), for a vehicle to drive through.

A vehicle follows polylines, so a trajectory becomes points: every distinct knot (where a
degree-1 NURBS, a polyline, has its corners) and `per_span` points between two knots.
Evaluation is de Boor's algorithm on homogeneous coordinates (the weights).
"""

from __future__ import annotations

from protocol.vda5050 import Trajectory

Point = tuple[float, float]


def trajectory_points(trajectory: Trajectory, per_span: int = 8) -> list[Point]:
    """The curve from its start to its end; ValueError if the knot vector does not fit."""
    degree = trajectory.degree
    knots = list(trajectory.knot_vector)
    count = len(trajectory.control_points)
    if count <= degree or len(knots) != count + degree + 1:
        raise ValueError(
            f"a NURBS of degree {degree} with {count} control points needs "
            f"{count + degree + 1} knots, not {len(knots)}"
        )
    if any(b < a for a, b in zip(knots, knots[1:], strict=False)):
        raise ValueError("the knot vector must not decrease")
    start, end = knots[degree], knots[count]
    breaks = sorted({k for k in knots if start <= k <= end})
    spans = per_span if degree > 1 else 1
    params = [
        a + (b - a) * i / spans
        for a, b in zip(breaks, breaks[1:], strict=False)
        for i in range(spans)
    ]
    return [_point_at(trajectory, u) for u in [*params, end]]


def _point_at(trajectory: Trajectory, u: float) -> Point:
    degree, knots = trajectory.degree, trajectory.knot_vector
    count = len(trajectory.control_points)
    span = degree
    while span < count - 1 and knots[span + 1] <= u:
        span += 1
    weighted = [
        (p.x * p.weight, p.y * p.weight, p.weight)
        for p in trajectory.control_points[span - degree : span + 1]
    ]
    for r in range(1, degree + 1):
        for j in range(degree, r - 1, -1):
            i = span - degree + j
            width = knots[i + degree - r + 1] - knots[i]
            alpha = (u - knots[i]) / width if width > 0 else 0.0
            a, b = weighted[j - 1], weighted[j]
            weighted[j] = tuple((1 - alpha) * p + alpha * q for p, q in zip(a, b, strict=True))  # type: ignore[assignment]
    x, y, w = weighted[degree]
    return (x / w, y / w)
