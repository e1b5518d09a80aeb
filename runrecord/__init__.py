"""The run record: one stream of timed records for a run, live or simulated, and its readers.

A run log is JSON lines: a header, then core events, core outputs, pose samples and notes, each
stamped with simulation seconds, and, from WAREHOUSim, a closing result line. One module per
job: `schema` names the record kinds and the fields readers rely on, `writer` writes them (the
live recorder and WAREHOUSim both), `reader` reads and checks a file, `result` types the run's
figures, `fold` turns records into vehicle timelines with the core's phase names, and the
report (`report`, `measures`, `page`, `plots`, `table`) and the replay's views (`views`) are
built on those. It sits above the model and the core and below the service and the simulator.
"""
