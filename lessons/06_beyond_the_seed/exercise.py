"""Lesson 6 exercise: beyond the seed.

Grade them with:  raymarch lesson 6 --check
"""

import math  # noqa: F401 - math.sqrt and math.floor are useful here


def sdf_capsule(p, a, b, radius):
    """The distance from p to the capsule: every point within radius of the segment a-b.
    With h = clamp((p - a) . (b - a) / |b - a|^2, 0, 1): |p - a - h (b - a)| - radius."""
    raise NotImplementedError


def op_round(d, radius):
    """Round a shape at distance d: its surface pushed out by radius, its edges rounded."""
    raise NotImplementedError


def op_onion(d, thickness):
    """A hollow shell reaching thickness to either side of the surface at distance d."""
    raise NotImplementedError


def repeat_point(p, period, limit):
    """p taken into its own cell of the grid of copies at k * period (per axis; an axis whose
    period is 0 is not repeated); limit is None (an infinite grid) or the most copies each
    side, per axis. Returns the point (x, y, z) at which the child is evaluated."""
    raise NotImplementedError


def twist_bound(k, rho):
    """L, the largest stretch of a twist of k radians per unit length at radius rho from
    its axis: with a = |k| rho, (a + sqrt(a^2 + 4)) / 2. The twist divides by it."""
    raise NotImplementedError


def ambient_occlusion(sdf, p, n, samples, step, strength):
    """How open the surface at p (normal n) is: with h_i = i step, i = 1 .. samples,
    clamp(1 - strength * sum 2^-i (h_i - sdf(p + h_i n)) / step, 0, 1)."""
    raise NotImplementedError


def sub_pixels(n):
    """The n x n anti-aliasing grid: a list of n * n offsets (du, dv) from the pixel's
    centre, each at the centre of its cell of the pixel."""
    raise NotImplementedError
