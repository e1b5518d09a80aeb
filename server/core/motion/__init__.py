"""The motion layer, shared by the live service and WAREHOUSim (sans-I/O).

The core grants lanes; vehicles drive paths. Between the two, written once:
- `legs`: a grant (`cmd.Proceed`) as legs along the lane, each ending at a mark;
- `convoy`: who is physically on which lane, front first, and how far a follower may be
  released behind the vehicle ahead of it;
- `marks`: a mark a vehicle passed (a place along a released leg) as the core event it means.
"""
