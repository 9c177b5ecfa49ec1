"""Lesson 2's exercises: the SDFs of the sphere, the box, the plane and the torus, and a
transform (the point taken into the object's frame, the distance scaled back).

The references are the nodes of sdf.py, compiled for each case, and transform.py's
world_distance.
"""

from __future__ import annotations

import math

from ...compile import compile_distance
from ...sdf import Box, Plane, Sphere, Torus
from ...transform import rotation_matrix, world_distance
from ...vec import dot, length, normalize, sub
from ..grading import Case, Exercise, Mistake, fmt, point_sdf
from .invariances import mirrored_about, moved_together, slid_along, turned_about_z
from .points import points


def _p(a) -> str:
    return f"p = {fmt(a[0])}"


# --- sdf_sphere -------------------------------------------------------------------------


def sdf_sphere(p, center, radius):
    return compile_distance(Sphere(center=tuple(center), radius=radius))(*p)


C = (0.2, -0.1, 0.3)
SPHERE_MISTAKES = (
    Mistake("no square root", lambda p, c, r: dot(sub(p, c), sub(p, c)) - r,
            "you subtract r from the squared distance: take math.sqrt of the sum of squares first, so that "
            "|p - c| is a length."),
    Mistake("implicit sphere", lambda p, c, r: dot(sub(p, c), sub(p, c)) - r * r,
            "|p - c|² - r² is the sphere's implicit equation: zero on the surface, but not a distance (it grows "
            "like the square far away); use |p - c| - r."),
    Mistake("sign turned round", lambda p, c, r: r - length(sub(p, c)),
            "the sign is turned round: an SDF is positive outside the object and negative inside, "
            "so |p - c| - r, not r - |p - c|."),
    Mistake("centre ignored", lambda p, c, r: length(p) - r,
            "the distance is measured from the origin, not from the centre c: use p - c."),
    Mistake("p + c", lambda p, c, r: length(tuple(p[k] + c[k] for k in range(3))) - r,
            "p + c moves the sphere to -c: the vector from the centre to the point is p - c."),
    Mistake("radius not subtracted", lambda p, c, r: length(sub(p, c)),
            "this is the distance to the centre: subtract the radius to get the distance to the surface."),
)

SDF_SPHERE = Exercise(
    invariances=(moved_together("sphere", 1),),
    name="sdf_sphere", signature="sdf_sphere(p, center, radius)", topic="the sphere: |p - c| - r",
    reference=sdf_sphere,
    cases=(
        Case("the centre of the sphere is -r", (C, C, 0.9)),
        Case("a point on the surface is 0", ((1.1, -0.1, 0.3), C, 0.9)),
        Case("a point outside", ((2.0, 1.0, -1.0), C, 0.9)),
        Case("a point inside", ((0.5, 0.1, 0.2), C, 0.9)),
        Case("a small sphere far from the origin", ((6.0, 5.5, 5.0), (5.0, 5.0, 5.0), 0.25)),
    ),
    points=lambda: ((p, C, 0.9) for p in points(400)), points_name="random points", mistakes=SPHERE_MISTAKES,
    idea="an SDF is the distance to the nearest point of the surface: how far p is from the centre, compared with "
         "the radius; negative inside.",
    show=_p,
)

# --- sdf_box ----------------------------------------------------------------------------


def sdf_box(p, center, half_size):
    return compile_distance(Box(center=tuple(center), half_size=tuple(half_size)))(*p)


def _q(p, c, b, absolute=True, halve=False):
    return [(abs(p[k] - c[k]) if absolute else p[k] - c[k]) - (b[k] / 2 if halve else b[k]) for k in range(3)]


def _box(outside, inside, **q):
    return lambda p, c, b: outside(_q(p, c, b, **q)) + inside(_q(p, c, b, **q))


def _clamped_length(q):
    return math.sqrt(sum(max(v, 0.0) ** 2 for v in q))


def _inside(q):
    return min(max(q), 0.0)


