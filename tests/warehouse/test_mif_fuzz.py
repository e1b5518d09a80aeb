"""Damaged MIF/MID files (real maps and GDAL's samples: bytes flipped, numbers replaced by inf,
nan, 400 digits, negatives or nothing, files cut short, MID rows removed or repeated) give a
floorplan or a MapError, never another exception; `bench.fuzz` runs the same by the thousand."""

from __future__ import annotations

import random
import tempfile
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from bench.mutations import MapMutant, mutate_map
from warehouse.errors import MapError
from warehouse.mapfile import load_map
from warehouse.mif import read_floorplan
from warehouse.quality import quality_report

MAPS = Path(__file__).resolve().parents[2] / "maps"


def _gdal_samples() -> list[Path]:
    """../shared/data/gdal-mitab from the checkout or any folder above it (a worktree)."""
    for parent in MAPS.parents:
        folder = parent / "shared" / "data" / "gdal-mitab"
        if folder.is_dir():
            return sorted(folder.glob("*.mif"))
    return []


def _pair(mif: Path) -> tuple[str, bytes, bytes | None]:
    mid = mif.with_suffix(".mid")
    return mif.name, mif.read_bytes(), mid.read_bytes() if mid.is_file() else None


OURS = [_pair(path) for path in sorted(MAPS.glob("*.mif"))]
SOURCES = OURS + [_pair(path) for path in _gdal_samples()]


def written(folder: Path, mutant: MapMutant) -> Path:
    mif = folder / "fuzzed.mif"
    mif.write_bytes(mutant.mif)
    if mutant.mid is not None:
        mif.with_suffix(".mid").write_bytes(mutant.mid)
    return mif


@settings(max_examples=200, deadline=None)
@given(st.randoms(use_true_random=False), st.sampled_from(SOURCES))
def test_damaged_file_reads_or_gives_a_map_error(
    rng: random.Random, source: tuple[str, bytes, bytes | None]
) -> None:
    _name, mif, mid = source
    with tempfile.TemporaryDirectory() as folder:
        path = written(Path(folder), mutate_map(rng, mif, mid))
        try:
            read_floorplan(path)
        except MapError as error:
            assert str(path) in str(error) and str(error).isprintable()


@settings(max_examples=25, deadline=None)
@given(st.randoms(use_true_random=False), st.sampled_from(OURS))
def test_damaged_map_builds_and_reports_or_gives_a_map_error(
    rng: random.Random, source: tuple[str, bytes, bytes | None]
) -> None:
    """What `loadmaster map` does: load (read and build the lane graph), then the figures."""
    _name, mif, mid = source
    with tempfile.TemporaryDirectory() as folder:
        path = written(Path(folder), mutate_map(rng, mif, mid))
        try:
            quality_report(load_map(path))
        except MapError as error:
            assert str(path) in str(error) and str(error).isprintable()
