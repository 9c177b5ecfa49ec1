"""Ground truth: rays intersected with the scene's solids exactly, in float64.

This module shares no distance function with the marcher.  Each primitive is
intersected with the ray in closed form (or by isolating the roots of its
polynomial), giving the *intervals* of t where the ray is inside the solid; CSG
combines those intervals (union, intersection, difference); transforms move the
ray into the node's own frame.  The first interval boundary in front of the eye
is the exact hit: its t, outward normal and top-level object.

* sphere:  |o + t d - c|^2 = r^2, a quadratic, solved in the stable form
           q = -(b + sign(b) sqrt(b^2 - a c)),  t = q / a  and  c / q;
* box:     the slab method;
* plane:   one root of a linear function;
* torus:   (|p|^2 + R^2 - r^2)^2 - 4 R^2 |p_perp|^2 = 0, a quartic in t, whose real
           roots are isolated between the roots of its derivative (recursively,
           down to a line) and then bisected to full precision.

Each node type's ``spans`` face calls these (and the CSG nodes combine their children's
spans with ``union``, ``intersection`` and ``complement``).  Smooth CSG has no closed
form: scenes with ``smooth > 0`` raise :class:`NoGroundTruth`, and so does any node type
without a spans face.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..camera import View
from ..nodes import Node, NoGroundTruth  # noqa: F401 - raised by the nodes, caught by stress and study
from ..scene import Scene
from ..transform import local_ray, world_normal
from ..vec import Vec3, dot

if TYPE_CHECKING:  # pragma: no cover
    from ..sdf import Box, Plane, Sphere, Torus

INF = math.inf


@dataclass(frozen=True)
class Span:
    """The ray is inside the solid for t_in < t < t_out; normals are outward (None at +-inf)."""

    t_in: float
    n_in: Vec3 | None
    t_out: float
    n_out: Vec3 | None
    obj: int


Spans = list[Span]


# --- polynomials: real roots by isolation ------------------------------------------

def poly(c: Sequence[float], t: float) -> float:
    value = 0.0
    for k in c:
        value = value * t + k
    return value


def derivative(c: Sequence[float]) -> list[float]:
    n = len(c) - 1
    return [k * (n - i) for i, k in enumerate(c[:-1])]


def real_roots(c: Sequence[float], lo: float, hi: float) -> list[float]:
    """The real roots of the polynomial c (highest power first) in [lo, hi] where it
    changes sign.  Between two roots of the derivative the polynomial is monotone,
    so each such piece holds at most one root, found by bisection."""
    while len(c) > 1 and c[0] == 0.0:
        c = c[1:]
    if len(c) < 2:
        return []
    if len(c) == 2:
        t = -c[1] / c[0]
        return [t] if lo <= t <= hi else []
    knots = [lo, *real_roots(derivative(c), lo, hi), hi]
    roots = []
    for a, b in itertools.pairwise(knots):
        fa, fb = poly(c, a), poly(c, b)
        if fa == 0.0:
            roots.append(a)
        elif fa * fb < 0.0:
            for _ in range(200):
                m = 0.5 * (a + b)
                if m in (a, b):
                    break
                fm = poly(c, m)
                if (fm < 0.0) == (fa < 0.0):
                    a, fa = m, fm
                else:
                    b = m
            roots.append(0.5 * (a + b))
    if poly(c, hi) == 0.0:
        roots.append(hi)
    return sorted(set(roots))


# --- primitives, in their own frame ------------------------------------------------

def sphere_spans(node: Sphere, o: Vec3, d: Vec3, obj: int) -> Spans:
    c, r = node.center, node.radius
    oc = (o[0] - c[0], o[1] - c[1], o[2] - c[2])
    a, b, cc = dot(d, d), dot(d, oc), dot(oc, oc) - r * r
    disc = b * b - a * cc
    if disc <= 0.0:
        return []
    q = -(b + math.copysign(math.sqrt(disc), b))
    t0, t1 = sorted((q / a, cc / q)) if q != 0.0 else (0.0, 0.0)

    def normal(t: float) -> Vec3:
        return tuple((o[k] + t * d[k] - c[k]) / r for k in range(3))

    return [Span(t0, normal(t0), t1, normal(t1), obj)]


def box_spans(node: Box, o: Vec3, d: Vec3, obj: int) -> Spans:
    t_in, t_out = -INF, INF
    n_in = n_out = None
    for k in range(3):
        lo, hi = node.center[k] - node.half_size[k], node.center[k] + node.half_size[k]
        if d[k] == 0.0:
            if not lo < o[k] < hi:
                return []
            continue
        a, b = (lo - o[k]) / d[k], (hi - o[k]) / d[k]
        axis = [0.0, 0.0, 0.0]
        axis[k] = -1.0 if d[k] > 0 else 1.0  # the face the ray enters through
        entering = tuple(axis)
        leaving = tuple(-v for v in axis)
        if min(a, b) > t_in:
            t_in, n_in = min(a, b), entering
        if max(a, b) < t_out:
            t_out, n_out = max(a, b), leaving
    return [Span(t_in, n_in, t_out, n_out, obj)] if t_in < t_out else []


def plane_spans(node: Plane, o: Vec3, d: Vec3, obj: int) -> Spans:
    n = node.normal
    g0, slope = dot(o, n) + node.offset, dot(d, n)  # g(t) = g0 + t slope; inside where g < 0
    if slope == 0.0:
        return [Span(-INF, None, INF, None, obj)] if g0 < 0.0 else []
    t = -g0 / slope
    if slope > 0.0:
        return [Span(-INF, None, t, n, obj)]
    return [Span(t, n, INF, None, obj)]


SWIZZLE = {"x": (1, 2, 0), "y": (2, 0, 1), "z": (0, 1, 2)}


def torus_spans(node: Torus, o: Vec3, d: Vec3, obj: int) -> Spans:
    u, v, w = SWIZZLE[node.axis]
    c = node.center
    big, small = node.major_radius, node.minor_radius
    # the ray in coordinates (across, across, along the axis), centred on the torus
    po = [o[u] - c[u], o[v] - c[v], o[w] - c[w]]
    pd = [d[u], d[v], d[w]]
    # the bounding sphere holds every root; shift t to its middle for conditioning
    a = pd[0] ** 2 + pd[1] ** 2 + pd[2] ** 2
    mid = -(po[0] * pd[0] + po[1] * pd[1] + po[2] * pd[2]) / a
    p0 = [po[k] + mid * pd[k] for k in range(3)]
    reach = big + small
    gap = (reach * reach - (p0[0] ** 2 + p0[1] ** 2 + p0[2] ** 2)) / a
    if gap <= 0.0:
        return []
    half = math.sqrt(gap) * 1.000001
    # |p|^2 = a s^2 + b s + cc ;  |p_perp|^2 = a2 s^2 + b2 s + c2 ;  p = p0 + s pd
    b = 2.0 * (p0[0] * pd[0] + p0[1] * pd[1] + p0[2] * pd[2])
    cc = p0[0] ** 2 + p0[1] ** 2 + p0[2] ** 2
    a2 = pd[0] ** 2 + pd[1] ** 2
    b2 = 2.0 * (p0[0] * pd[0] + p0[1] * pd[1])
    c2 = p0[0] ** 2 + p0[1] ** 2
    k = cc + big * big - small * small
    four_r2 = 4.0 * big * big
    quartic = [a * a, 2.0 * a * b, b * b + 2.0 * a * k - four_r2 * a2, 2.0 * b * k - four_r2 * b2,
               k * k - four_r2 * c2]
    roots = real_roots(quartic, -half, half)
    spans = []

    def normal(s: float) -> Vec3:
        p = [p0[j] + s * pd[j] for j in range(3)]
        g = p[0] ** 2 + p[1] ** 2 + p[2] ** 2 + big * big - small * small
        grad = (4.0 * p[0] * (g - 2.0 * big * big), 4.0 * p[1] * (g - 2.0 * big * big), 4.0 * p[2] * g)
        world = [0.0, 0.0, 0.0]
        world[u], world[v], world[w] = grad
        length = math.sqrt(sum(x * x for x in world))
        return tuple(x / length for x in world)

    for s0, s1 in itertools.pairwise(roots):
        if poly(quartic, 0.5 * (s0 + s1)) < 0.0:
            spans.append(Span(mid + s0, normal(s0), mid + s1, normal(s1), obj))
    return spans


def union(a: Spans, b: Spans) -> Spans:
    merged: Spans = []
    for s in sorted(a + b, key=lambda s: s.t_in):
        if merged and s.t_in <= merged[-1].t_out:
            last = merged[-1]
            if s.t_out > last.t_out:  # the object of a span is the one it is entered through
                merged[-1] = Span(last.t_in, last.n_in, s.t_out, s.n_out, last.obj)
        else:
            merged.append(s)
    return merged


def intersection(a: Spans, b: Spans) -> Spans:
    out: Spans = []
    for x in a:
        for y in b:
            t_in, n_in, obj = (x.t_in, x.n_in, x.obj) if x.t_in >= y.t_in else (y.t_in, y.n_in, y.obj)
            t_out, n_out = (x.t_out, x.n_out) if x.t_out <= y.t_out else (y.t_out, y.n_out)
            if t_in < t_out:
                out.append(Span(t_in, n_in, t_out, n_out, obj))
    return sorted(out, key=lambda s: s.t_in)


def complement(a: Spans, obj: int) -> Spans:
    """Where the ray is outside: the gaps, with the normals turned around."""
    out: Spans = []
    t, n = -INF, None
    for s in sorted(a, key=lambda s: s.t_in):
        if s.t_in > t:
            out.append(Span(t, n, s.t_in, _flip(s.n_in), s.obj if n is None else obj))
        t, n = s.t_out, _flip(s.n_out)
    if t < INF:
        out.append(Span(t, n, INF, None, obj))
    return out


def _flip(n: Vec3 | None) -> Vec3 | None:
    return None if n is None else (-n[0], -n[1], -n[2])


def spans_of(node: Node, o: Vec3, d: Vec3, obj: int) -> Spans:
    """The intervals of t where the ray o + t d is inside the node: the node's own spans
    face, in its frame (transform.local_ray), its normals turned back into the world."""
    if node.has_transform:
        o, d_local = local_ray(node, o, d)
    else:
        d_local = d
    children = [spans_of(child, o, d_local, obj) for child in node.children]
    spans = node.spans(o, d_local, children, obj)
    if not node.has_transform:
        return spans
    return [Span(s.t_in, world_normal(node, s.n_in), s.t_out, world_normal(node, s.n_out), s.obj) for s in spans]


@dataclass(frozen=True)
class TrueHit:
    t: float
    normal: Vec3 | None
    obj: int


def first_hit(scene: Scene, o: Vec3, d: Vec3) -> TrueHit | None:
    """The exact first surface along the ray within max_distance (t = 0 when the eye
    is inside a solid), or None."""
    spans: Spans = []
    for k, obj in enumerate(scene.objects):
        spans = union(spans, spans_of(obj, o, d, k))
    for s in spans:
        if s.t_out <= 0.0:
            continue
        if s.t_in <= 0.0:
            return TrueHit(0.0, None, s.obj)
        if s.t_in >= scene.render.max_distance:
            return None
        return TrueHit(s.t_in, s.n_in, s.obj)
    return None


def check_exact(scene: Scene) -> None:
    """Raise NoGroundTruth if a node of the scene has no exact intersection (asked of the
    nodes themselves, on a ray that misses nothing in particular)."""
    for obj in scene.objects:
        spans_of(obj, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0)


def ground_truth(scene: Scene, view: View) -> list[TrueHit | None]:
    """The exact first hit of every pixel's primary ray, rows from the top."""
    check_exact(scene)
    return [first_hit(scene, *view.ray(i, j)) for j in range(view.height) for i in range(view.width)]
