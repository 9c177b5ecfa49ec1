"""Lesson 3's exercises: the normal, Lambert's diffuse term with its clamp, Blinn-Phong's
highlight, the hard shadow (offset, then march) and the soft shadow (k penumbra).

The references are light.py's own functions.
"""

from __future__ import annotations

import math

from ... import light
from ...compile import compile_distance
from ...csg import Union
from ...sdf import Box, Plane, Sphere
from ...vec import add, dot, length, normalize, scale, sub
from ..grading import Case, Exercise, Mistake, fmt, point_sdf
from .invariances import swapped
from .points import points, units

# --- estimate_normal --------------------------------------------------------------------

_box = compile_distance(Box(center=(0.1, 0.2, -0.1), half_size=(0.7, 0.4, 0.5)))
BOX = point_sdf(_box)
BOX.__grader_name__ = "a box's sdf"
SPHERE = point_sdf(compile_distance(Sphere(center=(0.0, 0.0, 0.0), radius=1.0)))
SPHERE.__grader_name__ = "a sphere's sdf"
TRIPLE = point_sdf(lambda x, y, z: 3.0 * _box(x, y, z))
TRIPLE.__grader_name__ = "3 times a box's sdf"


def estimate_normal(sdf, p, h):
    return light.estimate_normal(sdf, p, h, (0.0, 0.0, 0.0))


def _gradient(sdf, p, h, centred=True, swap=False):
    def diff(k):
        e = tuple(h if i == k else 0.0 for i in range(3))
        back = sub(p, e) if centred else p
        return sdf(add(p, e)) - sdf(back)

    g = (diff(0), diff(1), diff(2))
    return (g[0], g[2], g[1]) if swap else g


def _unit(g):
    """g / |g|, and (0, 0, 0) where g is zero, as the exercise asks."""
    n = length(g)
    return scale(g, 1.0 / n) if n else (0.0, 0.0, 0.0)


def _normal(finish, **kind):
    return lambda sdf, p, h: finish(_gradient(sdf, p, h, **kind), h)


NORMAL_MISTAKES = (
    Mistake("not normalised", _normal(lambda g, h: g),
            "the difference vector is not divided by its length: a normal must be a unit vector."),
    Mistake("divided by 2h, not normalised", _normal(lambda g, h: scale(g, 1.0 / (2.0 * h))),
            "dividing by 2h gives the gradient, which is a unit vector only when the SDF is an exact distance; "
            "on 3 f it is three times too long: divide by the vector's length instead."),
    Mistake("divided by h, not normalised", _normal(lambda g, h: scale(g, 1.0 / h)),
            "dividing by h does not make a unit vector (here it is twice the gradient, and the gradient of 3 f is "
            "three times too long): divide the difference vector by its own length."),
    Mistake("forward differences", _normal(lambda g, h: _unit(g), centred=False),
            "you use a one-sided difference, f(p + h e) - f(p): centre it on p with f(p + h e) - f(p - h e), or "
            "the normal is off on curved surfaces and at edges."),
    Mistake("turned inwards", _normal(lambda g, h: scale(_unit(g), -1.0)),
            "the normal points into the surface: it is f(p + h e) - f(p - h e), toward increasing distance."),
    Mistake("y and z swapped", _normal(lambda g, h: _unit(g), swap=True),
            "two components are swapped: the x, y and z differences go into the x, y and z of the normal, "
            "in that order."),
)

H = 1e-4
NORMAL = Exercise(
    name="estimate_normal", signature="estimate_normal(sdf, p, h)", topic="the normal, by central differences",
    reference=estimate_normal,
    cases=(
        Case("on the top face of a box, the normal is (0, 1, 0)", (BOX, (0.3, 0.6, 0.0), H)),
        Case("on a sphere, the normal points away from its centre", (SPHERE, normalize((1.0, 2.0, 2.0)), H)),
        Case("a normal on an SDF that is not a distance (3 f)", (TRIPLE, (0.5, 0.9, 0.2), H)),
        Case("beside an edge of the box", (BOX, (0.9, 0.7, 0.1), H)),
        Case("a coarse step, h = 0.01", (SPHERE, normalize((-1.0, 0.5, 0.3)), 0.01)),
        Case("at the centre of a sphere the gradient is zero: (0, 0, 0), not a division by zero",
             (SPHERE, (0.0, 0.0, 0.0), H)),
    ),
    points=lambda: ((BOX, p, H) for p in points(600, 1.2, 3) if abs(_box(*p)) > 0.05),
    points_name="random points near the box", mistakes=NORMAL_MISTAKES, tolerance=1e-6,
    idea="the normal is the direction in which the distance grows fastest: compare the SDF a step h on either "
         "side of p along each axis, and make the vector of those differences a unit vector.",
    show=lambda a: f"p = {fmt(a[1])} on {fmt(a[0])}",
)

