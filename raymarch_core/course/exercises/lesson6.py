"""Lesson 6's exercises, beyond the seed: the capsule, round and onion, the repeat's point,
the twist's bound, ambient occlusion and the anti-aliasing grid.

The references are the project's own: shapes.Capsule, operators.Round, Onion and Twist's
shear_stretch, light.ambient_occlusion and camera.sub_pixels; repeat_point is the rule of
operators.Repeat for the point's own cell (Repeat also asks the neighbour cells).
"""

from __future__ import annotations

import math
import random

from ... import light
from ...camera import sub_pixels as project_sub_pixels
from ...compile import compile_distance
from ...csg import Union
from ...operators import Onion, Round, shear_stretch
from ...sdf import Box, Plane, Sphere
from ...shapes import Capsule
from ...vec import add, dot, length, scale, sub
from ..grading import Case, Exercise, Mistake, fmt, point_sdf
from ..guard import WrongReturn, describe, number
from .invariances import moved_together, negated, swapped
from .points import points

# --- sdf_capsule ------------------------------------------------------------------------


def sdf_capsule(p, a, b, radius):
    return Capsule(a=tuple(a), b=tuple(b), radius=radius).distance()(*p)


def _capsule(clamp=True, squared=True, from_a=True, radius=True):
    def f(p, a, b, r):
        pa, ba = sub(p, a), sub(b, a)
        h = dot(pa if from_a else p, ba) / (dot(ba, ba) if squared else length(ba))
        if clamp:
            h = min(max(h, 0.0), 1.0)
        return length(sub(pa, scale(ba, h))) - (r if radius else 0.0)

    return f


A, B, R = (-0.5, -0.3, 0.2), (0.6, 0.4, -0.3), 0.35
CAPSULE = Exercise(
    invariances=(moved_together("capsule", 1, 2), swapped(1, 2, "its two end points a and b",
                 "The capsule from a to b is the capsule from b to a.")),
    name="sdf_capsule", signature="sdf_capsule(p, a, b, radius)",
    topic="the capsule: every point within r of the segment a-b",
    reference=sdf_capsule,
    cases=(
        Case("beside the middle of the segment", ((0.05, 1.0, -0.05), A, B, R)),
        Case("past the end b: the distance to its round cap", ((1.6, 0.9, -0.8), A, B, R)),
        Case("before the end a", ((-1.5, -1.0, 0.7), A, B, R)),
        Case("inside the capsule: negative", ((0.1, 0.1, 0.0), A, B, R)),
        Case("a segment that does not start at the origin, seen from the origin", ((0.0, 0.0, 0.0),
                                                                                  (1.0, 1.0, 0.0), (2.0, 1.0, 0.0),
                                                                                  0.2)),
    ),
    points=lambda: ((p, A, B, R) for p in points(300, 2.0, 61)), points_name="random points",
    mistakes=(
        Mistake("h not clamped", _capsule(clamp=False),
                "past either end the nearest point of the segment is that end: clamp h to [0, 1]. Unclamped, "
                "you measure to the whole infinite line, an endless cylinder."),
        Mistake("divided by |b - a|", _capsule(squared=False),
                "h is a fraction of the segment, 0 at a and 1 at b: dot(p - a, b - a) is |p - a| |b - a| cos, so "
                "divide it by |b - a|² (dot(b - a, b - a)), not by |b - a|."),
        Mistake("projected p, not p - a", _capsule(from_a=False),
                "project the point as seen from a, p - a, onto b - a, to find h; projecting p itself works only "
                "when a is the origin."),
        Mistake("radius not subtracted", _capsule(radius=False),
                "this is the distance to the segment itself, a line with no thickness: the capsule's surface is "
                "r further out, so subtract the radius."),
    ),
    idea="find the point of the segment nearest to p (project p - a on b - a, and keep it between the two ends), "
         "then the capsule is a sphere of radius r around that point.",
    show=lambda a: f"p = {fmt(a[0])}, a = {fmt(a[1])}, b = {fmt(a[2])}, radius = {fmt(a[3])}",
)

