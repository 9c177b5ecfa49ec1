"""Lesson 6, a solution."""

import math


def sdf_capsule(p, a, b, radius):
    pax, pay, paz = p[0] - a[0], p[1] - a[1], p[2] - a[2]
    bax, bay, baz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    h = (pax * bax + pay * bay + paz * baz) / (bax * bax + bay * bay + baz * baz)
    h = min(max(h, 0.0), 1.0)
    x, y, z = pax - h * bax, pay - h * bay, paz - h * baz  # from the nearest point of the segment
    return math.sqrt(x * x + y * y + z * z) - radius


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
        total += weight * (h - sdf((p[0] + h * n[0], p[1] + h * n[1], p[2] + h * n[2])))
        weight /= 2
    return min(max(1.0 - strength * total / step, 0.0), 1.0)


def sub_pixels(n):
    steps = [(a + 0.5) / n - 0.5 for a in range(n)]
    return [(du, dv) for dv in steps for du in steps]
