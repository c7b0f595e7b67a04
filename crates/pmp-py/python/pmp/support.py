"""Support polygons in plain Python: the convex hull of ground points and how far a point is
inside it. For checks that must not rest on pmp's own balance code (the Rust side has its
own hull, ``BalanceField``): the standing tests and the MuJoCo standing example use these."""

import numpy as np


def convex_hull(points):
    """The convex hull of 2-D points, counter-clockwise (Andrew's monotone chain), collinear
    points dropped: a list of (x, y) tuples."""
    p = sorted({(float(x), float(y)) for x, y, *_ in points})
    cross = lambda o, a, b: (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for q in p:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 0:
            lower.pop()
        lower.append(q)
    for q in reversed(p):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 0:
            upper.pop()
        upper.append(q)
    return lower[:-1] + upper[:-1]


def clearance(polygon, p):
    """How far the ground point ``p`` (its first two coordinates) is inside the convex,
    counter-clockwise ``polygon`` (m; negative outside): the least distance to an edge's line."""
    p = np.asarray(p, dtype=float)[:2]
    out = np.inf
    for a, b in zip(polygon, polygon[1:] + polygon[:1]):
        a, b = np.array(a), np.array(b)
        e = (b - a) / np.linalg.norm(b - a)
        out = min(out, np.array([-e[1], e[0]]) @ (p - a))
    return out