# --- op_round and op_onion --------------------------------------------------------------


_ANY = Sphere(center=(0.0, 0.0, 0.0), radius=1.0)  # a child for the node; its distance is given


def op_round(d, radius):
    return Round(radius=radius, children=(_ANY,)).distance((lambda x, y, z: d,))(0.0, 0.0, 0.0)


def op_onion(d, thickness):
    return Onion(thickness=thickness, children=(_ANY,)).distance((lambda x, y, z: d,))(0.0, 0.0, 0.0)


def _distances(seed: int):
    rng = random.Random(seed)
    return [(rng.uniform(-2.0, 2.0), rng.uniform(0.01, 0.5)) for _ in range(300)]


ROUND = Exercise(
    name="op_round", signature="op_round(d, radius)", topic="round: the surface pushed out by r, d - r",
    reference=op_round,
    cases=(
        Case("outside the child: r nearer to the rounded surface", (0.7, 0.2)),
        Case("on the child's surface: r inside the rounded one", (0.0, 0.15)),
        Case("inside the child", (-0.3, 0.1)),
        Case("far away: the rounded surface is still r nearer", (2.5, 0.4)),
    ),
    points=lambda: _distances(62), points_name="random distances", tolerance=1e-12,
    mistakes=(
        Mistake("d + r", lambda d, r: d + r,
                "adding r shrinks the shape: the rounded surface lies r further out than the child's, so every "
                "point is r nearer to it, d - r."),
        Mistake("abs(d) - r", lambda d, r: abs(d) - r,
                "abs makes a shell (that is the onion): the inside of a rounded shape stays inside, so keep the "
                "sign, d - r.",
                invisible="abs(d) - r differs from d - r only deeper than r inside the child, where no ray, "
                          "normal or occlusion sample goes"),
        Mistake("d * r", lambda d, r: d * r,
                "multiplying scales the distance without moving the surface: round moves the zero set out by r, "
                "d - r."),
    ),
    idea="the rounded shape is every point within r of the child: its surface is where the child's distance "
         "equals r.",
    show=lambda a: f"d = {fmt(a[0])}, radius = {fmt(a[1])}",
)

ONION = Exercise(
    invariances=(negated(0, "the child's distance d",
                 "The shell is the same on both sides of the child's surface: use |d|."),),
    name="op_onion", signature="op_onion(d, thickness)",
    topic="onion: a shell reaching t to either side of the surface, |d| - t",
    reference=op_onion,
    cases=(
        Case("far outside the child", (0.8, 0.05)),
        Case("on the child's surface: inside the shell", (0.0, 0.05)),
        Case("deep inside the child: outside the shell again", (-0.6, 0.05)),
        Case("just inside the child, within the shell", (-0.02, 0.05)),
    ),
    points=lambda: _distances(63), points_name="random distances", tolerance=1e-12,
    mistakes=(
        Mistake("no abs", lambda d, t: d - t,
                "without abs this is round: the whole inside stays solid. The shell is thin on both sides of the "
                "surface, so measure |d|, how far from the surface on either side, then subtract t."),
        Mistake("abs(d - t)", lambda d, t: abs(d - t),
                "take |d| first, then subtract t: |d - t| is never negative, so no point is ever inside the shell."),
        Mistake("half the thickness", lambda d, t: abs(d) - t / 2,
                "here the thickness t reaches t to either side of the surface (as in Quilez's onion): subtract t, "
                "not t / 2."),
        Mistake("sign turned round", lambda d, t: t - abs(d),
                "the sign is turned round: inside the shell (|d| < t) the distance must be negative, |d| - t."),
    ),
    idea="the shell is every point within t of the child's surface, on either side of it: |d| is the distance "
         "to that surface from inside as well as from outside.",
    show=lambda a: f"d = {fmt(a[0])}, thickness = {fmt(a[1])}",
)

# --- repeat_point -----------------------------------------------------------------------


