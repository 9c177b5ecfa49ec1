"""Lesson 2, a solution."""

import math


def sdf_sphere(p, center, radius):
    return math.sqrt(sum((p[k] - center[k]) ** 2 for k in range(3))) - radius


def sdf_box(p, center, half_size):
    q = [abs(p[k] - center[k]) - half_size[k] for k in range(3)]
    outside = math.sqrt(sum(max(v, 0.0) ** 2 for v in q))
    inside = min(max(q), 0.0)
    return outside + inside
