"""Lesson 3, a solution."""

import math


def estimate_normal(sdf, p, h):
    x, y, z = p
    g = (sdf((x + h, y, z)) - sdf((x - h, y, z)),
         sdf((x, y + h, z)) - sdf((x, y - h, z)),
         sdf((x, y, z + h)) - sdf((x, y, z - h)))
    length = math.sqrt(sum(v * v for v in g))
    return tuple(v / length for v in g) if length else (0.0, 0.0, 0.0)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def lambert(n, l):
    return max(dot(n, l), 0.0)


def blinn_phong(n, l, v, shininess):
    half = tuple(l[k] + v[k] for k in range(3))
    length = math.sqrt(dot(half, half))
    if length == 0.0:
        return 0.0
    return max(dot(n, half) / length, 0.0) ** shininess


def hard_shadow(sdf, p, n, l, t_max, delta, max_steps):
    ox, oy, oz = p[0] + delta * n[0], p[1] + delta * n[1], p[2] + delta * n[2]  # o = p + delta n
    t = delta
    for _ in range(max_steps):
        if t >= t_max:
            return 1.0
        d = sdf((ox + t * l[0], oy + t * l[1], oz + t * l[2]))
        if d < delta / 4:
            return 0.0
        t += d
    return 1.0


def soft_shadow(sdf, p, n, l, t_max, delta, max_steps, k):
    ox, oy, oz = p[0] + delta * n[0], p[1] + delta * n[1], p[2] + delta * n[2]  # o = p + delta n
    t = delta
    s = 1.0
    for _ in range(max_steps):
        if t >= t_max:
            break
        d = sdf((ox + t * l[0], oy + t * l[1], oz + t * l[2]))
        if d < delta / 4:
            return 0.0
        s = min(s, k * d / t)
        t += d
    return s