# --- lambert ----------------------------------------------------------------------------

UP = (0.0, 1.0, 0.0)
LAMBERT_MISTAKES = (
    Mistake("no clamp", lambda n, l: dot(n, l),
            "a light behind the surface (n . l < 0) must add nothing, not darken it: clamp with max(n . l, 0).",
            invisible="the renderer skips a light whose n . l is 0 or less, so the unclamped value never reaches "
                      "a pixel"),
    Mistake("abs", lambda n, l: abs(dot(n, l)),
            "abs(n . l) lights the surface from behind too: a light behind the surface adds nothing, "
            "max(n . l, 0)."),
    Mistake("l turned round", lambda n, l: max(-dot(n, l), 0.0),
            "l points from the surface toward the light, so a light straight above gives n . l = 1: "
            "do not negate it."),
)

LAMBERT = Exercise(
    invariances=(swapped(0, 1, "n and l", "n . l is the same either way round."),),
    name="lambert", signature="lambert(n, l)", topic="Lambert's diffuse term, max(n . l, 0)",
    reference=light.lambert,
    cases=(
        Case("the light straight above: 1", (UP, UP)),
        Case("the light at 60 degrees from the normal: 1/2", (UP, (math.sqrt(3) / 2, 0.5, 0.0))),
        Case("the light behind the surface: 0", (UP, normalize((0.3, -1.0, 0.2)))),
        Case("grazing light, perpendicular to the normal: 0", (UP, (1.0, 0.0, 0.0))),
    ),
    points=lambda: zip(units(300, 21), units(300, 22), strict=True), points_name="random directions",
    mistakes=LAMBERT_MISTAKES,
    idea="a surface receives light in proportion to the cosine of the angle between its normal and the "
         "direction to the light, and none at all from behind.",
    show=lambda a: f"n = {fmt(a[0])}, l = {fmt(a[1])}",
)

# --- blinn_phong ------------------------------------------------------------------------


def _highlight(half_of=lambda l, v: add(l, v), unit_half=True, clamp=True, power=True):
    def spec(n, l, v, shininess):
        h = half_of(l, v)
        if length(h) == 0.0:
            return 0.0
        c = dot(n, normalize(h) if unit_half else h)
        c = max(c, 0.0) if clamp else c
        return c ** shininess if power else c

    return spec


def _phong(n, l, v, shininess):
    k = 2.0 * dot(l, n)
    r = sub(scale(n, k), l)  # the light's mirror direction
    return max(dot(r, v), 0.0) ** shininess


BLINN_MISTAKES = (
    Mistake("half vector not normalised", _highlight(unit_half=False),
            "normalise the half vector l + v before the dot product: its length is up to 2, so the highlight "
            "comes out too bright."),
    Mistake("no clamp", _highlight(clamp=False),
            "clamp n . h at 0 before the power: where the half vector faces away from the normal there is no "
            "highlight (and an odd power of a negative number is negative).",
            invisible="n . h < 0 needs a surface facing away from the eye as well as lit, and no ray sees one"),
    Mistake("Phong's r . v", _phong,
            "that is Phong's highlight, with the light's mirror direction r . v; Blinn-Phong uses the half "
            "vector h = normalize(l + v) and n . h."),
    Mistake("no power", _highlight(power=False),
            "raise n . h to the power shininess: it is what makes the highlight small and sharp."),
    Mistake("l - v", _highlight(half_of=lambda l, v: sub(l, v)),
            "the half vector is l + v, halfway between the way to the light and the way to the eye (both point "
            "away from the surface)."),
)

