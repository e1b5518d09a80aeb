"""`loadmaster orders`: every file checked, missions listed in loading order, errors on stderr."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from warehouse.model import Warehouse
from warehouse.orders import Stop, TruckOrder, order_to_xml
from warehouse.orders.orders_command import format_text, plan_files

from .conftest import ORDERS, REPO


def write(path: Path, order: TruckOrder) -> Path:
    path.write_bytes(order_to_xml(order))
    return path


def test_order_id_defaults_to_the_file_stem(tmp_path: Path, warehouse: Warehouse) -> None:
    path = write(
        tmp_path / "monday.xml", TruckOrder(truck="Truck-1", stops=[Stop(pallets={"A": 1})])
    )
    (planned,), errors = plan_files([path], warehouse)
    assert errors == []
    assert planned.order_id == "monday"
    assert planned.groups[0][0].id == "monday/s1/A/1"


def test_every_file_is_checked_and_each_bad_one_reported(
    tmp_path: Path, warehouse: Warehouse
) -> None:
    good = write(tmp_path / "good.xml", TruckOrder(truck="Truck-1", stops=[Stop(pallets={"A": 1})]))
    bad_truck = write(
        tmp_path / "t.xml", TruckOrder(truck="Truck-7", stops=[Stop(pallets={"A": 1})])
    )
    broken = tmp_path / "broken.xml"
    broken.write_bytes(b"<truck-order")
    planned, errors = plan_files([bad_truck, good, broken], warehouse)
    assert [p.path for p in planned] == [good]
    assert [e.where for e in errors] == [f"{bad_truck}:2", f"{broken}:1"]


def test_second_file_with_the_same_order_id_is_rejected(
    tmp_path: Path, warehouse: Warehouse
) -> None:
    order = TruckOrder(id="same", truck="Truck-1", stops=[Stop(pallets={"A": 1})])
    first, second = write(tmp_path / "a.xml", order), write(tmp_path / "b.xml", order)
    planned, errors = plan_files([first, second], warehouse)
    assert len(planned) == 1
    assert str(errors[0]) == f"{second}: order id 'same' is also used by {first}"


def test_text_lists_groups_in_loading_order(warehouse: Warehouse) -> None:
    (planned,), _ = plan_files([ORDERS / "s2" / "T2.xml"], warehouse)
    assert format_text(planned).splitlines()[1:] == [
        "  load 1: stop 3: A from Loading-A",
        "  load 2: stop 2: A from Loading-A, C from Loading-C, C from Loading-C",
        "  load 3: stop 1: A from Loading-A, B from Loading-B",
    ]


needs_mapfile = pytest.mark.skipif(
    importlib.util.find_spec("warehouse.mapfile") is None,
    reason="warehouse.mapfile not written yet",
)
VMAC_MAP = REPO / "maps" / "vmac2011.mif"


@needs_mapfile
@pytest.mark.skipif(not VMAC_MAP.exists(), reason="maps/vmac2011.mif absent")
def test_command_lists_the_s2_missions_as_json(capsys: pytest.CaptureFixture[str]) -> None:
    from loadmaster.cli import main

    files = [str(ORDERS / "s2" / "T1.xml"), str(ORDERS / "s2" / "T2.xml")]
    assert main(["orders", *files, "--map", str(VMAC_MAP), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    groups = [[m["pallet"] for m in g] for g in result["orders"][1]["groups"]]
    assert groups == [["A"], ["A", "C", "C"], ["A", "B"]]
    assert sum(len(g) for o in result["orders"] for g in o["groups"]) == 12


@needs_mapfile
@pytest.mark.skipif(not VMAC_MAP.exists(), reason="maps/vmac2011.mif absent")
def test_command_reports_a_bad_file_and_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from loadmaster.cli import main

    bad = write(tmp_path / "x.xml", TruckOrder(truck="Truck-1", stops=[Stop(pallets={"Z": 1})]))
    assert main(["orders", str(ORDERS / "s1" / "T1.xml"), str(bad), "--map", str(VMAC_MAP)]) == 2
    captured = capsys.readouterr()
    assert "load 1: stop 1:" in captured.out
    assert (
        f"loadmaster orders: {bad}:4: stop 1: no loading station produces pallet type 'Z'"
        in captured.err
    )
