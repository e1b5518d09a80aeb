"""The factsheet our simulated AGV publishes: what it is and which parts of VDA 5050 it does.

Figures come from the AGV model (`warehouse.agv`); the rest says what `agents.vda_vehicle`
implements: differential drive, `pick` and `drop` on nodes, `cancelOrder`, `stateRequest` and
`factsheetRequest` as instant actions, trajectories on edges, no zones or maps of its own.
"""

from __future__ import annotations

from typing import Any

from agents.vda_vehicle import INSTANT_ACTIONS, LOAD_ACTIONS
from protocol.vda5050 import AgvId, Factsheet
from warehouse.agv import AGV, AgvSpec

PALLET_KG = 1000.0
"""Most a EUR pallet may carry; our model AGV has no stated payload (an assumption)."""

_LOAD_PARAMETERS = [
    {"key": "stationType", "valueDataType": "STRING", "isOptional": True},
    {"key": "loadType", "valueDataType": "STRING", "isOptional": True},
]


def factsheet(agv: AgvId, spec: AgvSpec = AGV) -> Factsheet:
    """The factsheet of one vehicle, headerId 0 and no timestamp (stamped as it is sent)."""
    actions: list[dict[str, Any]] = [
        {"actionType": name, "actionScopes": ["NODE"], "actionParameters": _LOAD_PARAMETERS}
        for name in LOAD_ACTIONS
    ] + [{"actionType": name, "actionScopes": ["INSTANT"]} for name in INSTANT_ACTIONS]
    half_l, half_w = spec.length_m / 2, spec.width_m / 2
    return Factsheet(
        header_id=0,
        timestamp="",
        version="2.0.0",
        manufacturer=agv.manufacturer,
        serial_number=agv.serial_number,
        type_specification={
            "seriesName": "loadmaster-pymunk",
            "seriesDescription": "Loadmaster's simulated AGV (pymunk)",
            "agvKinematic": "DIFF",
            "agvClass": "FORKLIFT",
            "maxLoadMass": PALLET_KG,
            "localizationTypes": ["NATURAL"],
            "navigationTypes": ["AUTONOMOUS"],
        },
        physical_parameters={
            "speedMin": 0.0,
            "speedMax": spec.max_speed_m_s,
            "accelerationMax": spec.max_accel_m_s2,
            "decelerationMax": spec.max_accel_m_s2,
            "heightMax": spec.height_m,
            "width": spec.width_m,
            "length": spec.length_m,
        },
        protocol_limits={
            "maxStringLens": {},
            "maxArrayLens": {},
            "timing": {"minOrderInterval": 0.0, "minStateInterval": 0.0},
        },
        protocol_features={
            "optionalParameters": [
                {"parameter": "order.edges.trajectory", "support": "SUPPORTED"},
                {"parameter": "order.nodes.nodePosition", "support": "REQUIRED"},
            ],
            "agvActions": actions,
        },
        agv_geometry={
            "envelopes2d": [
                {
                    "set": "default",
                    "polygonPoints": [
                        {"x": x, "y": y}
                        for x, y in (
                            (half_l, half_w),
                            (-half_l, half_w),
                            (-half_l, -half_w),
                            (half_l, -half_w),
                        )
                    ],
                }
            ]
        },
        load_specification={"loadPositions": ["forks"]},
    )
