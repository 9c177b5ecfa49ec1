"""Where a shadow ray, a primary ray or a ray after a mirror bounce can stop marching: past
every surface it could still meet.

A shadow ray from o along the unit vector l meets only what the scene holds.  When each
top-level object is either

* *bounded below* by its box (``Node.bounded_below``: the distance is never below the
  box's, so never below the distance to a sphere around the boxes), or
* a half-space, whose distance along the ray is the straight line a + b t
  (``Node.halfspace``),

then past a ``t_escape`` that follows from that sphere and those planes alone, no sample
can be a surface, and, for a soft shadow, no sample can lower the penumbra: the ray may
stop there (``t_max = min(t_max, t_escape)``) and the result is the same.  Both engines
compute it once per ray (``t_escape`` here, ``GLSL`` in the shader), and
checks/cost.py counts it as one evaluation.

With w = o - c, t_c = -w.l (the ray's closest approach to the sphere's centre c) and
h^2 = |w|^2 - t_c^2, the distance to the sphere of radius R is rho(t) - R with
rho(t)^2 = h^2 + (t - t_c)^2:

* hard shadows (a sample is a surface when f < hit): past the exit of the sphere of
  radius R + hit, t_c + sqrt((R + hit)^2 - h^2), rho only grows; past the exit of the
  last of the objects' boxes, each grown by 2 hit on every side (``box_exit``: a box is
  convex, so a ray leaves it once, and outside it the box is at least 2 hit away, a
  margin over hit that rounding cannot close), no bounded object is either, so the
  earlier of the two will do; a plane is safe once
  a + b t >= hit with b >= 0 (the ray recedes from it); a ray nearing a plane never escapes;
* soft shadows (S = min(1, min k f / t)): a sample can lower S only if k f / t < 1.
  For the sphere, k (rho(t) - R) >= t holds for every t past the larger root of
  (k^2 - 1) t^2 - 2 (k^2 t_c + k R) t + k^2 (|w|^2 - R^2) = 0 (for k > 1); for a plane,
  k (a + b t) >= t for every later t needs k b >= 1, then t >= -k a / (k b - 1).
  The hard rule's exit is kept as well.

A primary ray, and a ray after a mirror bounce, follow the hard rule with hit = epsilon:
past its escape a ray can only miss, so its march ends there as a miss (``for_rays``).
The picture is unchanged; the steps a missing ray took are fewer, so the "steps" shading,
whose picture is the count, marches its primary rays to max_distance.

A scene with any other top-level object (an unbounded node that is not a plane, or one
whose value may dip below its box's) gets no escape: ``plan`` returns None.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import ceil, floor, inf, isfinite, sqrt

from .camera import View
from .cull import Box, enclosing, placed_box
from .scene import Scene
from .spans import box_span
from .transform import placed_halfspace
from .vec import Vec3


@dataclass(frozen=True)
class Plan:
    """What a shadow ray may leave: a sphere around the bounded objects (radius 0: none),
    the planes, each as (unit normal, offset): distance n . p + offset, and the bounded
    objects' boxes (at most MOST_BOXES: past that, the one box that holds them)."""

    centre: Vec3
    radius: float
    planes: tuple[tuple[Vec3, float], ...]
    boxes: tuple[Box, ...] = ()


MOST_BOXES = 8
"""The boxes a ray's escape tests one by one: each costs a slab test per ray, so a scene of
many objects tests the box around them all."""

BOX_GROWTH = 2.0
"""Each box is grown by this many times the hit threshold on every side (the module text)."""


def plan(scene: Scene) -> Plan | None:
    """The scene's escape plan, or None where an object allows none (see the module text)."""
    boxes, planes = [], []
    for obj in scene.objects:
        box, exact = placed_box(obj)
        halfspace = placed_halfspace(obj)
        if exact:
            boxes.append(box)
        elif halfspace is not None:
            planes.append(halfspace)
        else:
            return None
    if not boxes and not planes:
        return None
    if not boxes:
        return Plan((0.0, 0.0, 0.0), 0.0, tuple(planes))
    lo, hi = enclosing(boxes)
    centre = tuple(0.5 * (lo[k] + hi[k]) for k in range(3))
    radius = 0.5 * sqrt(sum((hi[k] - lo[k]) ** 2 for k in range(3)))
    return Plan(centre, radius, tuple(planes), tuple(boxes) if len(boxes) <= MOST_BOXES else ((lo, hi),))


