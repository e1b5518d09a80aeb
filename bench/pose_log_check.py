"""An independent footprint check over the agents' own pose logs; no supervisor state is read.

Each agent's `--pose-log` holds where its pymunk body was, stamped with the unix wall time
its physics computed it (`agents.pose_log`). The checker samples every vehicle at common wall
times (every `period_s`, and at every logged pose of any vehicle, so a burst of physics after
a pause is seen pose by pose), interpolating linearly between a vehicle's logged poses
(heading along the shorter way round) and holding its last pose after its log ends; a
vehicle counts only from its first logged pose on. A vehicle whose process is dead stands
still, so the gap in its log is bridged by a pose that does not move (its restart begins
where its state file says). Every pair of vehicles is tested with `warehouse.footprint` at
every sample; touching within 1 mm is no overlap. The minimum gap is `footprint_gap`'s (the
separating distance when close, a lower bound on it when far apart). Lifts and drops are
counted from the logged load.

`--clock paced` checks on the agents' pacing times instead: there a vehicle whose physics
caught up after waiting for the supervisor moved during the wait, that is before the command
that let it move was sent. Run `python -m bench.pose_log_check LOG...`; prints JSON.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from warehouse.agv import AGV, AgvSpec
from warehouse.footprint import footprint_gap

PERIOD_S = 0.01  # wall seconds between samples; at 10x speed that is 2 cm of travel at 2 m/s
TOLERANCE_M = 1e-3


@dataclass(frozen=True)
class PoseTrack:
    """One vehicle's logged poses, sorted by wall time (arrays of equal length)."""

    wall: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray  # unwrapped, so linear interpolation turns the shorter way
    lifts: int
    drops: int


@dataclass
class Overlap:
    """Two vehicles whose footprints overlapped from `start_wall` to `end_wall`."""

    pair: tuple[str, str]
    start_wall: float
    end_wall: float
    depth_m: float
    poses: tuple[tuple[float, float, float], tuple[float, float, float]]


@dataclass
class Report:
    vehicles: list[str]
    samples: int
    overlaps: list[Overlap] = field(default_factory=list)
    min_gap_m: float = math.inf
    min_gap_pair: tuple[str, str] | None = None
    lifts: int = 0
    drops: int = 0

    def as_json(self, show: int = 5) -> dict[str, object]:
        return {
            "vehicles": self.vehicles,
            "samples": self.samples,
            "overlaps": len(self.overlaps),
            "overlap_list": [
                {
                    "pair": list(o.pair),
                    "start_wall": round(o.start_wall, 3),
                    "end_wall": round(o.end_wall, 3),
                    "depth_m": round(o.depth_m, 4),
                    "poses": [[round(v, 3) for v in p] for p in o.poses],
                }
                for o in self.overlaps[:show]
            ],
            "min_gap_m": None if math.isinf(self.min_gap_m) else round(self.min_gap_m, 4),
            "min_gap_pair": None if self.min_gap_pair is None else list(self.min_gap_pair),
            "lifts": self.lifts,
            "drops": self.drops,
        }


def read_track(path: Path, clock: str = "wall") -> PoseTrack | None:
    """A pose log as a PoseTrack on `clock` ("wall" or "paced", see `agents.pose_log`); None if
    it holds no pose. A torn last line is skipped."""
    rows: list[dict[str, object]] = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    if not rows:
        return None
    for row in rows:
        row["at"] = row.get(clock, row["wall"])
    rows.sort(key=lambda r: float(r["at"]))  # type: ignore[arg-type]
    loads = [r["load"] for r in rows]
    lifts = sum(1 for a, b in itertools.pairwise(loads) if a is None and b is not None)
    drops = sum(1 for a, b in itertools.pairwise(loads) if a is not None and b is None)
    column = {k: np.array([float(r[k]) for r in rows]) for k in ("at", "x", "y", "theta")}  # type: ignore[arg-type]
    return PoseTrack(
        column["at"], column["x"], column["y"], np.unwrap(column["theta"]), lifts, drops
    )


def check(
    tracks: Mapping[str, PoseTrack], period_s: float = PERIOD_S, agv: AgvSpec = AGV
) -> Report:
    """Sample all tracks at common wall times and test every pair's footprints."""
    names = sorted(tracks)
    report = Report(names, 0)
    report.lifts = sum(t.lifts for t in tracks.values())
    report.drops = sum(t.drops for t in tracks.values())
    if not tracks:
        return report
    start = min(float(t.wall[0]) for t in tracks.values())
    end = max(float(t.wall[-1]) for t in tracks.values())
    grid = np.arange(start, end + period_s, period_s)
    times = np.union1d(grid, np.concatenate([t.wall for t in tracks.values()]))
    report.samples = len(times)
    sampled = {n: _sample(tracks[n], times) for n in names}
    near = 2 * agv.half_diagonal_m
    for a, b in itertools.combinations(names, 2):
        (xa, ya, ha, pa), (xb, yb, hb, pb) = sampled[a], sampled[b]
        both = pa & pb
        distance = np.hypot(xa - xb, ya - yb)
        if both.any():
            far = float(distance[both].min()) - near
            if far < report.min_gap_m:
                report.min_gap_m, report.min_gap_pair = far, (a, b)
        open_overlap: Overlap | None = None
        for i in np.flatnonzero(both & (distance < near)):
            pose_a = (float(xa[i]), float(ya[i]), float(ha[i]))
            pose_b = (float(xb[i]), float(yb[i]), float(hb[i]))
            gap = footprint_gap(pose_a, pose_b, agv)
            if gap < report.min_gap_m:
                report.min_gap_m, report.min_gap_pair = gap, (a, b)
            if gap >= -TOLERANCE_M:
                open_overlap = None
                continue
            wall = float(times[i])
            if open_overlap is not None and wall - open_overlap.end_wall <= 1.5 * period_s:
                open_overlap.end_wall = wall
                open_overlap.depth_m = max(open_overlap.depth_m, -gap)
            else:
                open_overlap = Overlap((a, b), wall, wall, -gap, (pose_a, pose_b))
                report.overlaps.append(open_overlap)
    report.overlaps.sort(key=lambda o: o.start_wall)
    return report


def _sample(
    track: PoseTrack, times: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """x, y, heading at `times` and whether the vehicle is there yet (its log has begun)."""
    present = times >= track.wall[0]
    return (
        np.interp(times, track.wall, track.x),
        np.interp(times, track.wall, track.y),
        np.interp(times, track.wall, track.theta),
        present,
    )


def check_files(paths: Sequence[Path], period_s: float = PERIOD_S, clock: str = "wall") -> Report:
    """Check the pose logs in `paths`; each vehicle is named by its file's stem."""
    tracks = {}
    for path in paths:
        track = read_track(path, clock)
        if track is not None:
            tracks[path.name.split(".")[0]] = track
    return check(tracks, period_s)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.pose_log_check")
    parser.add_argument("logs", type=Path, nargs="+")
    parser.add_argument("--period", type=float, default=PERIOD_S, help="wall seconds")
    parser.add_argument("--clock", choices=["wall", "paced"], default="wall")
    args = parser.parse_args(argv)
    print(json.dumps(check_files(args.logs, args.period, args.clock).as_json(), indent=2))


if __name__ == "__main__":
    main()
