"""Loadmaster: a warehouse AGV fleet controller. The `loadmaster` command lives in `cli`."""
