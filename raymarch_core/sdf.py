"""Lesson 2: signed distance functions.

An SDF gives, for any point p, the distance to the closest surface point: positive
outside, negative inside, zero on the surface.  Each primitive below is one node
type of the scene format with its formula in its docstring, marked *exact* (the
true Euclidean distance) or *bound* (never more than it, so marching stays safe).

Each ``distance`` returns a closure over bare ``x, y, z`` floats: the marcher calls
it hundreds of times per pixel, and Python tuples would cost more than the maths.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import asin, atan2, degrees, inf, pi, sqrt
from typing import ClassVar

from . import axes
from .nodes import SDF, Helper, Node, register
from .schema import choice, direction, number, positive, positive_vec3, vec3
from .vec import Vec3


@register
@dataclass(frozen=True, kw_only=True)
class Sphere(Node):
    """Sphere:  SDF(p) = |p - c| - r.   Exact."""

    type_name: ClassVar[str] = "sphere"
    KEYS: ClassVar = {"center": vec3, "radius": positive}
    center: Vec3
    radius: float

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        cx, cy, cz = self.center
        r = self.radius

        def sphere(x: float, y: float, z: float) -> float:
            dx, dy, dz = x - cx, y - cy, z - cz
            return sqrt(dx * dx + dy * dy + dz * dz) - r

        return sphere

    GLSL: ClassVar[str] = """
real sd_sphere(vec3r p, vec3r c, real r) {
    return length(p - c) - r;
}
"""

    def glsl(self, p: str, lit) -> str:
        return f"sd_sphere({p}, {lit.vec(self.center)}, {lit.num(self.radius)})"

    EXAMPLES: ClassVar = ({"center": [0.2, -0.1, 0.3], "radius": 0.8},)

    def spans(self, o, d, children, obj):
        from .spans import sphere_spans

        return sphere_spans(self, o, d, obj)

    def along_span(self):
        """The balls of radius r + grow and r: the roots of |o + t d - c|^2 = R^2 (spans.ball_span)."""
        from .spans import near_and_meet, quadratic_roots

        cx, cy, cz = self.center
        r = self.radius

        def sphere_along(o, d, grow):
            wx, wy, wz = o[0] - cx, o[1] - cy, o[2] - cz
            a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
            b = d[0] * wx + d[1] * wy + d[2] * wz
            w2 = wx * wx + wy * wy + wz * wz
            near = quadratic_roots(a, b, w2 - (r + grow) * (r + grow))
            return None if near is None else near_and_meet(near, quadratic_roots(a, b, w2 - r * r))

        return sphere_along

    ALONG: ClassVar[str] = """
vec2r ball_span(vec3r o, vec3r d, vec3r c, real r) {  // spans.ball_span; (1e30, -1e30): missed
    vec3r oc = o - c;
    real a = dot(d, d);
    real b = dot(d, oc);
    real cc = dot(oc, oc) - r * r;
    real disc = b * b - a * cc;
    if (disc <= 0.0) return vec2r(1e30, -1e30);
    real q = -(b + (b < 0.0 ? -sqrt(disc) : sqrt(disc)));
    if (q == 0.0) return vec2r(0.0);
    return vec2r(min(q / a, cc / q), max(q / a, cc / q));
}

