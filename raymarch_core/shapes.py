"""Lesson 6: more shapes, beyond the seed's four.

Each is one node type, as in lesson 2 (sdf.py), with its formula in its docstring and
marked *exact* or *bound*.  Most reduce to a 2D problem: a point's distance from an axis
(its radius) and its height along it, or a point folded into one octant by symmetry.

Written after Inigo Quilez's catalogue of distance functions
(https://iquilezles.org/articles/distfunctions/).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import asin, atan2, cos, degrees, dist, pi, sin, sqrt
from typing import ClassVar

from . import axes
from .limits import SMALLEST_DIVISOR
from .nodes import SDF, Node, register
from .schema import KeyPathError, non_negative, positive, positive_vec3, vec3
from .vec import Vec3

"""manifold3d builds round solids about z: the rotation that takes z to the axis."""


def _box_around(centre: Vec3, half: Vec3):
    return (tuple(c - h for c, h in zip(centre, half, strict=True)),
            tuple(c + h for c, h in zip(centre, half, strict=True)))


def _along(axis: str, across: float, along: float) -> Vec3:
    return tuple(along if a == axis else across for a in "xyz")


@register
@dataclass(frozen=True, kw_only=True)
class Capsule(Node):
    """Capsule: every point within r of the segment a-b.

        h = clamp((p - a) . (b - a) / |b - a|^2, 0, 1)     the nearest point is a + h (b - a)
        SDF(p) = |p - a - h (b - a)| - r.                   Exact.

    (a = b is a sphere: h = 0.)"""

    type_name: ClassVar[str] = "capsule"
    DOC: ClassVar = ("`a`, `b` (the segment's ends), `radius`",
                     'distance to the segment a-b, minus r (a = b: a sphere)',
                     '**exact**')
    KEYS: ClassVar = {"a": vec3, "b": vec3, "radius": positive}
    a: Vec3
    b: Vec3
    radius: float

    def check(self, path: str) -> None:
        gap = sqrt(sum((q - p) ** 2 for p, q in zip(self.a, self.b, strict=True)))
        if 0.0 < gap < SMALLEST_DIVISOR:
            raise KeyPathError(f"{path}.b", f"a point at least {SMALLEST_DIVISOR:g} from a, or a itself",
                               list(self.b), "the shader divides by |b - a|^2")

    @property
    def inverse_length2(self) -> float:
        ba2 = sum((q - p) ** 2 for p, q in zip(self.a, self.b, strict=True))
        return 1.0 / ba2 if ba2 > 0.0 else 0.0

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        ax, ay, az = self.a
        bx, by, bz = self.b[0] - ax, self.b[1] - ay, self.b[2] - az
        inv, r = self.inverse_length2, self.radius

        def capsule(x: float, y: float, z: float) -> float:
            px, py, pz = x - ax, y - ay, z - az
            h = (px * bx + py * by + pz * bz) * inv
            h = 0.0 if h < 0.0 else (1.0 if h > 1.0 else h)
            dx, dy, dz = px - h * bx, py - h * by, pz - h * bz
            return sqrt(dx * dx + dy * dy + dz * dz) - r

        return capsule

    GLSL: ClassVar[str] = """
