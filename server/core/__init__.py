"""The sans-I/O supervisor core: decisions from events and timestamps, no sockets or clocks."""