void sphere_along(vec3r o, vec3r d, vec3r c, real r, real grow, out real enter, out real meet, out real leave) {
    vec2r near = ball_span(o, d, c, r + grow);  // Sphere.along_span
    vec2r solid = ball_span(o, d, c, r);
    enter = near.x;
    leave = near.y;
    meet = solid.x <= solid.y && solid.x >= 0.0 ? solid.x : real(-1.0);
}
"""

    def glsl_along(self, o, d, grow, lit):
        return f"sphere_along({o}, {d}, {lit.vec(self.center)}, {lit.num(self.radius)}, {grow}, enter, meet, leave);"

    def bounds(self, children=()):
        r = self.radius
        return (tuple(c - r for c in self.center), tuple(c + r for c in self.center))

    def exact(self, children=()):
        return True

    def volume(self) -> float:
        return 4.0 / 3.0 * pi * self.radius ** 3

    def mesh(self, ctx, children=()):
        """A geodesic sphere whose segments keep it within the tolerance."""
        segments = ctx.sphere_segments(self.radius)
        return ctx.m3d.Manifold.sphere(self.radius, segments).translate(self.center)


@register
@dataclass(frozen=True, kw_only=True)
class Box(Node):
    """Box of half-size b:  q = |p - c| - b (per axis),
    SDF(p) = |max(q, 0)| + min(max(q.x, q.y, q.z), 0).   Exact.

    The first term is the distance from outside, the second the (negative) distance
    to the nearest face from inside.  (The seed's slide writes a simplified form.)
    """

    type_name: ClassVar[str] = "box"
    KEYS: ClassVar = {"center": vec3, "half_size": positive_vec3}
    center: Vec3
    half_size: Vec3

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        cx, cy, cz = self.center
        bx, by, bz = self.half_size

        def box(x: float, y: float, z: float) -> float:
            qx = x - cx if x > cx else cx - x  # |p - c|, without a call to abs()
            qy = y - cy if y > cy else cy - y
            qz = z - cz if z > cz else cz - z
            qx, qy, qz = qx - bx, qy - by, qz - bz
            ox = qx if qx > 0.0 else 0.0
            oy = qy if qy > 0.0 else 0.0
            oz = qz if qz > 0.0 else 0.0
            inside = qx if qx > qy else qy
            inside = inside if inside > qz else qz
            return sqrt(ox * ox + oy * oy + oz * oz) + (inside if inside < 0.0 else 0.0)

        return box

    GLSL: ClassVar[str] = """
real sd_box(vec3r p, vec3r c, vec3r b) {
    vec3r q = abs(p - c) - b;
    real inside = max(max(q.x, q.y), q.z);
    return length(max(q, vec3r(0.0))) + min(inside, real(0.0));
}
"""

    def glsl(self, p: str, lit) -> str:
        return f"sd_box({p}, {lit.vec(self.center)}, {lit.vec(self.half_size)})"

    EXAMPLES: ClassVar = ({"center": [0.0, 0.1, 0.0], "half_size": [0.6, 0.4, 0.5], "rotate": [10.0, 20.0, 30.0]},)

    def spans(self, o, d, children, obj):
        from .spans import box_spans

        return box_spans(self, o, d, obj)

    def along_span(self):
        """The box grown by grow and the box itself: slabs (spans.box_span)."""
        from .spans import box_span, near_and_meet

        lo, hi = self.bounds()

        def box_along(o, d, grow):
            near = box_span(o, d, lo, hi, grow)
            return None if near is None else near_and_meet(near, box_span(o, d, lo, hi, 0.0))

        return box_along

    ALONG: ClassVar[str] = """
void box_along(vec3r o, vec3r d, vec3r lo, vec3r hi, real grow, out real enter, out real meet, out real leave) {
    real solid_in, solid_out;  // Box.along_span
    box_span(o, d, lo - vec3r(grow), hi + vec3r(grow), enter, leave);
    box_span(o, d, lo, hi, solid_in, solid_out);
    meet = solid_in <= solid_out && solid_in >= 0.0 ? solid_in : real(-1.0);
}
"""

    def glsl_along(self, o, d, grow, lit):
        lo, hi = self.bounds()
        return f"box_along({o}, {d}, {lit.vec(lo)}, {lit.vec(hi)}, {grow}, enter, meet, leave);"

    def bounds(self, children=()):
        return (tuple(c - b for c, b in zip(self.center, self.half_size, strict=True)),
                tuple(c + b for c, b in zip(self.center, self.half_size, strict=True)))

    def exact(self, children=()):
        return True

    def volume(self) -> float:
        return 8.0 * self.half_size[0] * self.half_size[1] * self.half_size[2]

    def mesh(self, ctx, children=()):
        size = tuple(2.0 * b for b in self.half_size)
        return ctx.m3d.Manifold.cube(size, True).translate(self.center)


@register
@dataclass(frozen=True, kw_only=True)
class Plane(Node):
    """Plane of unit normal n:  SDF(p) = p . n + d.   Exact.

    The loader normalises n; d is the signed distance from the plane to the origin.
    """

    type_name: ClassVar[str] = "plane"
    KEYS: ClassVar = {"normal": direction, "offset": number}
    normal: Vec3
    offset: float

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        nx, ny, nz = self.normal
        d = self.offset

        def plane(x: float, y: float, z: float) -> float:
            return x * nx + y * ny + z * nz + d

        return plane

    GLSL: ClassVar[str] = """
real sd_plane(vec3r p, vec3r n, real d) {
    return dot(p, n) + d;
}
"""

    def glsl(self, p: str, lit) -> str:
        return f"sd_plane({p}, {lit.vec(self.normal)}, {lit.num(self.offset)})"

    EXAMPLES: ClassVar = ({"normal": [0.0, 1.0, 0.2], "offset": 0.5},)

    def spans(self, o, d, children, obj):
        from .spans import plane_spans

        return plane_spans(self, o, d, obj)

    def exact(self, children=()):
        return True

    def halfspace(self):
        return self.normal, self.offset

    def mesh(self, ctx, children=()):
        """The half-space p . n + d <= 0, clipped to what the marcher can reach: its top face is
        the disk of the plane within max_distance R of the camera (radius sqrt(R^2 - h^2), h the
        camera's height above the plane), so the horizon falls where the marcher's does."""
        reach, eye, n = ctx.plane_half_size, ctx.plane_centre, self.normal
        h = eye[0] * n[0] + eye[1] * n[1] + eye[2] * n[2] + self.offset
        if abs(h) >= reach:  # out of reach: any piece of the plane will do
            cube = ctx.m3d.Manifold.cube((2.0 * reach,) * 3, True).translate(eye)
            return cube.trim_by_plane(tuple(-v for v in n), self.offset)
        rho = sqrt(reach * reach - h * h)
        foot = tuple(eye[k] - h * n[k] for k in range(3))
        tilt_x = -degrees(asin(max(-1.0, min(1.0, n[1]))))
        tilt_y = degrees(atan2(n[0], n[2]))
        disk = ctx.m3d.Manifold.cylinder(2.0 * reach, rho, rho, ctx.segments(rho), True)
        disk = disk.rotate((tilt_x, tilt_y, 0.0)).translate(foot)  # its axis along n, through the foot
        return disk.trim_by_plane(tuple(-v for v in n), self.offset)


@register
@dataclass(frozen=True, kw_only=True)
class Torus(Node):
    """Torus of radii r1 (to the tube's centre) and r2 (the tube), about an axis.

    With q = p - c split into q_perp (the two coordinates across the axis) and
    q_axis, and s = |(|q_perp| - r1, q_axis)| the distance to the core circle:

    * ``formula = "exact"``:    SDF(p) = s - r2.   Exact.
    * ``formula = "implicit"``: the seed's f(p) = (|q_perp| - r1)^2 + q_axis^2 - r2^2
      = s^2 - r2^2.  It is zero on the same surface but is *not* a distance: far
      away it grows like s^2, so a march that steps by f overshoots.  We step by
      the first-order distance estimate f / |grad f| instead, and for this f,
      |grad f| = 2 s.  Outside, (s^2 - r2^2) / (2 s) <= s - r2: a bound, safe.
      On the core circle grad f vanishes; there we divide by a tiny floor instead
      and get a large negative value: deep inside, which is right.
    """

    type_name: ClassVar[str] = "torus"
    KEYS: ClassVar = {
        "center": vec3,
        "major_radius": positive,
        "minor_radius": positive,
        "axis": axes.AXIS,
        "formula": choice("exact", "implicit"),
    }
    center: Vec3
    major_radius: float
    minor_radius: float
    axis: str = "z"
    formula: str = "exact"

    GRADIENT_FLOOR: ClassVar[float] = 1e-12

    def distance(self, children: tuple[SDF, ...] = ()) -> SDF:
        r1, r2 = self.major_radius, self.minor_radius
        cx, cy, cz = self.center
        floor = self.GRADIENT_FLOOR

        split = axes.split(self.axis)

        if self.formula == "exact":

            def torus(x: float, y: float, z: float) -> float:
                a, b, h = split(x - cx, y - cy, z - cz)
                ring = sqrt(a * a + b * b) - r1
                return sqrt(ring * ring + h * h) - r2

            return torus

        def implicit_torus(x: float, y: float, z: float) -> float:
            a, b, h = split(x - cx, y - cy, z - cz)
            ring = sqrt(a * a + b * b) - r1
            f = ring * ring + h * h - r2 * r2  # the seed's formula
            grad = 2.0 * sqrt(ring * ring + h * h)  # |grad f| = 2 s
            return f / (grad if grad > floor else floor)

        return implicit_torus

    GLSL_EXACT: ClassVar[str] = """
real sd_torus(vec3r q, real r1, real r2) {  // q: (across, across, along the axis)
    real ring = length(q.xy) - r1;
    return sqrt(ring * ring + q.z * q.z) - r2;
}
"""
    GLSL_IMPLICIT: ClassVar[str] = """
real sd_torus_implicit(vec3r q, real r1, real r2) {
    real ring = length(q.xy) - r1;
    real f = ring * ring + q.z * q.z - r2 * r2;
    real grad = 2.0 * sqrt(ring * ring + q.z * q.z);
    return f / max(grad, real(1e-12));
}
"""

    def glsl_helpers(self, lit) -> tuple[Helper, ...]:
        if self.formula == "exact":
            return (Helper("torus", self.GLSL_EXACT),)
        return (Helper("torus_implicit", self.GLSL_IMPLICIT),)

    def glsl(self, p: str, lit) -> str:
        name = "sd_torus" if self.formula == "exact" else "sd_torus_implicit"
        q = f"({p} - {lit.vec(self.center)}).{axes.swizzle(self.axis)}"
        return f"{name}({q}, {lit.num(self.major_radius)}, {lit.num(self.minor_radius)})"

    EXAMPLES: ClassVar = (
        {"center": [0.0, 0.0, 0.0], "major_radius": 0.9, "minor_radius": 0.25, "axis": "y"},
        {"center": [0.1, 0.0, 0.2], "major_radius": 0.8, "minor_radius": 0.3, "axis": "x", "formula": "implicit"},
    )

    def spans(self, o, d, children, obj):
        from .spans import torus_spans

        return torus_spans(self, o, d, obj)

    def bounds(self, children=()):
        reach, tube = self.major_radius + self.minor_radius, self.minor_radius
        half = tuple(tube if axis == self.axis else reach for axis in "xyz")
        return (tuple(c - h for c, h in zip(self.center, half, strict=True)),
                tuple(c + h for c, h in zip(self.center, half, strict=True)))

    def exact(self, children=()):
        return self.formula == "exact"  # f / |grad f| is a bound, and may dip below its box's distance

    def lipschitz(self, children=()) -> float:
        """1 for the exact formula; the implicit one has none: (s^2 - r2^2) / (2 s) falls without
        limit near the core circle (s -> 0), though outside its slope (1 + r2^2 / s^2) / 2 is at most 1."""
        return 1.0 if self.formula == "exact" else inf

    def volume(self) -> float:
        return 2.0 * pi * pi * self.major_radius * self.minor_radius ** 2

    def slack(self, children=()) -> float:
        """2 for the implicit formula: outside, (s^2 - r2^2) / (2 s) = (s - r2) (s + r2) / (2 s)
        is at least (s - r2) / 2, half the exact distance."""
        return 1.0 if self.formula == "exact" else 2.0

    def mesh(self, ctx, children=()):
        """A circle of radius r2 at distance r1, revolved about the axis (the same surface
        for both formulas)."""
        m3d = ctx.m3d
        outer = self.major_radius + self.minor_radius
        tube = m3d.CrossSection.circle(self.minor_radius, ctx.segments(2.0 * self.minor_radius))  # half each
        ring = tube.translate((self.major_radius, 0.0)).revolve(ctx.segments(2.0 * outer))
        return ring.transform(axes.matrix(self.axis)).translate(self.center)
