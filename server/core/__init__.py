"""The sans-I/O supervisor core: decisions from events and a timestamp, never a socket or a clock."""
