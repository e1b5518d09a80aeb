"""The data that ships inside the package: reference maps, the paper's scenarios, the web page.

In a checkout `loadmaster/maps`, `loadmaster/orders` and `loadmaster/web` are symlinks to the
top-level folders users name on the command line (`maps/vmac2011.mif`); a wheel holds copies.
Either way they are found through `importlib.resources`, never relative to the source tree, so
`pip install .` works the same as an editable install. The files must be on disk (a zipped
install is refused) because GDAL reads the maps by path.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

__all__ = ["PACKAGE", "REFERENCE_MAP", "SCENARIOS", "maps_dir", "scenario_orders", "web_dir"]

PACKAGE = "loadmaster"
SCENARIOS = ("s1", "s2", "s3")


def _folder(name: str) -> Path:
    folder = files(PACKAGE) / name
    if not isinstance(folder, Path):
        raise RuntimeError(f"{PACKAGE} must be installed as files on disk to read {name}/")
    return folder


def maps_dir() -> Path:
    """The reference floorplans (MIF/MID pairs)."""
    return _folder("maps")


def web_dir() -> Path:
    """The live page: index.html, app.js, style.css, favicon.svg."""
    return _folder("web")


def scenario_orders(name: str) -> list[Path]:
    """The truck order files of paper scenario `name` (one of SCENARIOS), sorted by name.

    KeyError for a name that is not a scenario.
    """
    if name not in SCENARIOS:
        raise KeyError(name)
    return sorted((_folder("orders") / name).glob("*.xml"))


REFERENCE_MAP = maps_dir() / "vmac2011.mif"