real sd_capsule(vec3r p, vec3r a, vec3r ba, real inv_ba2, real r) {
    vec3r pa = p - a;
    real h = clamp(dot(pa, ba) * inv_ba2, real(0.0), real(1.0));
    return length(pa - h * ba) - r;
}
"""

    def glsl(self, p: str, lit) -> str:
        ba = tuple(q - a for a, q in zip(self.a, self.b, strict=True))
        return (f"sd_capsule({p}, {lit.vec(self.a)}, {lit.vec(ba)}, {lit.num(self.inverse_length2)}, "
                f"{lit.num(self.radius)})")

    EXAMPLES: ClassVar = ({"a": [-0.5, -0.3, 0.1], "b": [0.4, 0.5, -0.2], "radius": 0.35},)

    def spans(self, o, d, children, obj):
        from .spans import capsule_spans

        return capsule_spans(self, o, d, obj)

    def bounds(self, children=()):
        r = self.radius
        return (tuple(min(p, q) - r for p, q in zip(self.a, self.b, strict=True)),
                tuple(max(p, q) + r for p, q in zip(self.a, self.b, strict=True)))

    def exact(self, children=()):
        return True

    def volume(self) -> float:
        return pi * self.radius ** 2 * dist(self.a, self.b) + 4.0 / 3.0 * pi * self.radius ** 3

    def mesh(self, ctx, children=()):
        """Its outline, two quarter circles joined by the side, revolved about the segment (every
        vertex on the surface), then turned from z to b - a."""
        m3d, r, n = ctx.m3d, self.radius, ctx.segments(2.0 * self.radius, multiple=4)  # half each
        axis = tuple(q - p for p, q in zip(self.a, self.b, strict=True))
        length = sqrt(sum(v * v for v in axis))
        quarter = [0.5 * pi * k / (n // 4) for k in range(n // 4 + 1)]
        outline = ([(r * sin(u), -r * cos(u)) for u in quarter]
                   + [(r * cos(u), length + r * sin(u)) for u in quarter])
        solid = m3d.CrossSection([[(0.0, length + r), (0.0, -r), *outline[1:-1]]]).revolve(n)
        if length == 0.0:
            return solid.translate(self.a)
        u = tuple(v / length for v in axis)
        tilt = (-degrees(asin(max(-1.0, min(1.0, u[1])))), degrees(atan2(u[0], u[2])), 0.0)
        return solid.rotate(tilt).translate(self.a)


@register
@dataclass(frozen=True, kw_only=True)
class Cylinder(Node):
    """Capped cylinder of radius r and half-height h about an axis through c.  With
    w = (|q_across| - r, |q_along| - h), the 2D distance to a rectangle:

        SDF(p) = min(max(w.x, w.y), 0) + |max(w, 0)|.   Exact."""

    type_name: ClassVar[str] = "cylinder"
    DOC: ClassVar = ('`center`, `axis`, `radius`, `half_height`',
                     'capped: the 2D distance to a rectangle in (radius, height)',
                     '**exact**')
    KEYS: ClassVar = {"center": vec3, "axis": axes.AXIS, "radius": positive, "half_height": positive}
    center: Vec3
    radius: float
    half_height: float
    axis: str = "y"

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        cx, cy, cz = self.center
        r, h = self.radius, self.half_height
        split = axes.split(self.axis)

        def cylinder(x: float, y: float, z: float) -> float:
            a, b, along = split(x - cx, y - cy, z - cz)
            wx = sqrt(a * a + b * b) - r
            wy = (along if along > 0.0 else -along) - h
            inside = wx if wx > wy else wy
            ox, oy = (wx if wx > 0.0 else 0.0), (wy if wy > 0.0 else 0.0)
            return (inside if inside < 0.0 else 0.0) + sqrt(ox * ox + oy * oy)

        return cylinder

    GLSL: ClassVar[str] = """
