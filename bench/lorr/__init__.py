"""League of Robot Runners side by side: Loadmaster's assignment and safety scheduling on
LoRR problems, under LoRR v2.1.2's rules, checked by an independent referee.

`python -m bench.lorr PROBLEM.json --steps 1000` prints one JSON object (see `__main__`).
"""
