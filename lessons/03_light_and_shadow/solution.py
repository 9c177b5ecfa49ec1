"""Lesson 3, a solution."""

import math


def estimate_normal(sdf, p, h):
    x, y, z = p
    g = (sdf((x + h, y, z)) - sdf((x - h, y, z)),
         sdf((x, y + h, z)) - sdf((x, y - h, z)),
         sdf((x, y, z + h)) - sdf((x, y, z - h)))
    length = math.sqrt(sum(v * v for v in g))
    return tuple(v / length for v in g) if length else (0.0, 0.0, 0.0)
