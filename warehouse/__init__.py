"""The warehouse as every part of Loadmaster sees it: floorplan, lane graph, stations, orders.

Supervisor, WAREHOUSim, sim2d and the vehicle agents all import this package; it imports none
of them, so an agent never depends on the supervisor's internals.
"""
