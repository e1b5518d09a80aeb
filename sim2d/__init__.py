"""sim2d: a pymunk physics world holding the floorplan's walls and one AGV."""

from sim2d.world import World

__all__ = ["World"]