def box_exit(o: Vec3, l: Vec3, lo: Vec3, hi: Vec3, grow: float) -> float:
    """Where the ray o + t l leaves the box [lo, hi] grown by ``grow`` (spans.box_span); 0 when it
    never meets the box at t >= 0."""
    span = box_span(o, l, lo, hi, grow)
    return 0.0 if span is None else span[1]


def t_escape(p: Plan, o: Vec3, l: Vec3, hit: float, k: float | None) -> float:
    """The t past which the shadow ray o + t l can stop: hard shadows with k None, soft with k.
    (A primary or bounce ray is a hard one with hit = epsilon: see ``for_rays``.)"""
    t_out = 0.0
    for n, offset in p.planes:
        a = n[0] * o[0] + n[1] * o[1] + n[2] * o[2] + offset
        b = n[0] * l[0] + n[1] * l[1] + n[2] * l[2]
        if b <= 0.0:
            if b < 0.0 or a < hit:
                return inf
        else:
            t_out = max(t_out, (hit - a) / b)
        if k is not None:
            slope = k * b - 1.0
            if slope <= 0.0:
                if slope < 0.0 or a < 0.0:
                    return inf
            else:
                t_out = max(t_out, -k * a / slope)
    if p.radius == 0.0:
        return t_out
    w = (o[0] - p.centre[0], o[1] - p.centre[1], o[2] - p.centre[2])
    t_c = -(w[0] * l[0] + w[1] * l[1] + w[2] * l[2])
    w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    reach = p.radius + hit
    inside = reach * reach - (w2 - t_c * t_c)
    if inside > 0.0:
        bounded = t_c + sqrt(inside)  # past the sphere,
        if k is None and p.boxes:  # or past every box, whichever comes first
            last, grow = 0.0, BOX_GROWTH * hit
            for lo, hi in p.boxes:
                leave = box_exit(o, l, lo, hi, grow)
                if leave > last:
                    last = leave
            if last < bounded:
                bounded = last
        t_out = max(t_out, bounded)
    if k is not None:
        if k <= 1.0:
            return inf
        a2 = k * k - 1.0
        b2 = k * k * t_c + k * p.radius
        disc = b2 * b2 - a2 * k * k * (w2 - p.radius * p.radius)
        if disc > 0.0:
            t_out = max(t_out, (b2 + sqrt(disc)) / a2)
    return t_out


def reach(p: Plan, o: Vec3, d: Vec3, render) -> float:
    """How far a primary or bounce ray from o along d is marched: max_distance, or its escape."""
    return min(render.max_distance, t_escape(p, o, d, render.epsilon, None))


def for_rays(scene: Scene) -> Plan | None:
    """The plan for primary and bounce rays, where it is exact: with an absolute epsilon, the
    hit threshold of hard shadows' rule (a relative one grows along the ray).  An over-relaxed
    or enhanced march stops once a sample it has checked reaches t_escape with its sphere
    (march._march_overlapping), never on a longer step that may still be taken back."""
    if scene.render.relative_epsilon:
        return None
    return plan(scene)


GLSL = """
real NAME(vec3r o, vec3r l, real hit) {  // escape.t_escape
    real t_out = 0.0;
PLANES    vec3r w = o - ESCAPE_CENTRE;
    real t_c = -dot(w, l);
    real w2 = dot(w, w);
    real reach = ESCAPE_RADIUS + hit;
    real inside = reach * reach - (w2 - t_c * t_c);
    real bounded = inside > 0.0 ? t_c + sqrt(inside) : real(0.0);
BOXES    t_out = max(t_out, bounded);
SOFT    return t_out;
}
"""

