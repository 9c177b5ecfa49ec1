"""Spans: the intervals of t where a ray is inside a solid, exactly, in float64.

The span algebra that every node's ``spans`` face is written in, and that
checks/analytic.py's ground truth runs.  It shares no distance function with the marcher.
Each primitive is intersected with the ray in closed form (or by isolating the roots of its
polynomial); CSG combines intervals (``union``, ``intersection``, ``complement``);
``spans_of`` moves the ray into a node's own frame.

* sphere:  |o + t d - c|^2 = r^2, a quadratic, solved in the stable form
           q = -(b + sign(b) sqrt(b^2 - a c)),  t = q / a  and  c / q;
* box:     the slab method;
* plane:   one root of a linear function;
* torus:   (|p|^2 + R^2 - r^2)^2 - 4 R^2 |p_perp|^2 = 0, a quartic in t, whose real
           roots are isolated between the roots of its derivative (recursively,
           down to a line) and then bisected to full precision;
* the convex shapes of shapes.py: the meet of slabs and quadrics (a tube, a ball, a
           cone's side), each true on one interval of t; a capsule or a rounded box is
           a union of such pieces.

It sits below the node types (they call it), so it knows them by their keys alone.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

from . import axes
from .nodes import Node
from .transform import local_ray, world_normal
from .vec import Vec3, dot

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

def ball_span(o: Vec3, d: Vec3, c: Vec3, r: float) -> tuple[float, float] | None:
    """(t0, t1): where the ray o + t d is inside the ball |p - c| < r; None where it misses it."""
    oc = (o[0] - c[0], o[1] - c[1], o[2] - c[2])
    return quadratic_roots(dot(d, d), dot(d, oc), dot(oc, oc) - r * r)


def quadratic_roots(a: float, b: float, cc: float) -> tuple[float, float] | None:
    """The roots t0 <= t1 of a t^2 + 2 b t + cc, in the stable form; None without two."""
    disc = b * b - a * cc
    if disc <= 0.0:
        return None
    q = -(b + math.copysign(math.sqrt(disc), b))
    if q == 0.0:
        return (0.0, 0.0)
    t0, t1 = q / a, cc / q
    return (t0, t1) if t0 <= t1 else (t1, t0)


def box_span(o: Vec3, l: Vec3, lo: Vec3, hi: Vec3, grow: float) -> tuple[float, float] | None:
    """(enter, leave): where the ray o + t l enters and leaves the box [lo, hi] grown by
    ``grow`` on every side (slabs: the latest entry and the earliest exit over the three
    axes); None when it never meets the box at t >= 0.  It runs once per ray and boxed
    object (along.py)."""
    enter, leave = -1e30, 1e30
    for oa, la, low, high in ((o[0], l[0], lo[0], hi[0]), (o[1], l[1], lo[1], hi[1]), (o[2], l[2], lo[2], hi[2])):
        if la == 0.0:
            if oa < low - grow or oa > high + grow:
                return None
            continue
        t1, t2 = (low - grow - oa) / la, (high + grow - oa) / la
        if t1 > t2:
            t1, t2 = t2, t1
        if t1 > enter:
            enter = t1
        if t2 < leave:
            leave = t2
    return None if enter > leave or leave < 0.0 else (enter, leave)


def near_and_meet(near: tuple[float, float] | None, solid: tuple[float, float] | None):
    """Node.along_span from a ray's interval within grow of a solid and its interval inside
    it: (enter, meet, leave), meet None where the ray does not enter it at t >= 0; None where
    it never comes within grow ahead."""
    if near is None or near[1] < 0.0:
        return None
    return near[0], (solid[0] if solid is not None and solid[0] >= 0.0 else None), near[1]


def sphere_spans(node: Node, o: Vec3, d: Vec3, obj: int) -> Spans:
    c, r = node.center, node.radius
    roots = ball_span(o, d, c, r)
    if roots is None:
        return []
    t0, t1 = roots

    def normal(t: float) -> Vec3:
        return tuple((o[k] + t * d[k] - c[k]) / r for k in range(3))

    return [Span(t0, normal(t0), t1, normal(t1), obj)]


def box_spans(node: Node, o: Vec3, d: Vec3, obj: int) -> Spans:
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


def plane_spans(node: Node, o: Vec3, d: Vec3, obj: int) -> Spans:
    n = node.normal
    g0, slope = dot(o, n) + node.offset, dot(d, n)  # g(t) = g0 + t slope; inside where g < 0
    if slope == 0.0:
        return [Span(-INF, None, INF, None, obj)] if g0 < 0.0 else []
    t = -g0 / slope
    if slope > 0.0:
        return [Span(-INF, None, t, n, obj)]
    return [Span(t, n, INF, None, obj)]




def torus_spans(node: Node, o: Vec3, d: Vec3, obj: int) -> Spans:
    u, v, w = axes.ORDER[node.axis]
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


# --- convex pieces: the shapes of shapes.py ----------------------------------------------
# A convex solid is the meet of a few constraints, each true on one interval of t (a slab
# between two planes, the inside of a quadric): the ray is inside where all hold.

Piece = tuple[float, Vec3 | None, float, Vec3 | None]
"""(t_in, outward normal there, t_out, outward normal there): where one constraint holds."""
EVERYWHERE: Piece = (-INF, None, INF, None)


def meet(pieces: list[Piece | None], obj: int) -> Spans:
    """Where every constraint holds (None: one that holds nowhere)."""
    t_in, n_in, t_out, n_out = EVERYWHERE
    for piece in pieces:
        if piece is None:
            return []
        if piece[0] > t_in:
            t_in, n_in = piece[0], piece[1]
        if piece[2] < t_out:
            t_out, n_out = piece[2], piece[3]
    return [Span(t_in, n_in, t_out, n_out, obj)] if t_in < t_out else []


def slab(n: Vec3, lo: float, hi: float, o: Vec3, d: Vec3) -> Piece | None:
    """lo < n . p < hi, with n a unit normal."""
    s0, s1 = dot(n, o), dot(n, d)
    if s1 == 0.0:
        return EVERYWHERE if lo < s0 < hi else None
    a, b = (lo - s0) / s1, (hi - s0) / s1
    back = (-n[0], -n[1], -n[2])
    return (a, back, b, n) if s1 > 0.0 else (b, n, a, back)


def quadric(a: float, b: float, c: float, normal) -> Piece | None:
    """a t^2 + 2 b t + c < 0 on one interval (a > 0: a tube, a sphere) or, with a = 0, a half-line;
    ``normal(t)`` the outward normal at a root.  (Stable roots: q = -(b + sign(b) sqrt(b^2 - a c)).)"""
    if a == 0.0:
        if b == 0.0:
            return EVERYWHERE if c < 0.0 else None
        t = -c / (2.0 * b)
        return (-INF, None, t, normal(t)) if b > 0.0 else (t, normal(t), INF, None)
    disc = b * b - a * c
    if disc <= 0.0:
        return None
    q = -(b + math.copysign(math.sqrt(disc), b))
    t0, t1 = sorted((q / a, c / q)) if q != 0.0 else (0.0, 0.0)
    return (t0, normal(t0), t1, normal(t1))


def _unit(v: Vec3) -> Vec3:
    length = math.sqrt(dot(v, v))
    return (v[0] / length, v[1] / length, v[2] / length)


def _across(v: Vec3, u: Vec3) -> Vec3:
    """v without its component along the unit vector u."""
    k = dot(v, u)
    return (v[0] - k * u[0], v[1] - k * u[1], v[2] - k * u[2])


def tube(base: Vec3, u: Vec3, radius: float, o: Vec3, d: Vec3) -> Piece | None:
    """Within ``radius`` of the line through ``base`` along the unit vector u."""
    w = _across((o[0] - base[0], o[1] - base[1], o[2] - base[2]), u)
    e = _across(d, u)

    def normal(t: float) -> Vec3:
        return _unit((w[0] + t * e[0], w[1] + t * e[1], w[2] + t * e[2]))

    return quadric(dot(e, e), dot(w, e), dot(w, w) - radius * radius, normal)


def ball(c: Vec3, radius: float, o: Vec3, d: Vec3) -> Piece | None:
    w = (o[0] - c[0], o[1] - c[1], o[2] - c[2])

    def normal(t: float) -> Vec3:
        return _unit((w[0] + t * d[0], w[1] + t * d[1], w[2] + t * d[2]))

    return quadric(dot(d, d), dot(w, d), dot(w, w) - radius * radius, normal)


def capped_tube(a: Vec3, b: Vec3, radius: float, o: Vec3, d: Vec3, obj: int) -> Spans:
    """A cylinder of this radius from a to b (flat ends)."""
    axis = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    length = math.sqrt(dot(axis, axis))
    if length == 0.0:
        return []
    u = (axis[0] / length, axis[1] / length, axis[2] / length)
    return meet([slab(u, dot(u, a), dot(u, a) + length, o, d), tube(a, u, radius, o, d)], obj)


def aabb(lo: Vec3, hi: Vec3, o: Vec3, d: Vec3, obj: int) -> Spans:
    """The axis-aligned box between two corners (the slab method)."""
    axes = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    return meet([slab(axes[k], lo[k], hi[k], o, d) for k in range(3)], obj)


def union_all(parts: list[Spans]) -> Spans:
    out: Spans = []
    for part in parts:
        out = union(out, part)
    return out


def capsule_spans(node, o: Vec3, d: Vec3, obj: int) -> Spans:
    """The tube from a to b, and a ball at each end."""
    return union_all([capped_tube(node.a, node.b, node.radius, o, d, obj),
                      meet([ball(node.a, node.radius, o, d)], obj), meet([ball(node.b, node.radius, o, d)], obj)])


def cylinder_spans(node, o: Vec3, d: Vec3, obj: int) -> Spans:
    u, c, h = axes.unit(node.axis), node.center, node.half_height
    a = tuple(c[k] - h * u[k] for k in range(3))
    b = tuple(c[k] + h * u[k] for k in range(3))
    return capped_tube(a, b, node.radius, o, d, obj)


def cone_spans(node, o: Vec3, d: Vec3, obj: int) -> Spans:
    """Between the base and top planes, |p_across| < R(s) with R(s) = r1 + k s along the axis,
    k = (r2 - r1) / height: a quadric in t.  Its other nappe, where R < 0, lies outside the slab."""
    u, c = axes.unit(node.axis), node.center
    r1, k = node.radius, (node.top_radius - node.radius) / node.height
    w0 = (o[0] - c[0], o[1] - c[1], o[2] - c[2])
    s0, s1 = dot(w0, u), dot(d, u)
    w, e = _across(w0, u), _across(d, u)
    base = r1 + k * s0  # R along the ray: base + k s1 t

    def normal(t: float) -> Vec3:
        across = _unit((w[0] + t * e[0], w[1] + t * e[1], w[2] + t * e[2]))
        return _unit(tuple(across[j] - k * u[j] for j in range(3)))

    a2 = dot(e, e) - (k * s1) ** 2
    b2 = dot(w, e) - k * s1 * base
    c2 = dot(w, w) - base * base
    between = slab(u, dot(u, c), dot(u, c) + node.height, o, d)
    pieces = []
    if a2 < 0.0:  # the ray runs steeper than the side: inside two half-lines, one in each nappe
        disc = b2 * b2 - a2 * c2
        if disc > 0.0:
            t0, t1 = sorted(((-b2 - math.sqrt(disc)) / a2, (-b2 + math.sqrt(disc)) / a2))
            pieces = [(-INF, None, t0, normal(t0)), (t1, normal(t1), INF, None)]
        else:
            pieces = [EVERYWHERE]
    else:
        pieces = [quadric(a2, b2, c2, normal)]
    return sorted((s for piece in pieces for s in meet([between, piece], obj)), key=lambda s: s.t_in)


def rounded_box_spans(node, o: Vec3, d: Vec3, obj: int) -> Spans:
    """The inner box (half size b - r) swept by a ball of radius r: three boxes grown by r along
    one axis each, a tube along each of the 12 edges, a ball at each of the 8 corners."""
    c, r = node.center, node.radius
    inner = tuple(h - r for h in node.half_size)
    parts = []
    for k in range(3):
        grown = tuple(inner[j] + (r if j == k else 0.0) for j in range(3))
        parts.append(aabb(tuple(c[j] - grown[j] for j in range(3)), tuple(c[j] + grown[j] for j in range(3)),
                          o, d, obj))
    corners = [tuple(c[j] + sx * inner[j] for j, sx in enumerate(signs)) for signs in itertools.product((-1, 1),
                                                                                                        repeat=3)]
    for p, q in itertools.combinations(corners, 2):
        if sum(p[j] != q[j] for j in range(3)) == 1:  # an edge
            parts.append(capped_tube(p, q, r, o, d, obj))
    parts += [meet([ball(p, r, o, d)], obj) for p in corners]
    return union_all(parts)


def ellipsoid_spans(node, o: Vec3, d: Vec3, obj: int) -> Spans:
    """|(p - c) / radii| < 1: the unit ball, in coordinates squashed by the radii."""
    c, radii = node.center, node.radii
    w = tuple((o[k] - c[k]) / radii[k] for k in range(3))
    e = tuple(d[k] / radii[k] for k in range(3))

    def normal(t: float) -> Vec3:
        return _unit(tuple((w[k] + t * e[k]) / radii[k] for k in range(3)))

    return meet([quadric(dot(e, e), dot(w, e), dot(w, w) - 1.0, normal)], obj)


def octahedron_spans(node, o: Vec3, d: Vec3, obj: int) -> Spans:
    """|x| + |y| + |z| < s: four slabs, -s < (+-x +-y + z) < s."""
    third = 1.0 / math.sqrt(3.0)
    w = tuple(o[k] - node.center[k] for k in range(3))
    half = node.size * third
    normals = [(sx * third, sy * third, third) for sx in (-1, 1) for sy in (-1, 1)]
    return meet([slab(n, -half, half, w, d) for n in normals], obj)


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