def _repeat(cell_of=lambda x: math.floor(x + 0.5), clamp=True, low=lambda limit: -limit, times_period=True):
    """repeat_point, or with one thing changed: the cell number k = cell_of(p / period), clamped
    to [low(limit), limit], the point moved by k periods (or by k)."""

    def f(p, period, limit=None):
        q = []
        for k in range(3):
            s = period[k]
            if s == 0.0:
                q.append(p[k])
                continue
            cell = cell_of(p[k] / s)
            if clamp and limit is not None:
                cell = min(max(cell, low(limit[k])), limit[k])
            q.append(p[k] - (s * cell if times_period else cell))
        return tuple(q)

    return f


repeat_point = _repeat()
"""Repeat's point in its own cell, p - period * round(p / period) per repeated axis (the
project's Repeat also asks the neighbour cells, from the child's bounds)."""


def _repeat_points(seed: int):
    rng = random.Random(seed)
    out = []
    for n in range(300):
        period = (rng.uniform(0.5, 2.0), 0.0 if n % 3 == 0 else rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0))
        limit = None if n % 2 else (rng.randint(0, 3), rng.randint(0, 3), rng.randint(0, 3))
        out.append((tuple(rng.uniform(-6.0, 6.0) for _ in range(3)), period, limit))
    return out


UNIT = (1.0, 1.0, 1.0)
REPEAT = Exercise(
    invariances=(negated(0, "the point p",
                 "The copies sit symmetrically about the origin, so -p is in the mirrored cell, at the mirrored place.",
                 lambda v, a: tuple(-x for x in v)),),
    name="repeat_point", signature="repeat_point(p, period, limit)",
    topic="repetition: the point taken into its own cell, p - period round(p / period)",
    reference=repeat_point,
    cases=(
        Case("in the cell around the origin: p itself", ((0.3, -0.2, 0.1), UNIT, None)),
        Case("two cells over along x", ((2.3, 0.1, -0.2), UNIT, None)),
        Case("on the negative side", ((-1.7, -0.6, 0.4), UNIT, None)),
        Case("an axis with period 0 is not repeated", ((3.2, 5.0, -2.7), (1.0, 0.0, 2.0), None)),
        Case("limited: inside the grid, as if infinite", ((1.2, 0.0, -0.9), (1.0, 0.0, 1.0), (2, 0, 2))),
        Case("limited: past the last copy, the last copy's cell", ((4.3, 0.0, -3.8), (1.0, 0.0, 1.0), (2, 0, 2))),
    ),
    points=lambda: _repeat_points(64), points_name="random points and grids",
    mistakes=(
        Mistake("floor, not round", _repeat(cell_of=math.floor),
                "floor puts the copy at its cell's corner: the copy k sits at k period, in the middle of its "
                "cell, so take the nearest k, round(p / period) (x % period makes the same mistake). Your copies "
                "are half a cell off."),
        Mistake("x % period", _repeat(cell_of=math.floor, clamp=False),
                "x % period puts the copy at its cell's corner, half a cell off, and knows no limit: take the "
                "nearest cell number k = round(p / period), clamp it to [-limit, limit] when there is one, and "
                "move the point by k periods."),
        Mistake("truncated toward zero", _repeat(cell_of=math.trunc),
                "int() and math.fmod round toward zero, so the cells on the negative side are a whole cell wide "
                "off: take the nearest k, math.floor(p / period + 0.5)."),
        Mistake("limit left out", _repeat(clamp=False),
                "a limited repeat stops at limit copies each side of the origin: clamp the cell number k to "
                "[-limit, limit] before moving the point."),
        Mistake("clamped to [0, limit]", _repeat(low=lambda limit: 0),
                "the copies run from -limit to +limit, on both sides of the origin: clamp k to [-limit, limit]."),
        Mistake("moved by k, not k period", _repeat(times_period=False),
                "move the point by k whole periods, k * period, not by the cell number k itself."),
    ),
    idea="each copy sits at a multiple k * period; a point belongs to the copy nearest to it, so find that k "
         "per axis and move the point by k periods, so that the child is evaluated in its own cell.",
    show=lambda a: f"p = {fmt(a[0])}, period = {fmt(a[1])}, limit = {fmt(a[2]) if a[2] is not None else 'None'}",
)