GLSL_BOX_EXIT = """
bool escape_slab(real o, real l, real lo, real hi, inout real enter, inout real leave) {  // spans.box_span
    if (l == 0.0) return o >= lo && o <= hi;
    real t1 = (lo - o) / l;
    real t2 = (hi - o) / l;
    enter = max(enter, min(t1, t2));
    leave = min(leave, max(t1, t2));
    return true;
}

void box_span(vec3r o, vec3r l, vec3r lo, vec3r hi, out real enter, out real leave) {  // spans.box_span
    enter = real(-1e30);
    leave = real(1e30);
    if (!escape_slab(o.x, l.x, lo.x, hi.x, enter, leave) || !escape_slab(o.y, l.y, lo.y, hi.y, enter, leave)
        || !escape_slab(o.z, l.z, lo.z, hi.z, enter, leave) || enter > leave || leave < 0.0) {
        enter = real(1e30);  // never met: the ray is always before it
        leave = real(-1e30);
    }
}

real box_exit(vec3r o, vec3r l, vec3r lo, vec3r hi) {  // escape.box_exit
    real enter, leave;
    box_span(o, l, lo, hi, enter, leave);
    return max(leave, real(0.0));
}
"""
"""The slab tests of escape's box exits and of along.py's spans: written once into a shader
whose scene has a box either may test (``needs_slabs``)."""

GLSL_PLANE = """    {{
        real a = dot({n}, o) + {offset};
        real b = dot({n}, l);
        if (b <= 0.0) {{
            if (b < 0.0 || a < hit) return real(1e30);
        }} else t_out = max(t_out, (hit - a) / b);
SOFT_PLANE    }}
"""

GLSL_SOFT_PLANE = """        real slope = u_soft_k * b - 1.0;
        if (slope <= 0.0) {
            if (slope < 0.0 || a < 0.0) return real(1e30);
        } else t_out = max(t_out, -u_soft_k * a / slope);
"""

GLSL_SOFT_SPHERE = """    if (u_soft_k <= 1.0) return real(1e30);
    real k2 = u_soft_k * u_soft_k;
    real a2 = k2 - 1.0;
    real b2 = k2 * t_c + u_soft_k * ESCAPE_RADIUS;
    real disc = b2 * b2 - a2 * k2 * (w2 - ESCAPE_RADIUS * ESCAPE_RADIUS);
    if (disc > 0.0) t_out = max(t_out, (b2 + sqrt(disc)) / a2);
"""


def glsl(p: Plan, soft: bool, lit, name: str = "shadow_escape") -> str:
    """t_escape for the shader, as the function ``name``, with the plan's numbers written in;
    the hard rule's box exits call ``GLSL_BOX_EXIT``, which the shader writes once before."""
    planes = "".join(GLSL_PLANE.format(n=lit.vec(n), offset=lit.num(offset))
                     .replace("SOFT_PLANE", GLSL_SOFT_PLANE if soft else "") for n, offset in p.planes)
    boxes = ""
    if not soft and p.boxes:
        grow = f"vec3r({lit.num(BOX_GROWTH)} * hit)"
        exits = [f"box_exit(o, l, {lit.vec(lo)} - {grow}, {lit.vec(hi)} + {grow})" for lo, hi in p.boxes]
        last = exits[0]
        for more in exits[1:]:
            last = f"max({last}, {more})"
        boxes = f"    bounded = min(bounded, {last});\n"
    text = GLSL.replace("PLANES", planes).replace("BOXES", boxes).replace("SOFT", GLSL_SOFT_SPHERE if soft else "")
    if p.radius == 0.0:  # no bounded object: the planes alone
        start = text.index("    vec3r w = o")
        text = text[:start] + "    return t_out;\n}\n"
    text = text.replace("NAME", name).replace("ESCAPE_CENTRE", lit.vec(p.centre))
    return text.replace("ESCAPE_RADIUS", lit.num(p.radius))


# --- the pixels whose rays stop at once ----------------------------------------------
# A primary ray whose t_escape is 0 (it meets no grown box and recedes from every plane)
# is marched one sample, at the camera: every such ray gives the same result.  The image
# loop renders one and copies it (render._render_rows); these are the pixels it may copy.

