"""The map a run log's header names, found on disk and shaped as the live `/map*` endpoints.

The log records only the map's path, as given when the run was made, so the file is looked for
relative to the log and to the repository as well as as written.
"""

from __future__ import annotations

import json
from pathlib import Path

from runrecord.reader import RunLog
from warehouse.errors import InputError
from warehouse.floorplan import Floorplan
from warehouse.mapfile import load_map
from warehouse.model import Warehouse
from warehouse.oneway import LaneLayout

REPO_ROOT = Path(__file__).resolve().parents[2]


def load_replay_map(log: RunLog) -> tuple[Warehouse, Floorplan | None]:
    """The warehouse named in the log's header and its floorplan.

    A `.geojson`/`.json` map is a lane graph only (no floorplan); anything else goes through
    the MIF/MID reader. Relative paths are tried as given, from the log's folder, then from the
    repository.
    """
    name = log.header.get("map")
    if not isinstance(name, str) or not name:
        raise InputError(f"{log.path}:1", "the header names no map")
    path = _find_map(Path(name), log.path.parent)
    if path is None:
        raise InputError(f"{log.path}:1", f"map {name} not found")
    if path.suffix.lower() in (".geojson", ".json"):
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            return Warehouse.from_geojson(data), None
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise InputError(str(path), f"not a lane graph GeoJSON ({error})") from None
    bundle = load_map(path, LaneLayout(log.header.get("lanes", LaneLayout.TWO_WAY)))
    return bundle.warehouse, bundle.floorplan


def _find_map(path: Path, log_dir: Path) -> Path | None:
    candidates = [path] if path.is_absolute() else [path, log_dir / path, REPO_ROOT / path]
    return next((p for p in candidates if p.is_file()), None)
