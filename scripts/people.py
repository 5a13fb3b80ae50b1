"""Where a person of a problem document is at time t: the walk the problem describes.

head_position_m + velocity_mps t for a constant velocity; a track's Bernstein curve; for
waypoints, the straight walk between them (the walk itself, not the planner's fitted
track). Before 0 and after the last time, the person stands. Shared by scripts/closed-loop
and scripts/crossing-demo, which tell path-follow and the figure where the person is.
"""
import math


def _bernstein(points, u):
    work = [list(p) for p in points]
    for level in range(len(work) - 1, 0, -1):
        for i in range(level):
            work[i] = [(1 - u) * a + u * b for a, b in zip(work[i], work[i + 1])]
    return work[0]


def head_at(person, t):
    """The head's position (m, 3-D) at t (s)."""
    if "track" in person:
        track = person["track"]
        u = min(max(t / track["duration_s"], 0.0), 1.0)
        return _bernstein(track["control_points_m"], u)
    if "waypoints" in person:
        ways = person["waypoints"]
        if t <= ways[0]["t_s"]:
            return list(ways[0]["position_m"])
        for a, b in zip(ways, ways[1:]):
            if t <= b["t_s"]:
                f = (t - a["t_s"]) / (b["t_s"] - a["t_s"])
                return [(1 - f) * p + f * q for p, q in zip(a["position_m"], b["position_m"])]
        return list(ways[-1]["position_m"])
    u = person.get("velocity_mps", [0.0, 0.0, 0.0])
    return [p + v * t for p, v in zip(person["head_position_m"], u)]


def velocity_at(person, t):
    """The head's velocity (m/s) at t (between waypoints, the segment's; at a waypoint,
    the next segment's)."""
    if "track" in person:
        track = person["track"]
        points, duration = track["control_points_m"], track["duration_s"]
        if not 0.0 <= t <= duration or len(points) < 2:
            return [0.0, 0.0, 0.0]
        m = len(points) - 1
        slopes = [[m * (q - p) / duration for p, q in zip(a, b)] for a, b in zip(points, points[1:])]
        return _bernstein(slopes, t / duration)
    if "waypoints" in person:
        ways = person["waypoints"]
        for a, b in zip(ways, ways[1:]):
            if a["t_s"] <= t < b["t_s"]:
                dt = b["t_s"] - a["t_s"]
                return [(q - p) / dt for p, q in zip(a["position_m"], b["position_m"])]
        return [0.0, 0.0, 0.0]
    return list(person.get("velocity_mps", [0.0, 0.0, 0.0]))


def standing(person):
    """The same person standing where they are at t = 0."""
    still = {k: v for k, v in person.items()
             if k not in ("velocity_mps", "track", "waypoints", "track_degree")}
    still["head_position_m"] = head_at(person, 0.0)
    return still


def distance(point, person, t):
    return math.dist(point, head_at(person, t))