PIXEL_MARGIN = 0.5
"""Pixels of slack around each test, far beyond rounding: a pixel's rays (its centre and
its anti-aliasing samples) lie inside its square, and the square is tested grown by this."""

RECEDING = 1e-6
"""How clearly a ray must recede from a plane (n . d, with d as camera.py makes it before
it is normalised, at least 1 long) for its pixel to count: the march then sees b > 0."""


def clear_pixels(p: Plan, view: View, hit: float) -> list[bytearray] | None:
    """Per image row, 1 where a ray through the pixel's square may go on past its first
    sample and 0 where every ray through it has t_escape 0; None where no pixel is sure (a
    box reaches behind the camera, or the camera is within ``hit`` of a plane's side)."""
    o = view.origin
    if any(n[0] * o[0] + n[1] * o[1] + n[2] * o[2] + offset < hit for n, offset in p.planes):
        return None  # t_escape > 0 along a receding ray, or inf
    rows = [bytearray(view.width) for _ in range(view.height)]
    for n, _ in p.planes:
        _mark_toward_plane(rows, view, n)
    for lo, hi in p.boxes if p.radius > 0.0 else ():
        square = _box_on_screen(view, lo, hi, BOX_GROWTH * hit)
        if square is None:
            return None
        i0, i1, j0, j1 = square
        for row in rows[j0:j1]:
            row[i0:i1] = b"\x01" * (i1 - i0)
    return rows


def _mark_toward_plane(rows: list[bytearray], view: View, n: Vec3) -> None:
    """Mark the pixels with a ray that does not recede from the plane of normal n.  Along
    the ray through the image point (u, v), n . d has the sign of b(u, v) = alpha u + beta v
    + gamma (camera.View.direction_at), linear: over a grown square it is least at a corner,
    so a row's pixels that recede are those between two bounds on i."""

    def n_dot_d(u: float, v: float) -> float:
        d = view.direction_at(u, v)
        return n[0] * d[0] + n[1] * d[1] + n[2] * d[2]

    gamma = n_dot_d(0.0, 0.0)
    alpha, beta = n_dot_d(1.0, 0.0) - gamma, n_dot_d(0.0, 1.0) - gamma
    width = view.width
    m, least = PIXEL_MARGIN, RECEDING
    for j, row in enumerate(rows):
        first, last = 0, width  # the receding pixels of the row: first <= i < last
        for v in (j - m, j + 1 + m):
            c = beta * v + gamma
            bound = (least - c) / alpha if alpha != 0.0 else inf
            if not isfinite(bound):  # alpha too small to matter along the row
                if c - abs(alpha) * (width + 2) <= least:
                    first = width
            elif alpha > 0.0:  # least at u = i - m: alpha (i - m) + c > least
                first = max(first, floor(bound + m) + 2)
            else:  # least at u = i + 1 + m
                last = min(last, ceil(bound - 1.0 - m) - 1)
        if first >= last:
            row[:] = b"\x01" * width
            continue
        row[:max(first, 0)] = b"\x01" * max(first, 0)
        row[last:] = b"\x01" * (width - last)


def _box_on_screen(view: View, lo: Vec3, hi: Vec3, grow: float) -> tuple[int, int, int, int] | None:
    """(i0, i1, j0, j1): the pixels whose grown squares meet the projection of the box grown
    by ``grow``, which is inside its corners' (a convex box in front of the camera); None
    where a corner is not in front of it.  Clamped to the image."""
    corners = [view.image_point((x, y, z)) for x in (lo[0] - grow, hi[0] + grow)
               for y in (lo[1] - grow, hi[1] + grow) for z in (lo[2] - grow, hi[2] + grow)]
    if None in corners:
        return None
    us, vs = [c[0] for c in corners], [c[1] for c in corners]
    m = PIXEL_MARGIN
    i0, i1 = floor(min(us) - m) - 1, ceil(max(us) + m) + 1
    j0, j1 = floor(min(vs) - m) - 1, ceil(max(vs) + m) + 1
    return (min(max(i0, 0), view.width), min(max(i1, 0), view.width),
            min(max(j0, 0), view.height), min(max(j1, 0), view.height))