real sd_cylinder(vec3r q, real r, real h) {  // q: (across, across, along the axis)
    vec2r w = vec2r(length(q.xy) - r, abs(q.z) - h);
    return min(max(w.x, w.y), real(0.0)) + length(max(w, vec2r(0.0)));
}
"""

    def glsl(self, p: str, lit) -> str:
        q = f"({p} - {lit.vec(self.center)}).{axes.swizzle(self.axis)}"
        return f"sd_cylinder({q}, {lit.num(self.radius)}, {lit.num(self.half_height)})"

    EXAMPLES: ClassVar = ({"center": [0.1, 0.0, -0.1], "radius": 0.5, "half_height": 0.6},
                          {"center": [0.0, 0.1, 0.0], "radius": 0.4, "half_height": 0.9, "axis": "x"})

    def spans(self, o, d, children, obj):
        from .spans import cylinder_spans

        return cylinder_spans(self, o, d, obj)

    def bounds(self, children=()):
        return _box_around(self.center, _along(self.axis, self.radius, self.half_height))

    def exact(self, children=()):
        return True

    def volume(self) -> float:
        return 2.0 * pi * self.radius ** 2 * self.half_height

    def mesh(self, ctx, children=()):
        solid = ctx.m3d.Manifold.cylinder(2.0 * self.half_height, self.radius, self.radius,
                                          ctx.segments(self.radius), True)
        return solid.transform(axes.matrix(self.axis)).translate(self.center)


@register
@dataclass(frozen=True, kw_only=True)
class Cone(Node):
    """Capped cone (a frustum when top_radius > 0): base of radius r1 centred on c, top of
    radius r2 at height H along the axis.  In the half-plane (radius rho, height y from the
    middle, hh = H / 2) the solid is a trapezoid, and the distance is the nearer of

        to_cap  = (rho - min(rho, y < 0 ? r1 : r2), |y| - hh)     to the nearer cap's disk
        to_side = w - (r2, hh) + clamp(((r2, hh) - w) . e / e . e, 0, 1) e,
                  w = (rho, y), e = (r2 - r1, H)                    to the slanted side

    SDF(p) = s min(|to_cap|, |to_side|), s = -1 inside (to_side.x < 0 and to_cap.y < 0),
    else 1.   Exact."""

    type_name: ClassVar[str] = "cone"
    DOC: ClassVar = ('`center` (of the base), `axis`, `height`, `radius` (base), `top_radius` (default 0, may be 0)',
                     'capped cone or frustum: the 2D distance to a trapezoid',
                     '**exact**')
    KEYS: ClassVar = {"center": vec3, "axis": axes.AXIS, "height": positive, "radius": positive,
                      "top_radius": non_negative}
    center: Vec3
    height: float
    radius: float
    top_radius: float = 0.0
    axis: str = "y"

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        cx, cy, cz = self.center
        r1, r2, hh = self.radius, self.top_radius, 0.5 * self.height
        ex, ey = r2 - r1, self.height
        ee = ex * ex + ey * ey
        split = axes.split(self.axis)

        def cone(x: float, y: float, z: float) -> float:
            a, b, along = split(x - cx, y - cy, z - cz)
            rho, h = sqrt(a * a + b * b), along - hh
            rim = r1 if h < 0.0 else r2
            cap_x, cap_y = rho - (rho if rho < rim else rim), (h if h > 0.0 else -h) - hh
            k = ((r2 - rho) * ex + (hh - h) * ey) / ee
            k = 0.0 if k < 0.0 else (1.0 if k > 1.0 else k)
            side_x, side_y = rho - r2 + k * ex, h - hh + k * ey
            s = -1.0 if side_x < 0.0 and cap_y < 0.0 else 1.0
            return s * sqrt(min(cap_x * cap_x + cap_y * cap_y, side_x * side_x + side_y * side_y))

        return cone

    GLSL: ClassVar[str] = """