BLINN_PHONG = Exercise(
    invariances=(swapped(1, 2, "l and v",
                 "The half vector h = normalize(l + v) is the same either way round, so the highlight is too."),),
    name="blinn_phong", signature="blinn_phong(n, l, v, shininess)",
    topic="Blinn-Phong's highlight, max(n . h, 0)^shininess",
    reference=light.blinn_phong,
    cases=(
        Case("the eye in the light's mirror direction: 1",
             (UP, normalize((1.0, 1.0, 0.0)), normalize((-1.0, 1.0, 0.0)), 32.0)),
        Case("the eye and the light both along the normal: 1", (UP, UP, UP, 8.0)),
        Case("a broad highlight (shininess 4)", (UP, normalize((1.0, 2.0, 0.0)), normalize((0.5, 1.0, 1.0)), 4.0)),
        Case("the half vector facing away from the normal: 0",
             (UP, normalize((1.0, -0.3, 0.0)), normalize((0.2, -1.0, 0.1)), 3.0)),
        Case("the eye exactly opposite the light (l + v = 0): 0", (UP, normalize((1.0, 1.0, 0.0)),
                                                                    normalize((-1.0, -1.0, 0.0)), 16.0)),
    ),
    points=lambda: ((UP, l, v, 16.0) for l, v in zip(units(300, 23), units(300, 24), strict=True)
                    if length(add(l, v)) > 1e-3),
    points_name="random directions", mistakes=BLINN_MISTAKES, tolerance=1e-9,
    idea="the highlight is brightest when the surface's normal lies exactly halfway between the way to the light "
         "and the way to the eye; it falls off as a power of the cosine; it is never negative.",
    show=lambda a: f"n = {fmt(a[0])}, l = {fmt(a[1])}, v = {fmt(a[2])}, shininess {a[3]:g}",
)

# --- hard_shadow, soft_shadow -----------------------------------------------------------

WORLD = point_sdf(compile_distance(Union(children=(Plane(normal=UP, offset=0.0),
                                                   Sphere(center=(0.0, 1.0, 0.0), radius=0.5)))))
WORLD.__grader_name__ = "a floor under a sphere"
DELTA = 4e-4


def hard_shadow(sdf, p, n, l, t_max, delta, max_steps):
    return light.hard_shadow(sdf, p, n, l, t_max, delta, max_steps)


def soft_shadow(sdf, p, n, l, t_max, delta, max_steps, k):
    return light.soft_shadow(sdf, p, n, l, t_max, delta, max_steps, k)


def _shadow_march(offset=True, far_test=True, out_of_steps=1.0, toward=1.0, hit=lambda d, delta: d < delta / 4,
                  soft=None):
    """A shadow march with one thing changed; soft(s, k, d, t) -> the new S, or None for a hard shadow."""

    def shadow(sdf, p, n, l, t_max, delta, max_steps, k=None):
        o = add(p, scale(n, delta)) if offset else p
        t = delta if offset else 0.0
        s = 1.0 if soft is None else soft(None, k, None, None)
        for _ in range(max_steps):
            if far_test and t >= t_max:
                return 1.0 if soft is None else s
            d = sdf(add(o, scale(l, toward * t)))
            if hit(d, delta):
                return 0.0
            if soft is not None:
                s = soft(s, k, d, t)
            t += d
        return out_of_steps if soft is None else s

    return shadow


def _penumbra(start=1.0, rule=lambda s, k, d, t: min(s, k * d / t)):
    return lambda s, k, d, t: start if s is None else rule(s, k, d, t)


HARD_MISTAKES = (
    Mistake("no offset", _shadow_march(offset=False),
            "every point is in shadow, because the shadow ray finds the surface it starts from (shadow acne): "
            "start at o = p + delta n, at t = delta, and march toward the light, along +l."),
    Mistake("no t_max", _shadow_march(far_test=False),
            "stop at t_max, where the light is: a surface beyond a point light does not shadow it."),
    Mistake("marched away from the light", _shadow_march(toward=-1.0),
            "your shadow ray goes away from the light: l points from p toward the light, so march along +l, "
            "o + t l (the offset is right)."),
    Mistake("out of steps is a shadow", _shadow_march(out_of_steps=0.0),
            "a shadow ray that runs out of steps found nothing in the way: it is lit (1)."),
    Mistake("hit when d < 0", _shadow_march(hit=lambda d, delta: d < 0.0),
            "a march only gets closer to a surface, never inside it: a sample is a surface when d < delta / 4, "
            "not when d < 0."),
)

FLOOR = (0.0, 0.0, 0.0)
SHADOW_CASES = (
    Case("open sky: lit", (WORLD, (2.0, 0.0, 0.0), UP, UP, 100.0, DELTA, 128)),
    Case("the sphere between p and the light: in shadow", (WORLD, FLOOR, UP, UP, 100.0, DELTA, 128)),
    Case("a point light between p and the sphere: lit", (WORLD, FLOOR, UP, UP, 0.3, DELTA, 128)),
    Case("the step budget runs out before the sphere: lit", (WORLD, FLOOR, UP, UP, 100.0, DELTA, 5)),
    Case("a point a hair below the floor: no shadow acne", (WORLD, (2.0, -1e-5, 0.0), UP, UP, 100.0, DELTA, 128)),
    Case("a light below the floor: the floor is in the way", (WORLD, (2.0, 0.0, 0.0), UP, (0.0, -1.0, 0.0), 100.0,
                                                                DELTA, 128)),
)