# --- twist_bound ------------------------------------------------------------------------


def twist_bound(k, rho):
    return shear_stretch(k * rho)


def _rates(seed: int):
    rng = random.Random(seed)
    return [(rng.uniform(-4.0, 4.0), rng.uniform(0.0, 2.0)) for _ in range(300)]


TWIST = Exercise(
    invariances=(negated(0, "the rate k", "A twist the other way stretches the space as much: use |k| rho."),),
    name="twist_bound", signature="twist_bound(k, rho)",
    topic="the twist's bound: its largest stretch L at radius rho, k radians per unit",
    reference=twist_bound,
    cases=(
        Case("on the axis (rho = 0): no stretch, 1", (1.5, 0.0)),
        Case("k rho = 1: the golden ratio", (2.0, 0.5)),
        Case("far from the axis: about k rho", (3.0, 4.0)),
        Case("a twist the other way stretches as much", (-2.0, 0.5)),
    ),
    points=lambda: _rates(65), points_name="random rates and radii", tolerance=1e-12,
    mistakes=(
        Mistake("sqrt(1 + a²)", lambda k, rho: math.hypot(1.0, k * rho),
                "sqrt(1 + (k rho)²) is how far one step along the axis carries the turned point, but the shear "
                "stretches some other direction more: its largest stretch is (a + sqrt(a² + 4)) / 2 with "
                "a = |k| rho. Divided by too small a bound, the march can overshoot."),
        Mistake("1 + a", lambda k, rho: 1.0 + abs(k) * rho,
                "1 + |k| rho is never less than the stretch, so the march stays safe, but it is larger than needed "
                "and the march takes more steps: the shear's largest stretch is exactly (a + sqrt(a² + 4)) / 2."),
        Mistake("no abs", lambda k, rho: 0.5 * (k * rho + math.sqrt(k * k * rho * rho + 4.0)),
                "a negative rate twists the other way and stretches as much: use a = |k| rho (your bound falls "
                "below 1 for negative k, and the march overshoots)."),
        Mistake("not halved", lambda k, rho: abs(k) * rho + math.sqrt(k * k * rho * rho + 4.0),
                "on the axis the twist does not stretch, so L(0) = 1: halve it, (a + sqrt(a² + 4)) / 2."),
        Mistake("1 / L", lambda k, rho: 1.0 / twist_bound(k, rho),
                "you return 1 / L, the factor the distance is multiplied by; return L itself, the stretch "
                "(at least 1): the twist divides by it."),
    ),
    idea="near radius rho the twist is a shear: one unit along the axis moves the point k rho sideways. L is "
         "the largest factor by which that shear lengthens any small step, the larger singular value of "
         "[[1, a], [0, 1]].",
    show=lambda a: f"k = {fmt(a[0])}, rho = {fmt(a[1])}",
)

# --- ambient_occlusion ------------------------------------------------------------------

_world = compile_distance(Union(children=(Plane(normal=(0.0, 1.0, 0.0), offset=0.0),
                                          Box(center=(0.0, 0.5, 0.0), half_size=(0.5, 0.5, 0.5)))))
WORLD = point_sdf(_world)
WORLD.__grader_name__ = "a floor with a box on it"
UP, SIDE = (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)


def ambient_occlusion(sdf, p, n, samples, step, strength):
    return light.ambient_occlusion(sdf, p, n, samples, step, strength)


def _ao(first=1, weight=0.5, halve=0.5, clamp=True, by_step=True, open_side=True, shortfall=1.0):
    def f(sdf, p, n, samples, step, strength):
        total, w = 0.0, weight
        for i in range(first, first + samples):
            h = i * step
            total += w * shortfall * (h - sdf(add(p, scale(n, h))))
            w *= halve
        ao = 1.0 - strength * total / (step if by_step else 1.0)
        if clamp:
            ao = min(max(ao, 0.0), 1.0)
        return ao if open_side else 1.0 - ao

    return f