BOX_MISTAKES = (
    Mistake("no inside term", _box(_clamped_length, lambda q: 0.0),
            "inside the box your distance is 0: add min(max(q.x, q.y, q.z), 0), the (negative) distance to the "
            "nearest face; the seed's slide leaves this term out, so its box is only right outside."),
    Mistake("q not clamped, no inside term", _box(lambda q: math.sqrt(sum(v * v for v in q)), lambda q: 0.0),
            "two things: outside, clamp q to 0 per axis, max(q, 0), before taking its length (an axis along "
            "which p is within the box adds nothing); inside, add min(max(q.x, q.y, q.z), 0)."),
    Mistake("q not clamped, inside term", _box(lambda q: math.sqrt(sum(v * v for v in q)), _inside),
            "outside the box, an axis along which p is within the box must add nothing: clamp q to 0 per axis, "
            "max(q, 0), before taking its length."),
    Mistake("no abs", _box(_clamped_length, _inside, absolute=False),
            "the box is right on the positive side only: q = |p - c| - b uses the absolute value, so that the "
            "box is symmetric about its centre."),
    Mistake("sum, not length", _box(lambda q: sum(max(v, 0.0) for v in q), _inside),
            "beyond an edge or a corner the outside distance is the length of max(q, 0), "
            "sqrt(x² + y² + z²), not the sum of its components."),
    Mistake("half of half_size", _box(_clamped_length, _inside, halve=True),
            "half_size is already half the box's size: compare |p - c| with b itself, not b / 2."),
    Mistake("centre ignored", lambda p, c, b: sdf_box(p, (0.0, 0.0, 0.0), b),
            "the box is placed at the origin: measure from its centre, |p - c|."),
)

BC, BB = (0.1, 0.2, -0.1), (0.7, 0.4, 0.5)

SDF_BOX = Exercise(
    invariances=(moved_together("box", 1), mirrored_about(1, 0, "box")),
    name="sdf_box", signature="sdf_box(p, center, half_size)", topic="the box (exact, also inside)",
    reference=sdf_box,
    cases=(
        Case("a point inside the box", ((0.3, 0.1, 0.0), BC, BB)),
        Case("the centre of the box", (BC, BC, BB)),
        Case("a point beside a face", ((1.3, 0.3, 0.0), BC, BB)),
        Case("a point beyond an edge", ((1.3, 1.0, 0.0), BC, BB)),
        Case("a point beyond a corner", ((1.3, 1.0, 1.0), BC, BB)),
        Case("a point on the negative side", ((-1.2, 0.2, -0.1), BC, BB)),
        Case("a box away from the origin", ((4.5, 3.0, 3.0), (4.0, 4.0, 4.0), (0.5, 0.5, 0.5))),
    ),
    points=lambda: ((p, BC, BB) for p in points(400)), points_name="random points", mistakes=BOX_MISTAKES,
    idea="work per axis with how far p sticks out of the box (negative when within it); outside, the distance "
         "combines only the axes that stick out; inside, it is the nearest face, a negative number.",
    show=_p,
)

# --- sdf_plane --------------------------------------------------------------------------


def sdf_plane(p, normal, offset):
    return compile_distance(Plane(normal=tuple(normal), offset=offset))(*p)


UP = (0.0, 1.0, 0.0)
TILTED = normalize((0.3, 1.0, -0.2))

PLANE_MISTAKES = (
    Mistake("minus the offset", lambda p, n, d: dot(p, n) - d,
            "with p . n - d the plane is on the wrong side of the origin: the offset is added, p . n + d "
            "(at the origin the distance is d)."),
    Mistake("sign turned round", lambda p, n, d: -(dot(p, n) + d),
            "the sign is turned round: the side the normal points to is outside, where the SDF is positive."),
    Mistake("always the floor", lambda p, n, d: p[1] + d,
            "you use the height p.y, which is right only for a floor: take the dot product with the normal n."),
)

