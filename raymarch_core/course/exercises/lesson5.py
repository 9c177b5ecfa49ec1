"""Lesson 5's exercises: union, intersection, difference and the smooth union, on two
distances a and b.  The references are csg.py's own functions."""

from __future__ import annotations

import random

from ... import csg
from ..grading import Case, Exercise, Mistake, fmt
from .invariances import swapped


def _pairs(seed: int = 6):
    rng = random.Random(seed)
    return [(rng.uniform(-2, 2), rng.uniform(-2, 2)) for _ in range(300)]


def _show(a) -> str:
    return f"a = {fmt(a[0])}, b = {fmt(a[1])}" + (f", k = {fmt(a[2])}" if len(a) > 2 else "")


UNION = Exercise(
    invariances=(swapped(0, 1, "a and b", "Inside either solid is the same either way round: min(a, b)."),),
    name="union", signature="union(a, b)", topic="the union: inside either solid",
    reference=csg.union,
    cases=(
        Case("outside both: the nearer surface", (0.7, 0.3)),
        Case("inside the first only", (-0.2, 0.5)),
        Case("inside both: the deeper one", (-0.2, -0.6)),
        Case("equal distances", (0.4, 0.4)),
    ),
    points=_pairs, points_name="random pairs", tolerance=0.0,
    mistakes=(
        Mistake("max", lambda a, b: max(a, b),
                "max keeps the farther surface, which is the intersection: a point is in the union when it is "
                "inside either solid, so the nearer surface counts, min(a, b)."),
        Mistake("sum", lambda a, b: a + b,
                "adding two distances gives no surface at all: the union's distance is one of the two, "
                "the nearer."),
    ),
    idea="a point is inside the union when it is inside either solid; the union's surface nearest to a point "
         "outside is the nearer of the two surfaces.",
    show=_show,
)

INTERSECTION = Exercise(
    invariances=(swapped(0, 1, "a and b", "Inside both solids is the same either way round: max(a, b)."),),
    name="intersection", signature="intersection(a, b)", topic="the intersection: inside both solids",
    reference=csg.intersection,
    cases=(
        Case("outside both: the farther surface", (0.7, 0.3)),
        Case("inside the first only: outside the result", (-0.2, 0.5)),
        Case("inside both: the shallower one", (-0.2, -0.6)),
        Case("equal distances", (0.4, 0.4)),
    ),
    points=lambda: _pairs(7), points_name="random pairs", tolerance=0.0,
    mistakes=(
        Mistake("min", lambda a, b: min(a, b),
                "min keeps the nearer surface, which is the union: a point is in the intersection only when it is "
                "inside both, so the farther surface counts, max(a, b)."),
        Mistake("product", lambda a, b: a * b,
                "multiplying two distances is not a distance: the intersection's is one of the two, the farther."),
    ),
    idea="a point is inside the intersection only when it is inside both solids; to reach the result from "
         "outside you must reach the farther of the two surfaces.",
    show=_show,
)

DIFFERENCE = Exercise(
    name="difference", signature="difference(a, b)", topic="the difference: the first solid, the second carved out",
    reference=csg.difference,
    cases=(
        Case("the carved solid fully inside: outside the result", (-1.0, -0.5)),
        Case("the carved solid far away: the first solid itself", (0.3, 2.0)),
        Case("inside the first, outside the second: inside the result", (-0.4, 0.2)),
        Case("outside the first", (0.6, -0.3)),
    ),
    points=lambda: _pairs(8), points_name="random pairs", tolerance=0.0,
    mistakes=(
        Mistake("operands swapped", lambda a, b: max(-a, b),
                "your operands are swapped: max(-a, b) carves the first solid out of the second; the difference "
                "keeps a and removes b, max(a, -b)."),
        Mistake("min, not max", lambda a, b: min(a, -b),
                "min and max are swapped: being inside a and outside b is like an intersection of a with the "
                "outside of b, so max(a, -b)."),
        Mistake("b not negated", lambda a, b: max(a, b),
                "this is the intersection: to carve b out, turn it inside out first, -b, then max(a, -b)."),
        Mistake("a - b", lambda a, b: a - b,
                "subtracting distances does not carve a solid: negate b's distance (its outside becomes the "
                "inside) and keep the farther, max(a, -b)."),
    ),
    idea="carving b out of a means keeping the points inside a that are outside b: turn b inside out, then "
         "take what is inside both.",
    show=_show,
)


def _smooth(clamp=True, quarter=True, over_k=True, sign=-1.0, base=min):
    def smin(a, b, k):
        h = k - abs(a - b)
        if clamp:
            h = max(h, 0.0)
        if over_k:
            h = h / k
            return base(a, b) + sign * h * h * k * (0.25 if quarter else 1.0)
        return base(a, b) + sign * h * h * (0.25 if quarter else 1.0)

    return smin


SMOOTH_UNION = Exercise(
    invariances=(swapped(0, 1, "a and b",
                 "The blend is symmetric in a and b: the h of one is 1 - h of the other, so "
                 "mix(b, a, h) - k h (1 - h) is the same either way round."),),
    name="smooth_union", signature="smooth_union(a, b, k)", topic="the smooth union (Quilez's polynomial smin)",
    reference=csg.smooth_union,
    cases=(
        Case("far apart (|a - b| > k): the plain union", (0.9, 0.1, 0.3)),
        Case("equal distances: the deepest fillet, min - k / 4", (0.5, 0.5, 0.4)),
        Case("half a blend radius apart", (0.3, 0.45, 0.3)),
        Case("both inside", (-0.3, -0.2, 0.5)),
    ),
    points=lambda: ((a, b, 0.25) for a, b in _pairs(9)), points_name="random pairs", tolerance=1e-12,
    mistakes=(
        Mistake("h not clamped", _smooth(clamp=False),
                "clamp h = max(k - |a - b|, 0): when the two distances differ by more than k the surfaces are "
                "too far apart to blend, and smin must be min."),
        Mistake("no quarter", _smooth(quarter=False),
                "the fillet is four times too deep: at |a - b| = 0 the smooth union lies k / 4 below min, so the "
                "term is h² k / 4."),
        Mistake("h not divided by k", _smooth(over_k=False),
                "h = max(k - |a - b|, 0) / k runs from 1 (equal distances) to 0: divide by k, then subtract "
                "h² k / 4.",
                variants=(lambda a, b, k: min(a, b) - max(k - abs(a - b), 0.0) ** 2 * k / 4,)),
        Mistake("plus instead of minus", _smooth(sign=1.0),
                "a smooth union fills the seam, so it is nearer than min: subtract the blend term, "
                "min - h² k / 4."),
        Mistake("smooth max", _smooth(base=max, sign=1.0),
                "this rounds an intersection (a smooth max): the union starts from min(a, b) and goes below it."),
    ),
    idea="near the seam, where the two distances are within k of each other, the smooth union lies a little "
         "below min so that the surfaces melt into each other; elsewhere it is min.",
    show=_show,
)

EXERCISES = [UNION, INTERSECTION, DIFFERENCE, SMOOTH_UNION]