real sd_cone(vec3r q, real r1, real r2, real hh) {  // q: (across, across, along the axis from the base)
    vec2r w = vec2r(length(q.xy), q.z - hh);
    vec2r top = vec2r(r2, hh);
    vec2r e = vec2r(r2 - r1, 2.0 * hh);
    vec2r to_cap = vec2r(w.x - min(w.x, w.y < 0.0 ? r1 : r2), abs(w.y) - hh);
    vec2r to_side = w - top + clamp(dot(top - w, e) / dot(e, e), real(0.0), real(1.0)) * e;
    real s = (to_side.x < 0.0 && to_cap.y < 0.0) ? -1.0 : 1.0;
    return s * sqrt(min(dot(to_cap, to_cap), dot(to_side, to_side)));
}
"""

    def glsl(self, p: str, lit) -> str:
        q = f"({p} - {lit.vec(self.center)}).{axes.swizzle(self.axis)}"
        return (f"sd_cone({q}, {lit.num(self.radius)}, {lit.num(self.top_radius)}, "
                f"{lit.num(0.5 * self.height)})")

    EXAMPLES: ClassVar = ({"center": [0.0, -0.6, 0.0], "height": 1.2, "radius": 0.6},
                          {"center": [-0.5, 0.1, 0.0], "height": 1.0, "radius": 0.5, "top_radius": 0.25,
                           "axis": "x"})

    def spans(self, o, d, children, obj):
        from .spans import cone_spans

        return cone_spans(self, o, d, obj)

    def bounds(self, children=()):
        wide = max(self.radius, self.top_radius)
        middle = tuple(c + (0.5 * self.height if a == self.axis else 0.0) for a, c in zip("xyz", self.center,
                                                                                         strict=True))
        return _box_around(middle, _along(self.axis, wide, 0.5 * self.height))

    def exact(self, children=()):
        return True

    def volume(self) -> float:
        return pi * self.height / 3.0 * (self.radius ** 2 + self.radius * self.top_radius + self.top_radius ** 2)

    def mesh(self, ctx, children=()):
        segments = ctx.segments(max(self.radius, self.top_radius))
        solid = ctx.m3d.Manifold.cylinder(self.height, self.radius, self.top_radius, segments, False)
        return solid.transform(axes.matrix(self.axis)).translate(self.center)


@register
@dataclass(frozen=True, kw_only=True)
class RoundedBox(Node):
    """A box of half-size b with its edges rounded by r: the box shrunk by r, then every
    point within r of it.  With q = |p - c| - (b - r) per axis:

        SDF(p) = |max(q, 0)| + min(max(q.x, q.y, q.z), 0) - r.   Exact.

    (r may not exceed the smallest half-size; r = that is a capsule-like pill or a ball.)"""

    type_name: ClassVar[str] = "rounded_box"
    DOC: ClassVar = ('`center`, `half_size`, `radius` (at most the smallest half size)',
                     'the box shrunk by r, minus r',
                     '**exact**')
    KEYS: ClassVar = {"center": vec3, "half_size": positive_vec3, "radius": positive}
    center: Vec3
    half_size: Vec3
    radius: float

    def check(self, path: str) -> None:
        if self.radius > min(self.half_size):
            raise KeyPathError(f"{path}.radius", f"a radius of at most the smallest half size, "
                                                 f"{min(self.half_size):g}", self.radius)

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        cx, cy, cz = self.center
        r = self.radius
        bx, by, bz = (h - r for h in self.half_size)

        def rounded_box(x: float, y: float, z: float) -> float:
            qx = (x - cx if x > cx else cx - x) - bx
            qy = (y - cy if y > cy else cy - y) - by
            qz = (z - cz if z > cz else cz - z) - bz
            ox, oy, oz = (qx if qx > 0.0 else 0.0), (qy if qy > 0.0 else 0.0), (qz if qz > 0.0 else 0.0)
            inside = max(qx, qy, qz)
            return sqrt(ox * ox + oy * oy + oz * oz) + (inside if inside < 0.0 else 0.0) - r

        return rounded_box

    GLSL: ClassVar[str] = """