SDF_PLANE = Exercise(
    invariances=(slid_along(1),),
    name="sdf_plane", signature="sdf_plane(p, normal, offset)", topic="the plane: p . n + d",
    reference=sdf_plane,
    cases=(
        Case("at the origin, the distance is the offset", ((0.0, 0.0, 0.0), UP, 0.5)),
        Case("a point on the plane is 0", ((0.7, -0.5, 2.0), UP, 0.5)),
        Case("a point above the plane", ((0.3, 1.5, -0.4), UP, 0.5)),
        Case("a point below the plane", ((0.3, -2.0, -0.4), UP, 0.5)),
        Case("a tilted plane", ((1.0, 0.5, 1.0), TILTED, -0.2)),
    ),
    points=lambda: ((p, TILTED, 0.3) for p in points(300, seed=7)), points_name="random points",
    mistakes=PLANE_MISTAKES,
    idea="the dot product with the unit normal measures how far p is along the normal; the offset shifts the "
         "plane so that the origin is at distance d.",
    show=_p,
)

# --- sdf_torus --------------------------------------------------------------------------


def sdf_torus(p, center, major_radius, minor_radius):
    return compile_distance(Torus(center=tuple(center), major_radius=major_radius, minor_radius=minor_radius,
                                  axis="z"))(*p)


def _torus(ring_of=lambda q: math.hypot(q[0], q[1]), outer=math.sqrt, axis=2, swap=False, implicit=False,
           centred=True):
    def torus(p, c, r1, r2):
        if swap:
            r1, r2 = r2, r1
        q = sub(p, c) if centred else p
        across = [q[k] for k in range(3) if k != axis]
        ring = ring_of(across) - r1
        if implicit:
            return ring * ring + q[axis] ** 2 - r2 * r2
        return outer(ring * ring + q[axis] ** 2) - r2

    return torus


TORUS_MISTAKES = (
    Mistake("the seed's implicit torus", _torus(implicit=True),
            "this is the seed's formula, (sqrt(x² + y²) - r1)² + z² - r2²: zero on the torus, but not a distance; "
            "take the square root of the first two terms, then subtract r2 (lesson 2's text shows why)."),
    Mistake("no outer square root", _torus(outer=lambda v: v),
            "the distance to the tube's core circle is sqrt(ring² + z²): the square root is missing before "
            "subtracting r2."),
    Mistake("radii swapped", _torus(swap=True),
            "the radii are swapped: r1 (major_radius) is from the centre to the middle of the tube, r2 "
            "(minor_radius) is the tube's own radius."),
    Mistake("the wrong axis", _torus(axis=1),
            "your torus lies around the y axis: this one's axis is z, so its ring is in the x-y plane, "
            "sqrt(x² + y²), with z along the axis."),
    Mistake("centre ignored", _torus(centred=False),
            "the torus is placed at the origin: measure from its centre, q = p - c."),
)

TC = (0.1, -0.2, 0.3)

SDF_TORUS = Exercise(
    invariances=(moved_together("torus", 1), turned_about_z(1, "torus")),
    name="sdf_torus", signature="sdf_torus(p, center, major_radius, minor_radius)",
    topic="the torus about the z axis (exact)",
    reference=sdf_torus,
    cases=(
        Case("the middle of the tube is -r2", ((0.9, -0.2, 0.3), TC, 0.8, 0.25)),
        Case("the centre of the hole is r1 - r2", (TC, TC, 0.8, 0.25)),
        Case("a point on the axis, above the hole", ((0.1, -0.2, 1.5), TC, 0.8, 0.25)),
        Case("a point far away", ((5.0, 4.0, -3.0), TC, 0.8, 0.25)),
        Case("a point beside the ring, in its plane", ((0.1, 1.2, 0.3), TC, 0.8, 0.25)),
    ),
    points=lambda: ((p, TC, 0.8, 0.25) for p in points(400, seed=8)), points_name="random points",
    mistakes=TORUS_MISTAKES,
    idea="first find how far p is from the torus's core circle (across the axis and along it), then subtract "
         "the tube's radius, exactly as for a sphere around that circle.",
    show=_p,
)

