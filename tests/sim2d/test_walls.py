"""Floorplan geometry becomes static pymunk walls: every ring and line edge, points as posts."""

from __future__ import annotations

import pymunk
from shapely.geometry import GeometryCollection, LineString, MultiPolygon, Point, Polygon, box

from sim2d.walls import WALL_RADIUS_M, wall_shapes


def _segments(shapes: list[pymunk.Shape]) -> list[pymunk.Segment]:
    return [s for s in shapes if isinstance(s, pymunk.Segment)]


def test_polygon_with_hole_gives_one_segment_per_edge_of_both_rings() -> None:
    hall = Polygon([(0, 0), (10, 0), (10, 5), (0, 5)], holes=[[(4, 2), (6, 2), (6, 3), (4, 3)]])
    shapes = wall_shapes(hall, pymunk.Space().static_body)
    assert len(_segments(shapes)) == 8
    assert all(s.radius == WALL_RADIUS_M for s in _segments(shapes))


def test_multipart_lines_and_points_all_become_walls() -> None:
    geometry = GeometryCollection(
        [
            MultiPolygon([box(0, 0, 1, 1), box(2, 0, 3, 1)]),
            LineString([(0, 5), (3, 5), (3, 8)]),
            Point(7, 7),
        ]
    )
    shapes = wall_shapes(geometry, pymunk.Space().static_body)
    assert len(_segments(shapes)) == 4 + 4 + 2
    circles = [s for s in shapes if isinstance(s, pymunk.Circle)]
    assert [tuple(c.offset) for c in circles] == [(7.0, 7.0)]


def test_repeated_vertices_and_empty_geometry_give_no_degenerate_segments() -> None:
    body = pymunk.Space().static_body
    assert wall_shapes(GeometryCollection(), body) == []
    shapes = wall_shapes(LineString([(0, 0), (0, 0), (1, 0)]), body)
    assert [(tuple(s.a), tuple(s.b)) for s in _segments(shapes)] == [((0, 0), (1, 0))]
