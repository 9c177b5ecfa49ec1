"""Three-component vectors as plain tuples: the little algebra every lesson uses.

The hot loops (the march and the SDFs) work on bare ``x, y, z`` floats because
function calls and tuples cost time in Python; everything else reads better with
these helpers.
"""

from __future__ import annotations

from math import sqrt

Vec3 = tuple[float, float, float]


def add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(a: Vec3, s: float) -> Vec3:
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a: Vec3, b: Vec3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Vec3, b: Vec3) -> Vec3:
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


def length(a: Vec3) -> float:
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def normalize(a: Vec3) -> Vec3:
    """a / |a|.  The caller makes sure ``a`` is not the zero vector."""
    n = length(a)
    return (a[0] / n, a[1] / n, a[2] / n)


def unit(a: Vec3) -> Vec3:
    """a / |a| for any non-zero a, even one whose squared length under- or overflows:
    such an a is scaled by its largest component first.  Other vectors get exactly
    :func:`normalize`'s bits."""
    n2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
    if 1e-300 < n2 < 1e300:
        return normalize(a)
    m = max(abs(a[0]), abs(a[1]), abs(a[2]))
    return normalize((a[0] / m, a[1] / m, a[2] / m))
