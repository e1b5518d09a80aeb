"""The draft's edge index answers as a scan of every edge would, whatever was changed."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import LineString

from warehouse.draft import Draft, Edges

NODES = ["a", "b", "c", "d"]
_operations = st.lists(
    st.tuples(
        st.sampled_from(["set", "delete", "pop", "copy"]),
        st.integers(1, 6),
        st.sampled_from(NODES),
        st.sampled_from(NODES),
        st.integers(0, 3),
    ),
    max_size=40,
)


def _scan(edges: dict[int, tuple[str, str, LineString]], node: str) -> list[int]:
    return [e for e, (a, b, _) in edges.items() if node in (a, b)]


def _line(shift: int) -> LineString:
    return LineString([(0.0, float(shift)), (1.5, 2.0 + shift), (3.0, 0.25)])


@given(_operations)
def test_the_index_and_the_paths_follow_every_change(operations: list[tuple]) -> None:
    edges = Edges()
    plain: dict[int, tuple[str, str, LineString]] = {}
    for op, key, a, b, shift in operations:
        if op == "set":
            edges[key] = plain[key] = (a, b, _line(shift))
        elif op == "delete" and key in plain:
            del edges[key], plain[key]
        elif op == "pop":
            assert edges.pop(key, None) == plain.pop(key, None)
        elif op == "copy":
            twin = edges.copy()
            twin[99] = ("a", "a", _line(0))  # a change to the copy leaves the original alone
            edges = twin
            del edges[99]
        assert list(edges) == list(plain)
        for node in NODES:
            assert edges.at(node) == _scan(plain, node)
        for key, (_, _, line) in plain.items():
            assert edges.path(key) == [(float(x), float(y)) for x, y in line.coords]


def test_a_draft_built_from_a_plain_dict_is_indexed() -> None:
    draft = Draft(pos={"a": (0.0, 0.0), "b": (3.0, 0.25)}, edges={7: ("a", "b", _line(0))})
    assert draft.incident("b") == [7]
    assert draft.path_from(7, "b")[0] == (3.0, 0.25)
    copy = draft.copy()
    copy.split(7, 1.0)
    assert draft.incident("b") == [7] and copy.incident("b") != [7]