real sd_rounded_box(vec3r p, vec3r c, vec3r b, real r) {  // b: the half size less r
    vec3r q = abs(p - c) - b;
    return length(max(q, vec3r(0.0))) + min(max(max(q.x, q.y), q.z), real(0.0)) - r;
}
"""

    def glsl(self, p: str, lit) -> str:
        inner = tuple(h - self.radius for h in self.half_size)
        return f"sd_rounded_box({p}, {lit.vec(self.center)}, {lit.vec(inner)}, {lit.num(self.radius)})"

    EXAMPLES: ClassVar = ({"center": [0.0, 0.05, 0.0], "half_size": [0.6, 0.4, 0.5], "radius": 0.15},)

    def spans(self, o, d, children, obj):
        from .spans import rounded_box_spans

        return rounded_box_spans(self, o, d, obj)

    def bounds(self, children=()):
        return _box_around(self.center, self.half_size)

    def exact(self, children=()):
        return True

    def volume(self) -> float:
        return steiner_box([2.0 * (h - self.radius) for h in self.half_size], self.radius)

    def mesh(self, ctx, children=()):
        """The convex hull of a ball of radius r at each corner of the shrunk box."""
        m3d, segments = ctx.m3d, ctx.sphere_segments(self.radius)
        inner = [h - self.radius for h in self.half_size]
        corners = [tuple(c + s * h for c, s, h in zip(self.center, signs, inner, strict=True))
                   for signs in ((sx, sy, sz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1))]
        return m3d.Manifold.batch_hull([m3d.Manifold.sphere(self.radius, segments).translate(c) for c in corners])


@register
@dataclass(frozen=True, kw_only=True)
class Ellipsoid(Node):
    """Ellipsoid of semi-axes (radii) a, b, c.  No closed form gives its distance (the nearest
    point is a root of a sextic), so we use a bound:

        SDF(p) = min(a, b, c) (|(p - centre) / radii| - 1).   Bound.

    The unit sphere's distance in squashed coordinates, scaled back by the smallest radius:
    squashing by 1 / radii stretches no length by more than 1 / min(radii), so the value
    never exceeds the true distance (Lipschitz 1) and a march never steps through.  Exact
    on a sphere; along the long axes it underestimates, and a march there takes more steps."""

    type_name: ClassVar[str] = "ellipsoid"
    DOC: ClassVar = ('`center`, `radii`', '`min(radii) * (|(p - c) / radii| - 1)`', 'a **bound** (see below)')
    KEYS: ClassVar = {"center": vec3, "radii": positive_vec3}
    center: Vec3
    radii: Vec3

    def check(self, path: str) -> None:
        if min(self.radii) < SMALLEST_DIVISOR:
            raise KeyPathError(f"{path}.radii", f"radii of at least {SMALLEST_DIVISOR:g} (the shader divides by "
                                                "them)", list(self.radii))

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        cx, cy, cz = self.center
        ia, ib, ic = (1.0 / r for r in self.radii)
        smallest = min(self.radii)

        def ellipsoid(x: float, y: float, z: float) -> float:
            u, v, w = (x - cx) * ia, (y - cy) * ib, (z - cz) * ic
            return smallest * (sqrt(u * u + v * v + w * w) - 1.0)

        return ellipsoid

    GLSL: ClassVar[str] = """
