"""The Voronoi skeleton's deduplication of cell sides keeps the first copy of each side."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from warehouse.roadmap import _first_copies

_rows = st.lists(
    st.tuples(*[st.sampled_from([0.0, -0.0, 0.5, 1.0, -2.25]) for _ in range(4)]), max_size=60
)


@given(_rows)
def test_the_first_copy_of_every_row_is_kept_as_np_unique_keeps_it(
    rows: list[tuple[float, ...]],
) -> None:
    array = np.array(rows, dtype=float).reshape(-1, 4)
    _, first = np.unique(array, axis=0, return_index=True)
    assert _first_copies(array).tolist() == sorted(first.tolist())
