"""Lesson 6, a solution."""

import math


def sdf_capsule(p, a, b, radius):
    pa = [p[k] - a[k] for k in range(3)]
    ba = [b[k] - a[k] for k in range(3)]
    h = sum(pa[k] * ba[k] for k in range(3)) / sum(c * c for c in ba)
    h = min(max(h, 0.0), 1.0)
    return math.sqrt(sum((pa[k] - h * ba[k]) ** 2 for k in range(3))) - radius


def op_round(d, radius):
    return d - radius


def op_onion(d, thickness):
    return abs(d) - thickness


def repeat_point(p, period, limit):
    q = []
    for k in range(3):
        if period[k] == 0.0:
            q.append(p[k])
            continue
        cell = math.floor(p[k] / period[k] + 0.5)
        if limit is not None:
            cell = min(max(cell, -limit[k]), limit[k])
        q.append(p[k] - period[k] * cell)
    return tuple(q)


def twist_bound(k, rho):
    a = abs(k) * rho
    return (a + math.sqrt(a * a + 4.0)) / 2


def ambient_occlusion(sdf, p, n, samples, step, strength):
    total, weight = 0.0, 0.5
    for i in range(1, samples + 1):
        h = i * step
        total += weight * (h - sdf([p[k] + h * n[k] for k in range(3)]))
        weight /= 2
    return min(max(1.0 - strength * total / step, 0.0), 1.0)


def sub_pixels(n):
    steps = [(a + 0.5) / n - 0.5 for a in range(n)]
    return [(du, dv) for dv in steps for du in steps]