def _surface_points(seed: int):
    rng = random.Random(seed)
    out = []
    while len(out) < 300:
        x, z = rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)
        if max(abs(x), abs(z)) > 0.5:  # on the floor, beside the box
            out.append((WORLD, (x, 0.0, z), UP, 5, 0.08, 1.0))
        y = rng.uniform(0.0, 1.0)  # on the box's +x side
        out.append((WORLD, (0.5, y, rng.uniform(-0.5, 0.5)), SIDE, 5, 0.08, 1.0))
    return out


AO = Exercise(
    name="ambient_occlusion", signature="ambient_occlusion(sdf, p, n, samples, step, strength)",
    topic="ambient occlusion: samples along the normal, each shortfall half as much as the one before",
    reference=ambient_occlusion,
    cases=(
        Case("on the open floor, far from the box: 1", (WORLD, (1.5, 0.0, 0.0), UP, 5, 0.08, 1.0)),
        Case("on the floor at the foot of the box: darker", (WORLD, (0.56, 0.0, 0.1), UP, 5, 0.08, 1.0)),
        Case("on the box's side, near the floor", (WORLD, (0.5, 0.05, 0.0), SIDE, 5, 0.08, 1.0)),
        Case("twice the strength: twice as dark (until 0)", (WORLD, (0.6, 0.0, 0.0), UP, 5, 0.08, 2.0)),
        Case("one sample only", (WORLD, (0.56, 0.0, 0.0), UP, 1, 0.1, 1.0)),
        Case("three samples, each counting half the one before", (WORLD, (0.7, 0.0, 0.0), UP, 3, 0.1, 1.0)),
        Case("deep in the corner: the sum passes 1, and AO stops at 0", (WORLD, (0.5, 0.0, 0.0), UP, 6, 0.3, 3.0)),
    ),
    points=lambda: _surface_points(66), points_name="random points on the floor and the box",
    mistakes=(
        Mistake("weights not halved", _ao(halve=1.0),
                "each sample counts half as much as the one before (weights 1/2, 1/4, 1/8, ...): a sample far out "
                "sees surfaces that hardly hide the point's sky."),
        Mistake("first weight 1", _ao(weight=1.0),
                "the first sample's weight is 1/2, then 1/4, ...: starting at 1 makes the occlusion twice as "
                "strong."),
        Mistake("samples from i = 0", _ao(first=0),
                "the samples start one step out, h = step, and the last is at samples * step: a sample at h = 0 "
                "is on the surface itself and tells nothing."),
        Mistake("not clamped", _ao(clamp=False),
                "clamp AO to [0, 1]: near a crease the sum can pass 1 / strength, and the ambient light must not "
                "go negative."),
        Mistake("not divided by step", _ao(by_step=False),
                "divide the sum by step: the shortfalls are lengths and AO is a fraction; without it a scene "
                "made smaller looks more open."),
        Mistake("1 - AO", _ao(open_side=False),
                "you return how much of the sky is hidden; AO is how open the point is, 1 in the open, and it "
                "multiplies the ambient light."),
        Mistake("shortfall turned round", _ao(shortfall=-1.0),
                "the shortfall is h - f(p + h n): how much nearer a surface is than h, its distance in the open. "
                "A nearby surface makes it positive, and AO less than 1."),
    ),
    idea="walk out along the normal in equal steps; in the open the distance at height h is h itself. Each "
         "shortfall, h - f, says a surface is near; add them up, the nearer samples counting more, and take that "
         "away from 1.",
    show=lambda a: f"p = {fmt(a[1])}, n = {fmt(a[2])}, samples = {a[3]}, step = {fmt(a[4])}, "
                   f"strength = {fmt(a[5])}",
)

# --- sub_pixels -------------------------------------------------------------------------