def _floor_points(n: int, seed: int):
    for (x, _, z), l in zip(points(n, 1.5, seed), units(n, seed + 1), strict=True):
        if l[1] > 0.2:
            yield (WORLD, (x, 0.0, z), UP, l, 100.0, DELTA, 128)


HARD_SHADOW = Exercise(
    name="hard_shadow", signature="hard_shadow(sdf, p, n, l, t_max, delta, max_steps)",
    topic="the hard shadow: offset, then march toward the light",
    reference=hard_shadow, cases=SHADOW_CASES,
    points=lambda: _floor_points(300, 31), points_name="random points on the floor", mistakes=HARD_MISTAKES,
    idea="from just off the surface, march toward the light as the primary ray does; if a surface comes within "
         "delta / 4 before the light, the point is in shadow; anything else means the light is seen.",
    show=lambda a: f"p = {fmt(a[1])}, l = {fmt(a[3])}, t_max = {a[4]:g}, max_steps = {a[6]}",
)

SOFT_MISTAKES = (
    Mistake("the last value, not the smallest",
            _shadow_march(soft=_penumbra(rule=lambda s, k, d, t: min(1.0, k * d / t))),
            "your soft shadow is 0 or 1, like a hard one: keep the smallest k d / t seen along the whole ray "
            "(S = min(S, k d / t) at each step), since the penumbra is darkest where the ray passed closest."),
    Mistake("no k", _shadow_march(soft=_penumbra(rule=lambda s, k, d, t: min(s, d / t))),
            "multiply by k, the penumbra's sharpness: d / t alone gives a shadow far too soft."),
    Mistake("not divided by t", _shadow_march(soft=_penumbra(rule=lambda s, k, d, t: min(s, k * d))),
            "divide by t: k d / t is an angle, so the penumbra widens with the distance from the occluder."),
    Mistake("S not started at 1", _shadow_march(soft=_penumbra(start=math.inf)),
            "start from S = 1, fully lit: in the open k d / t is larger than 1, and a shadow factor "
            "never goes above 1."),
    Mistake("no offset", _shadow_march(offset=False, soft=_penumbra()),
            "the shadow ray starts on the surface and finds it at once (shadow acne): start at o = p + delta n "
            "and at t = delta along l."),
    Mistake("no t_max", _shadow_march(far_test=False, soft=_penumbra()),
            "stop at t_max, where the light is: a surface beyond a point light does not shadow it."),
)

SOFT_SHADOW = Exercise(
    name="soft_shadow", signature="soft_shadow(sdf, p, n, l, t_max, delta, max_steps, k)",
    topic="the soft shadow: the k penumbra, min(k d / t)",
    reference=soft_shadow,
    cases=(
        Case("open sky: 1 (fully lit)", (WORLD, (3.0, 0.0, 0.0), UP, UP, 100.0, DELTA, 128, 16.0)),
        Case("behind the sphere: 0", (WORLD, FLOOR, UP, UP, 100.0, DELTA, 128, 16.0)),
        Case("in the penumbra, beside the sphere: between 0 and 1", (WORLD, (0.55, 0.0, 0.0), UP, UP, 100.0,
                                                                      DELTA, 128, 16.0)),
        Case("a sharper penumbra, k = 64", (WORLD, (0.6, 0.0, 0.1), UP, UP, 100.0, DELTA, 128, 64.0)),
        Case("a point light below the sphere: lit", (WORLD, (0.55, 0.0, 0.0), UP, UP, 0.3, DELTA, 128, 16.0)),
    ),
    points=lambda: ((*args, 16.0) for args in _floor_points(300, 41)), points_name="random points on the floor",
    mistakes=SOFT_MISTAKES,
    idea="march as for a hard shadow, but remember how narrowly the ray escaped: the distance to the nearest "
         "surface seen from the start of the ray, as an angle, scaled by k; a full hit is still 0.",
    show=lambda a: f"p = {fmt(a[1])}, l = {fmt(a[3])}, k = {a[7]:g}",
)

EXERCISES = [NORMAL, LAMBERT, BLINN_PHONG, HARD_SHADOW, SOFT_SHADOW]
