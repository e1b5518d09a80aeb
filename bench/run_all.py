"""Run every benchmark in bench/ and print their JSON together: `python -m bench.run_all`.

Each benchmark runs in its own process, so one that fails is reported and the rest still run.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

QUICK = (
    "map_build",
    "planning",
    "physics",
    "table3",
    "permissiveness",
    "decision_latency",
    "lanes",
)
SLOW = ("sweep", "live_vs_sim", "supervisor_load", "flood", "fuzz", "vda_load", "faults")


def main() -> None:
    names = QUICK + SLOW if "--all" in sys.argv else QUICK
    results = {}
    for name in names:
        if not (Path(__file__).parent / f"{name}.py").exists():
            results[name] = {"error": "benchmark not found"}
            continue
        print(f"bench.{name} ...", file=sys.stderr)
        done = subprocess.run(
            [sys.executable, "-m", f"bench.{name}"], capture_output=True, text=True, check=False
        )
        try:
            results[name] = json.loads(done.stdout)
        except json.JSONDecodeError:
            results[name] = {"error": f"exit {done.returncode}", "stderr": done.stderr[-2000:]}
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