# --- transformed ------------------------------------------------------------------------

LOCAL_BOX = Box(center=(0.0, 0.0, 0.0), half_size=(0.5, 0.3, 0.2))
_local = point_sdf(compile_distance(LOCAL_BOX))
_local.__grader_name__ = "a box's sdf"
IDENTITY = rotation_matrix(0.0, 0.0, 0.0)
TURN_Z = rotation_matrix(0.0, 0.0, 90.0)
TURN = rotation_matrix(20.0, 35.0, -50.0)


def transformed(sdf, p, translate, rotation, scale):
    return world_distance(sdf, p, translate, rotation, scale)


def _move(turn="transpose", translate_first=True, divide=True, back=True, plus=False):
    def moved(sdf, p, t, r, s):
        def rotate(v):
            if turn == "transpose":  # R^T v: column k of R dotted with v
                return tuple(sum(r[row][k] * v[row] for row in range(3)) for k in range(3))
            return tuple(sum(r[k][col] * v[col] for col in range(3)) for k in range(3))

        q = tuple(p[k] + t[k] for k in range(3)) if plus else sub(p, t)
        local = rotate(q) if translate_first else sub(rotate(p), t)
        local = tuple(v / s if divide else v * s for v in local)
        d = sdf(local)
        return s * d if back else d

    return moved


TRANSFORM_MISTAKES = (
    Mistake("distance not scaled back", _move(back=False),
            "the distance is measured in the object's own units: multiply it by s to bring it back to the world's "
            "(a sphere scaled by 2 is twice as far from a point as its local distance says)."),
    Mistake("R, not its transpose", _move(turn="matrix"),
            "you turned the point by R; to undo the object's rotation, turn the point back with the transpose "
            "R^T (a rotation's inverse)."),
    Mistake("p + t", _move(plus=True),
            "move the point the other way: the object was moved by t, so the local point is p - t."),
    Mistake("translation taken off last", _move(translate_first=False),
            "undo the steps in the reverse order of placing the object: first take off the translation, then "
            "the rotation, then the scale."),
    Mistake("multiplied by s", _move(divide=False),
            "divide the point by s: a bigger object means smaller local coordinates for the same point."),
)

TRANSFORMED = Exercise(
    name="transformed", signature="transformed(sdf, p, translate, rotation, scale)",
    topic="an SDF moved, turned and scaled: s * sdf(R^T (p - t) / s)",
    reference=transformed,
    cases=(
        Case("no transform gives the sdf itself", (_local, (0.9, 0.4, 0.1), (0.0, 0.0, 0.0), IDENTITY, 1.0)),
        Case("a translation only", (_local, (0.9, 0.4, 0.1), (0.5, 0.0, -0.2), IDENTITY, 1.0)),
        Case("a scale of 2 only", (_local, (1.5, 0.4, 0.1), (0.0, 0.0, 0.0), IDENTITY, 2.0)),
        Case("a quarter turn about z", (_local, (0.1, 0.7, 0.0), (0.0, 0.0, 0.0), TURN_Z, 1.0)),
        Case("all three at once", (_local, (1.0, -0.3, 0.8), (0.3, -0.2, 0.4), TURN, 1.7)),
    ),
    points=lambda: ((_local, p, (0.3, -0.2, 0.4), TURN, 1.7) for p in points(300, seed=9)),
    points_name="random points", mistakes=TRANSFORM_MISTAKES, tolerance=1e-9,
    idea="never move the object: bring the point into the object's own frame by undoing each step of its "
         "placement, evaluate the object's SDF there, and turn that distance back into world units.",
    show=lambda a: f"p = {fmt(a[1])}, translate {fmt(a[2])}, scale {a[4]:g}",
)

EXERCISES = [SDF_SPHERE, SDF_BOX, SDF_PLANE, SDF_TORUS, TRANSFORMED]