real sd_ellipsoid(vec3r p, vec3r c, vec3r inverse_radii, real smallest) {
    return smallest * (length((p - c) * inverse_radii) - 1.0);
}
"""

    def glsl(self, p: str, lit) -> str:
        inverse = tuple(1.0 / r for r in self.radii)
        return f"sd_ellipsoid({p}, {lit.vec(self.center)}, {lit.vec(inverse)}, {lit.num(min(self.radii))})"

    EXAMPLES: ClassVar = ({"center": [0.0, 0.0, 0.1], "radii": [0.8, 0.45, 0.55]},)

    def spans(self, o, d, children, obj):
        from .spans import ellipsoid_spans

        return ellipsoid_spans(self, o, d, obj)

    def bounds(self, children=()):
        return _box_around(self.center, self.radii)

    def volume(self) -> float:
        return 4.0 / 3.0 * pi * self.radii[0] * self.radii[1] * self.radii[2]

    def slack(self, children=()) -> float:
        """max(radii) / min(radii): with k = |(p - centre) / radii|, the point centre + (p - centre) / k
        is on the surface, at most max(radii) (k - 1) away, and the SDF is min(radii) (k - 1)."""
        return max(self.radii) / min(self.radii)

    def mesh(self, ctx, children=()):
        """The unit sphere, stretched by the radii (its segments chosen for the largest)."""
        sphere = ctx.m3d.Manifold.sphere(1.0, ctx.sphere_segments(max(self.radii)))
        return sphere.scale(self.radii).translate(self.center)


@register
@dataclass(frozen=True, kw_only=True)
class Octahedron(Node):
    """Regular octahedron |x| + |y| + |z| = s (s: centre to vertex).  Fold p into the first
    octant, q = |p - c|, and let m = q.x + q.y + q.z - s:

    * if every 3 q_i >= m, the nearest point is inside the face: SDF = m / sqrt(3);
    * else the nearest point is on the edge across the smallest-coordinate axis: with the
      coordinates turned so that that axis comes first, (q1, q2, q3), and
      k = clamp((q3 - q2 + s) / 2, 0, s), SDF = |(q1, q2 - s + k, q3 - k)|.

    Exact."""

    type_name: ClassVar[str] = "octahedron"
    DOC: ClassVar = ('`center`, `size` (centre to vertex)', '`|x| + |y| + |z| = size`', '**exact**')
    KEYS: ClassVar = {"center": vec3, "size": positive}
    center: Vec3
    size: float

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        cx, cy, cz = self.center
        s = self.size
        third = 1.0 / sqrt(3.0)

        def octahedron(x: float, y: float, z: float) -> float:
            qx, qy, qz = abs(x - cx), abs(y - cy), abs(z - cz)
            m = qx + qy + qz - s
            if 3.0 * qx < m:
                q1, q2, q3 = qx, qy, qz
            elif 3.0 * qy < m:
                q1, q2, q3 = qy, qz, qx
            elif 3.0 * qz < m:
                q1, q2, q3 = qz, qx, qy
            else:
                return m * third
            k = 0.5 * (q3 - q2 + s)
            k = 0.0 if k < 0.0 else (s if k > s else k)
            e2, e3 = q2 - s + k, q3 - k
            return sqrt(q1 * q1 + e2 * e2 + e3 * e3)

        return octahedron

    GLSL: ClassVar[str] = """
real sd_octahedron(vec3r p, vec3r c, real s) {
    vec3r q = abs(p - c);
    real m = q.x + q.y + q.z - s;
    vec3r t;
    if (3.0 * q.x < m) t = q.xyz;
    else if (3.0 * q.y < m) t = q.yzx;
    else if (3.0 * q.z < m) t = q.zxy;
    else return m * (1.0 / sqrt(real(3.0)));  // shapes.Octahedron's third, as the reference computes it
    real k = clamp(0.5 * (t.z - t.y + s), real(0.0), s);
    return length(vec3r(t.x, t.y - s + k, t.z - k));
}
"""

    def glsl(self, p: str, lit) -> str:
        return f"sd_octahedron({p}, {lit.vec(self.center)}, {lit.num(self.size)})"

    EXAMPLES: ClassVar = ({"center": [0.05, 0.0, -0.05], "size": 0.85},)

    def spans(self, o, d, children, obj):
        from .spans import octahedron_spans

        return octahedron_spans(self, o, d, obj)

    def bounds(self, children=()):
        return _box_around(self.center, (self.size,) * 3)

    def exact(self, children=()):
        return True

    def volume(self) -> float:
        return 4.0 / 3.0 * self.size ** 3

    def mesh(self, ctx, children=()):
        """The convex hull of its six vertices."""
        s = self.size
        tips = [tuple(c + (sign * s if k == axis else 0.0) for k, c in enumerate(self.center))
                for axis in range(3) for sign in (-1.0, 1.0)]
        return ctx.m3d.Manifold.hull_points(tips)


def steiner_box(sides, r: float) -> float:
    """The volume of the points within r of a box of these sides (Steiner): the box, its faces
    pushed out by r, a quarter tube along each edge, and a ball's eighth at each corner."""
    a, b, c = sides
    return a * b * c + 2.0 * r * (a * b + b * c + c * a) + pi * r * r * (a + b + c) + 4.0 / 3.0 * pi * r ** 3
