"""The supervisor's HTTP API (FastAPI): orders, vehicles, status, map, events, metrics."""

from server.api.app import create_app

__all__ = ["create_app"]