def _offsets(value, n: int) -> tuple:
    """The learner's offsets as the grader compares them: how many, then the pairs in sorted
    order (the order does not matter to an average), padded or cut to n x n."""
    if not isinstance(value, list | tuple):
        raise WrongReturn(f"sub_pixels returned {describe(value)}; expected a list of (du, dv) pairs")
    pairs = []
    for k, item in enumerate(value):
        if not isinstance(item, list | tuple) or len(item) != 2:
            raise WrongReturn(f"sub_pixels' item {k + 1} is {describe(item)}; expected a pair (du, dv)")
        pairs.append((number(item[0], f"sub_pixels' item {k + 1}"), number(item[1], f"sub_pixels' item {k + 1}")))
    pairs = sorted(pairs)[: n * n]
    return (float(len(value)), *pairs, *[(math.inf, math.inf)] * (n * n - len(pairs)))


def _observe_offsets(function, args):
    value = function(*args)
    return value, _offsets(value, args[0])


def _say_offsets(returned, compared) -> str:
    count = int(compared[0])
    pairs = [p for p in compared[1:] if not math.isinf(p[0])]
    shown = ", ".join(fmt(p) for p in pairs[:4]) + (", ..." if len(pairs) > 4 else "")
    return f"{count} offset{'s' if count != 1 else ''} [{shown}]"


def _grid(steps, diagonal=False):
    def f(n):
        s = steps(n)
        return [(u, u) for u in s] if diagonal else [(du, dv) for dv in s for du in s]

    return f


def sub_pixels(n):
    return project_sub_pixels(n)


SUB_PIXELS = Exercise(
    name="sub_pixels", signature="sub_pixels(n)",
    topic="anti-aliasing: an n x n grid of offsets from the pixel's centre, each at the centre of its cell",
    reference=sub_pixels,
    cases=(
        Case("n = 1: one ray, through the pixel's centre", (1,)),
        Case("n = 2: the centres of the pixel's four quarters", (2,)),
        Case("n = 3: the middle sample is the pixel's centre", (3,)),
        Case("n = 4", (4,)),
    ),
    points=lambda: ((n,) for n in range(5, 9)), points_name="larger grids", tolerance=1e-12,
    observe=_observe_offsets, say=_say_offsets,
    mistakes=(
        Mistake("cell corners", _grid(lambda n: [a / n - 0.5 for a in range(n)]),
                "your samples sit at their cells' top-left corners, so the grid leans half a cell toward the "
                "pixel's corner: put each at its cell's centre, (a + 0.5) / n - 0.5."),
        Mistake("not centred on the pixel", _grid(lambda n: [(a + 0.5) / n for a in range(n)]),
                "the offsets are from the pixel's centre, so they run from -1/2 to +1/2: subtract 0.5 from "
                "(a + 0.5) / n."),
        Mistake("two pixels wide", _grid(lambda n: [2.0 * (a + 0.5) / n - 1.0 for a in range(n)]),
                "the grid covers one pixel, from -1/2 to +1/2 of it, not -1 to 1: a wider grid blurs the image "
                "with its neighbours."),
        Mistake("one row, not a grid", _grid(lambda n: [(a + 0.5) / n - 0.5 for a in range(n)], diagonal=True),
                "an n x n grid has n² samples, every du with every dv: yours lie on one diagonal."),
        Mistake("n + 1 a row", _grid(lambda n: [a / n - 0.5 for a in range(n + 1)]),
                "n + 1 samples a row put some on the pixel's border, shared with the next pixel: n a row, each at "
                "the centre of its cell."),
    ),
    idea="cut the pixel (1 wide, centred on 0) into n x n equal cells and shoot one ray through the middle of "
         "each; the offsets run from -1/2 + 1/(2n) to 1/2 - 1/(2n).",
    show=lambda a: f"n = {a[0]}",
)

EXERCISES = [CAPSULE, ROUND, ONION, REPEAT, TWIST, AO, SUB_PIXELS]
