"""Lesson 6, part 2: operators that change one shape.

Each takes exactly one child.  Two kinds:

* on the distance:  ``round`` (d - r: the surface pushed out by r, its edges rounded) and
  ``onion`` (|d| - t: a shell of thickness 2t around the surface);
* on the point (the child is evaluated somewhere else):  ``mirror`` (fold p across axis
  planes), ``elongate`` (stretch the child along the axes), ``repeat`` (the child on a
  grid: the nearest of its copies), ``twist`` and ``bend`` (turn the point about an axis by
  an angle that grows along the shape).

A distance-preserving map keeps an exact child exact.  ``twist`` and ``bend`` are not
distance-preserving: they stretch space by up to L, their Lipschitz constant, so the
child's value there can be L times the true distance, and a march that steps by it
overshoots.  Dividing by L makes it a bound again (see Turn).  ``repeat`` is exact only if
it finds the nearest copy, which is not always the one in the point's own cell (see Repeat).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from math import cos, floor, prod, radians, sin, sqrt
from typing import ClassVar

from . import axes
from .nodes import CHILDREN, SDF, Bounds, Helper, MeshError, Node, register, slack_of
from .schema import KeyPathError, number, positive, vec3
from .shapes import Cylinder

EXAMPLE_CHILD = {"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.5, 0.3, 0.4]}


@dataclass(frozen=True, kw_only=True)
class Unary(Node):
    """An operator on one child; the material is the child's."""

    ARITY: ClassVar = (1, 1)

    def sample(self, children: tuple, material: int):
        """The distance closure, fed with the child's distance; the material the child gave there."""
        child = children[0]
        seen = [0]

        def child_distance(x: float, y: float, z: float) -> float:
            d, seen[0] = child(x, y, z)
            return d

        f = self.distance((child_distance,))

        def sample(x: float, y: float, z: float) -> tuple[float, int]:
            return f(x, y, z), seen[0]

        return sample

    # --- the GLSL face: statements making the point q, the child at q is d, then an expression
    def glsl_point(self, p: str, lit) -> tuple[str, str]:
        """(statements making the point the child is evaluated at, its name)."""
        return "", p

    def glsl_after(self, p: str, lit) -> str:
        """The result, as an expression of the child's distance ``d`` and of ``p``: the point
        in this node's own frame, the name ``glsl_body`` was given (not the child's point)."""
        return "d"

    def glsl_body(self, p: str, children: list[str], lit) -> str:
        prelude, q = self.glsl_point(p, lit)
        return f"{prelude}    real d = {children[0]}({q});\n    return {self.glsl_after(p, lit)};\n"

    def glsl_sample_body(self, p: str, children: list[str], material: str, lit) -> str:
        prelude, q = self.glsl_point(p, lit)
        return (f"{prelude}    vec2r s = {children[0]}({q});\n    real d = s.x;\n"
                f"    return vec2r({self.glsl_after(p, lit)}, s.y);\n")

    MESHED_BY_LEVEL_SET: ClassVar[bool] = False
    """Whether the mesh face is ``level_set_mesh``: its grid is then checked before any mesh."""

    def thinnest(self) -> tuple | None:
        """(key, width[, what]): a wall (or a ``what``, the child) of that width that a grid
        coarser than it would lose; None: nothing thinner than the child."""
        return None

    def check_mesh(self, ctx) -> None:
        from .cull import own_box

        box = own_box(self) if self.MESHED_BY_LEVEL_SET else None
        if box is not None:  # a wall too thin, or a grid past the limit: before any mesh is built
            margin = ctx.margin()
            bounds = tuple(v - margin for v in box[0]) + tuple(v + margin for v in box[1])
            thinnest = self.thinnest()
            self.check_thin(ctx, bounds, thinnest)
            if thinnest is not None and thinnest[1] < ctx.finest_edge(bounds):
                from .limits import MESH_GRID

                key, wall, *what = thinnest
                raise MeshError(f"its {key} stretches a {what[0] if what else 'wall'} {wall:.3g} across over a box "
                                f"{max(bounds[k + 3] - bounds[k] for k in range(3)):.3g} wide: a level-set grid fine "
                                f"enough for it would need more than {MESH_GRID.advice()} (the marcher draws it as it "
                                f"is; the mesh needs a smaller {key})")
            ctx.check_level_set(self, bounds)

    def check_thin(self, ctx, bounds: tuple[float, ...], thinnest: tuple | None) -> None:
        """Refuse a wall (or child) thinner than the level set's grid: the grid would miss it (an
        empty mesh, or manifold3d's crash)."""
        edge = ctx.grid_edge(bounds)
        if thinnest is not None and thinnest[1] < edge:
            key, wall, *what = thinnest
            if what:  # the child itself, small against what the key makes of it
                problem = f"its {key} stretches a {what[0]} {wall:.3g} across"
            else:
                problem = f"its {key} makes a wall {wall:.3g} thick"
            raise MeshError(f"{problem}, thinner than the mesh's level-set grid ({edge:.3g} here: 4 x the "
                            "tolerance), which would lose it (the marcher draws it as it is; the mesh needs a finer "
                            f"--tolerance, a smaller {key} or a larger {what[0] if what else 'wall'})")

    def level_set_mesh(self, ctx, children: list, pad: float, thinnest: tuple | None = None):
        """A mesh of the zero set, sampled in the node's own ``bounds`` box (which holds the whole
        solid, the slack of a bound included), or, where it has none (a plane below), in the
        child's mesh box padded by ``pad``.  ``thinnest`` (key, width[, what]): a wall (or a
        ``what``, the child) of that width, which a grid coarser than it would miss (an empty
        mesh, or manifold3d's crash), so it is refused first."""
        from .cull import own_box

        box = own_box(self)
        if box is None:
            lo, hi = children[0].bounding_box()[:3], children[0].bounding_box()[3:]
            box = tuple(v - pad for v in lo), tuple(v + pad for v in hi)
        margin = ctx.margin()
        bounds = tuple(v - margin for v in box[0]) + tuple(v + margin for v in box[1])
        self.check_thin(ctx, bounds, thinnest)
        plain = replace(self, scale=1.0, rotate=(0.0, 0.0, 0.0), translate=(0.0, 0.0, 0.0))
        return ctx.level_set(plain, bounds)

    def grown(self, box: Bounds, amount: float) -> Bounds:
        """The child's ``box`` grown on every side by ``amount`` times the child's slack: it holds
        the child's solid {d <= amount} (None where the child has no box or no known slack)."""
        g = slack_of(self.children[0])
        if box is None or g is None:
            return None
        return tuple(v - g * amount for v in box[0]), tuple(v + g * amount for v in box[1])

    def slack(self, children: list[float | None]) -> float | None:
        """The child's: each one-child operator keeps it (round and onion grow the box by their
        amount times it; mirror, elongate and repeat move the box as they move the child)."""
        return children[0]


def axis_list(value, path: str) -> tuple[str, ...]:
    """A non-empty list of distinct axes, "x", "y" or "z"."""
    if not isinstance(value, list) or not value or len(set(map(str, value))) != len(value) or any(
            v not in ("x", "y", "z") for v in value):
        raise KeyPathError(path, 'a list of distinct axes, each "x", "y" or "z" (at least one)', value)
    return tuple(value)


def non_negative_vec3(value, path: str) -> tuple[float, float, float]:
    v = vec3(value, path)
    for k, c in enumerate(v):
        if c < 0.0:
            raise KeyPathError(f"{path}[{k}]", "a number >= 0", c)
    return v


def turn_rate(value, path: str) -> float:
    x = number(value, path)
    if x == 0.0:
        raise KeyPathError(path, "a rate other than 0, in degrees per unit length (0 turns nothing)", value)
    return x


def stretch_vec3(value, path: str) -> tuple[float, float, float]:
    """Three numbers >= 0, not all 0 (0 on an axis: no stretch along it)."""
    h = non_negative_vec3(value, path)
    if not any(h):
        raise KeyPathError(path, "an elongation other than 0 on at least one axis (0 on an axis: none along it)",
                           list(h))
    return h


# --- on the distance ---------------------------------------------------------------------

@register
@dataclass(frozen=True, kw_only=True)
class Round(Unary):
    """Round:  SDF(p) = d(p) - r.  The surface moves out by r and its edges become round.
    Exact outside where the child is exact (the distance to the offset surface); a bound inside."""

    MESHED_BY_LEVEL_SET: ClassVar[bool] = True
    type_name: ClassVar[str] = "round"
    DOC: ClassVar = ('`radius` (> 0)',
                     '`d - r`: the surface pushed out by r, edges rounded',
                     'exact outside, for an exact child')
    KEYS: ClassVar = {"children": CHILDREN, "radius": positive}
    EXAMPLES: ClassVar = ({"radius": 0.12, "children": [EXAMPLE_CHILD]},)
    radius: float

    def distance(self, children: tuple[SDF, ...]) -> SDF:
        f, r = children[0], self.radius
        return lambda x, y, z: f(x, y, z) - r

    def glsl_after(self, p: str, lit) -> str:
        return f"d - {lit.num(self.radius)}"

    def bounds(self, children: list[Bounds]) -> Bounds:
        return self.grown(children[0], self.radius)

    def exact(self, children: list[bool]) -> bool:
        return children[0]

    def mesh_uses_children(self) -> bool:
        from .cull import own_box

        return own_box(self) is None

    def mesh(self, ctx, children: list):
        return self.level_set_mesh(ctx, children, self.radius)


@register
@dataclass(frozen=True, kw_only=True)
class Onion(Unary):
    """Onion:  SDF(p) = |d(p)| - t.  A hollow shell reaching t to either side of the surface.
    Exact outside the shell where the child is exact."""

    MESHED_BY_LEVEL_SET: ClassVar[bool] = True
    type_name: ClassVar[str] = "onion"
    DOC: ClassVar = ('`thickness` (> 0)',
                     '`|d| - t`: a hollow shell reaching t to either side',
                     'exact outside the shell, for an exact child')
    KEYS: ClassVar = {"children": CHILDREN, "thickness": positive}
    EXAMPLES: ClassVar = ({"thickness": 0.05, "children": [
        {"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.7}]},)
    thickness: float

    def distance(self, children: tuple[SDF, ...]) -> SDF:
        f, t = children[0], self.thickness
        return lambda x, y, z: abs(f(x, y, z)) - t

    def glsl_after(self, p: str, lit) -> str:
        return f"abs(d) - {lit.num(self.thickness)}"

    def bounds(self, children: list[Bounds]) -> Bounds:
        return self.grown(children[0], self.thickness)

    def exact(self, children: list[bool]) -> bool:
        return children[0]  # outside the shell: | |d| - t | is the distance to it

    def mesh_uses_children(self) -> bool:
        from .cull import own_box

        return own_box(self) is None

    def mesh(self, ctx, children: list):
        return self.level_set_mesh(ctx, children, self.thickness, thinnest=self.thinnest())

    def thinnest(self) -> tuple:
        return ("thickness", 2.0 * self.thickness)


# --- on the point ------------------------------------------------------------------------

@register
@dataclass(frozen=True, kw_only=True)
class Mirror(Unary):
    """Mirror across the planes x = 0, y = 0 or z = 0 (``axes``):  SDF(p) = d(|x|, y, z) (and so
    on for each axis).  The child's half on the positive side, reflected onto the other.
    Exact where the child is exact and lies on the positive side or is symmetric; a bound
    otherwise (the cut-off half may be nearer than the kept one)."""

    type_name: ClassVar[str] = "mirror"
    DOC: ClassVar = ('`axes` (a list of distinct `"x"`, `"y"`, `"z"`)',
                     'the child at `(|x|, y, z)`: its positive half, reflected',
                     'exact for an exact child on the positive side (or symmetric); a bound otherwise')
    KEYS: ClassVar = {"children": CHILDREN, "axes": axis_list}
    EXAMPLES: ClassVar = ({"axes": ["x"], "children": [
        {"type": "sphere", "center": [0.45, 0.1, 0.0], "radius": 0.35}]},
        {"axes": ["x", "z"], "children": [{"type": "box", "center": [0.4, 0.0, 0.35], "half_size": [0.2, 0.4, 0.2]}]})
    axes: tuple[str, ...]

    def distance(self, children: tuple[SDF, ...]) -> SDF:
        f = children[0]
        fx, fy, fz = ("x" in self.axes), ("y" in self.axes), ("z" in self.axes)

        def mirrored(x: float, y: float, z: float) -> float:
            return f(abs(x) if fx else x, abs(y) if fy else y, abs(z) if fz else z)

        return mirrored

    def glsl_point(self, p: str, lit) -> tuple[str, str]:
        folded = ", ".join(f"abs({p}.{a})" if a in self.axes else f"{p}.{a}" for a in "xyz")
        return f"    vec3r op_q = vec3r({folded});\n", "op_q"

    def bounds(self, children: list[Bounds]) -> Bounds:
        box = children[0]
        if box is None:
            return None
        lo, hi = list(box[0]), list(box[1])
        for k, a in enumerate("xyz"):
            if a in self.axes:
                reach = max(hi[k], 0.0)
                lo[k], hi[k] = -reach, reach
        return tuple(lo), tuple(hi)

    def bounded_below(self, children: list[bool]) -> bool:
        return children[0]

    def mesh(self, ctx, children: list):
        """Per axis: the child cut at the plane, its positive half and that half's reflection."""
        solid = children[0]
        for a in self.axes:
            n = tuple(1.0 if b == a else 0.0 for b in "xyz")
            half = solid.trim_by_plane(n, 0.0)
            solid = half + half.mirror(n)
        return solid


@register
@dataclass(frozen=True, kw_only=True)
class Elongate(Unary):
    """Elongate by h (per axis):  q = p - clamp(p, -h, h),  SDF(p) = d(q).  The child is cut
    at the planes through its origin and its halves moved apart by 2h, the gap filled by
    the cut's prism.  Exact outside where the child is exact; inside, a bound."""

    MESHED_BY_LEVEL_SET: ClassVar[bool] = True
    type_name: ClassVar[str] = "elongate"
    DOC: ClassVar = ('`h` (three numbers >= 0, not all 0)',
                     "the child at `p - clamp(p, -h, h)`: cut at the origin's planes, pulled apart by 2h",
                     'exact outside, for an exact child')
    KEYS: ClassVar = {"children": CHILDREN, "h": stretch_vec3}
    EXAMPLES: ClassVar = ({"h": [0.3, 0.0, 0.15], "children": [
        {"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.4}]},)
    h: tuple[float, float, float]

    def distance(self, children: tuple[SDF, ...]) -> SDF:
        f = children[0]
        hx, hy, hz = self.h

        def elongated(x: float, y: float, z: float) -> float:
            qx = x - hx if x > hx else (x + hx if x < -hx else 0.0)  # p - clamp(p, -h, h)
            qy = y - hy if y > hy else (y + hy if y < -hy else 0.0)
            qz = z - hz if z > hz else (z + hz if z < -hz else 0.0)
            return f(qx, qy, qz)

        return elongated

    def glsl_point(self, p: str, lit) -> tuple[str, str]:
        h = lit.vec(self.h)
        return f"    vec3r op_q = {p} - clamp({p}, -{h}, {h});\n", "op_q"

    def bounds(self, children: list[Bounds]) -> Bounds:
        box = children[0]
        if box is None:
            return None
        return (tuple(v - e for v, e in zip(box[0], self.h, strict=True)),
                tuple(v + e for v, e in zip(box[1], self.h, strict=True)))

    def exact(self, children: list[bool]) -> bool:
        return children[0]

    def bounded_below(self, children: list[bool]) -> bool:
        return False  # inside, only a bound: culling has never been shown safe with it

    def mesh(self, ctx, children: list):
        box = children[0].bounding_box()
        across = min(box[3] - box[0], box[4] - box[1], box[5] - box[2])
        return self.level_set_mesh(ctx, children, max(self.h), thinnest=("h", across, "child"))

    def thinnest(self) -> tuple | None:
        """The child across its narrowest side (its box: its mesh is not built yet)."""
        from .cull import placed_box

        box = placed_box(self.children[0])[0]
        if box is None:
            return None
        return ("h", min(box[1][k] - box[0][k] for k in range(3)), "child")




@dataclass(frozen=True, kw_only=True)
class Turn(Unary):
    """Twist and bend: the point turned about ``axis`` by an angle that grows along the shape.

    A turn keeps a point's radius rho about the axis, and stretches lengths near radius rho
    by at most L(rho) (below, growing with rho).  The nearest surface point lies within the
    child's largest radius rho_max (from its bounds), and the segment from p to it within
    radius max(rho(p), rho_max) (a cylinder is convex), so

        SDF(p) = max( d(turned p) / L(max(rho(p), rho_max)),  distance to C )

    is a bound: never more than the true distance.  C, the cylinder of radius rho_max around
    the child's extent along the axis, holds the whole shape, so its distance is a bound
    too; it takes the long steps far away, where L is large.

    ``divide`` False (not a scene key) leaves out the division by L, for the tests and the
    stress case that show the overshoot it prevents."""

    KEYS: ClassVar = {"children": CHILDREN, "axis": axes.AXIS, "rate": turn_rate}
    rate: float
    axis: str = "y"
    divide: bool = True

    def check(self, path: str) -> None:
        from .cull import placed_box

        if placed_box(self.children[0])[0] is None:
            raise KeyPathError(f"{path}.children[0]", f"a bounded node ({self.type_name}'s bound is derived from "
                                                      "the child's radius about the axis)", self.children[0].type_name)

    def reach(self, box: Bounds = None) -> tuple[float, float, float]:
        """(rho_max, lowest and highest coordinate along the axis) of the child's bounds
        (``box``, where the caller has it: computing it again at every level of a chain of
        turns took time 2^depth)."""
        from .cull import placed_box
        lo, hi = box if box is not None else placed_box(self.children[0])[0]
        split = axes.split(self.axis)
        corners = [split(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        rho = max(sqrt(a * a + b * b) for a, b, _ in corners)
        return rho, min(c[2] for c in corners), max(c[2] for c in corners)

    def stretch(self, rho: float) -> float:
        """L(rho): the largest stretch of the turn within radius rho of the axis."""
        raise NotImplementedError

    def turn_stretch(self) -> float:
        """L(rho_max): the stretch within the child's cylinder."""
        return self.stretch(self.reach()[0])

    def region(self, box: Bounds = None) -> Cylinder:
        rho, low, high = self.reach(box)
        centre = tuple(0.5 * (low + high) if a == self.axis else 0.0 for a in "xyz")
        return Cylinder(center=centre, axis=self.axis, radius=rho, half_height=max(0.5 * (high - low), 1e-12))

    ANGLE_OF: ClassVar[int] = 2
    """Which of (across, across, along) the angle grows with: along (twist), the first across (bend)."""

    def turned(self):
        """(across, across, along) -> the child's point: the across pair turned by k times the
        ANGLE_OF coordinate, back to x, y, z."""
        back, k, which = axes.assemble(self.axis), radians(self.rate), self.ANGLE_OF

        def turn(w: tuple[float, float, float]) -> tuple[float, float, float]:
            c, s = cos(k * w[which]), sin(k * w[which])
            return back(c * w[0] - s * w[1], s * w[0] + c * w[1], w[2])

        return turn

    def glsl_turn(self, p: str, lit) -> str:
        """The turned point op_q.  Float takes GLSL's own sin and cos (float's precision, and
        llvmpipe draws workshop's twist 18% faster so); double has none, and calls SIN_COS."""
        k, angle = lit.num(radians(self.rate)), f"op_w.{'xyz'[self.ANGLE_OF]}"
        turn = (f"sin_cos({k} * {angle}, op_s, op_c);" if lit.double else
                f"op_s = sin({k} * {angle});\n    op_c = cos({k} * {angle});")
        return (f"    vec3r op_w = {p}.{axes.swizzle(self.axis)};\n"
                f"    real op_s, op_c;\n    {turn}\n"
                f"    vec3r op_q = vec3r(op_c * op_w.x - op_s * op_w.y, op_s * op_w.x + op_c * op_w.y, op_w.z)"
                f".{axes.inverse_swizzle(self.axis)};\n")

    def distance(self, children: tuple[SDF, ...], stretch: Callable[[float], float] | None = None) -> SDF:
        """``stretch``: L(rho) in place of the node's own (lesson 6's check puts the learner's there)."""
        f, turn, region, split = children[0], self.turned(), self.region().distance(), axes.split(self.axis)
        rho_max, divide = self.reach()[0], self.divide
        inside = self.stretch(rho_max) if stretch is None else None  # L(rho_max), the same at every point inside
        stretch = stretch or self.stretch

        def turned(x: float, y: float, z: float) -> float:
            w = split(x, y, z)
            value = f(*turn(w))
            if divide:
                rho = sqrt(w[0] * w[0] + w[1] * w[1])
                value /= stretch(rho) if rho > rho_max else (inside if inside is not None else stretch(rho_max))
            outside = region(x, y, z)
            return value if value > outside else outside

        return turned

    def glsl_helpers(self, lit) -> tuple[Helper, ...]:
        return (Cylinder.helper(),) + ((SIN_COS,) if lit.double else ())  # the region's cylinder; sin and cos

    def glsl_region(self, p: str, lit) -> str:
        return self.region().glsl(p, lit)

    def glsl_stretch(self, rho: str, lit) -> str:
        raise NotImplementedError

    def glsl_divided(self, value: str, lit) -> str:
        if not self.divide:
            return value
        rho_max = lit.num(self.reach()[0])
        return f"{value} / {self.glsl_stretch(f'max(length(op_w.xy), {rho_max})', lit)}"

    def glsl_body(self, p: str, children: list[str], lit) -> str:
        return (f"{self.glsl_turn(p, lit)}    real op_d = {self.glsl_divided(f'{children[0]}(op_q)', lit)};\n"
                f"    return max(op_d, {self.glsl_region(p, lit)});\n")

    def glsl_sample_body(self, p: str, children: list[str], material: str, lit) -> str:
        return (f"{self.glsl_turn(p, lit)}    vec2r op_s2 = {children[0]}(op_q);\n"
                f"    return vec2r(max({self.glsl_divided('op_s2.x', lit)}, {self.glsl_region(p, lit)}), op_s2.y);\n")

    def bounds(self, children: list[Bounds]) -> Bounds:
        return self.region(children[0]).bounds()

    KEEPS_VOLUME: ClassVar[bool] = False
    """A twist turns each slice across its axis rigidly (its Jacobian's determinant is 1), so
    it keeps the child's volume; a bend's angle grows across the plane it turns, and does not."""

    def volume(self) -> float | None:
        child = self.children[0]
        v = child.volume() if self.KEEPS_VOLUME else None
        return v * child.scale ** 3 if v is not None else None

    def bounded_below(self, children: list[bool]) -> bool:
        """True, whatever the child: the value is never below the region cylinder's signed
        distance, which is never below that of the box holding the cylinder (``bounds``)."""
        return True

    def slack(self, children: list[float | None]) -> float:
        """1, whatever the child: the value is never below the region cylinder's exact distance,
        and the cylinder lies in the box."""
        return 1.0

    def level_set_box(self, ctx) -> tuple[float, ...]:
        lo, hi = self.region().bounds()
        pad = ctx.margin()
        return tuple(v - pad for v in lo) + tuple(v + pad for v in hi)

    def check_mesh(self, ctx) -> None:
        ctx.check_level_set(self, self.level_set_box(ctx))  # before any mesh is built

    def mesh_uses_children(self) -> bool:
        return False  # a level set in its region's box

    def mesh(self, ctx, children: list):
        plain = replace(self, scale=1.0, rotate=(0.0, 0.0, 0.0), translate=(0.0, 0.0, 0.0))
        return ctx.level_set(plain, self.level_set_box(ctx))


GLSL_SIN_COS = """
void sin_cos(real x, out real s, out real c) {  // operators.Turn: GLSL has no sin or cos for double
    real k = floor(x * 0.6366197723675814 + 0.5);  // the nearest multiple of pi / 2
    real r = ((x - k * 1.5707963705062866) - k * -4.371138828673793e-08) - k * -1.7763568394002505e-15;
    real r2 = r * r;  // |r| <= pi / 4: Taylor to r^17, nested with small integer divisors (exact literals)
    real sr = r * (1.0 - r2 / 6.0 * (1.0 - r2 / 20.0 * (1.0 - r2 / 42.0 * (1.0 - r2 / 72.0 * (1.0 - r2 / 110.0
              * (1.0 - r2 / 156.0 * (1.0 - r2 / 210.0 * (1.0 - r2 / 272.0))))))));
    real cr = 1.0 - r2 / 2.0 * (1.0 - r2 / 12.0 * (1.0 - r2 / 30.0 * (1.0 - r2 / 56.0 * (1.0 - r2 / 90.0
              * (1.0 - r2 / 132.0 * (1.0 - r2 / 182.0 * (1.0 - r2 / 240.0)))))));
    real quarter = k - 4.0 * floor(k * 0.25);  // k mod 4: which quadrant
    if (quarter < 0.5) { s = sr; c = cr; }
    else if (quarter < 1.5) { s = cr; c = -sr; }
    else if (quarter < 2.5) { s = -sr; c = -cr; }
    else { s = -cr; c = sr; }
}
"""
"""sin and cos, written out: the pieces of pi / 2 are float-exact, so the literals mean the same
in float and double, and the double path matches the reference to double precision."""
SIN_COS = Helper("sin_cos", GLSL_SIN_COS)



def shear_stretch(a: float) -> float:
    """The largest stretch of the shear [[1, a], [0, 1]], its larger singular value:
    (|a| + sqrt(a^2 + 4)) / 2 (1 for a = 0; about |a| for large a).  Twist's L, a = k rho."""
    a = abs(a)
    return 0.5 * (a + sqrt(a * a + 4.0))


@register
@dataclass(frozen=True, kw_only=True)
class Twist(Turn):
    """Twist about ``axis`` by ``rate`` degrees per unit length:  the two coordinates across the
    axis turned by the angle k h, h the coordinate along it (k = rate in radians).

    Not distance-preserving: at radius rho a step dh along the axis moves the turned point by
    k rho dh sideways, a shear whose largest stretch is L(rho) = (a + sqrt(a^2 + 4)) / 2 with
    a = |k| rho.  SDF = d(q) / L (see Turn).   Bound."""

    type_name: ClassVar[str] = "twist"
    DOC: ClassVar = ('`rate` (degrees per unit length, not 0), `axis` (default `"y"`)',
                     'the coordinates across the axis turned by `rate * h`',
                     'a bound: divided by its Lipschitz constant')
    KEEPS_VOLUME: ClassVar[bool] = True
    EXAMPLES: ClassVar = ({"rate": 60.0, "children": [EXAMPLE_CHILD]},
                          {"rate": -45.0, "axis": "x", "children": [
                              {"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.6, 0.25, 0.25]}]})

    def stretch(self, rho: float) -> float:
        return shear_stretch(radians(self.rate) * rho)

    def glsl_stretch(self, rho: str, lit) -> str:
        a = f"({lit.num(abs(radians(self.rate)))} * {rho})"
        return f"(0.5 * ({a} + sqrt({a} * {a} + 4.0)))"


@register
@dataclass(frozen=True, kw_only=True)
class Bend(Turn):
    """Bend about ``axis`` by ``rate`` degrees per unit length:  the two coordinates (u, v)
    across the axis turned by the angle k u (IQ's "cheap bend" about z, for axis = "z").

    Not distance-preserving: the map's derivative is a turn times I + k (-v, u) e_u^T, whose
    stretch is at most L(rho) = 1 + |k| rho (rho = |(u, v)|).  SDF = d(q) / L (see Turn).
    Bound."""

    type_name: ClassVar[str] = "bend"
    DOC: ClassVar = ('`rate` (not 0), `axis` (default `"y"`)',
                     'the coordinates (u, v) across the axis turned by `rate * u`',
                     'a bound: divided by its Lipschitz constant')
    ANGLE_OF: ClassVar[int] = 0
    EXAMPLES: ClassVar = ({"rate": 40.0, "axis": "z", "children": [
        {"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.8, 0.15, 0.2]}]},)

    def stretch(self, rho: float) -> float:
        return 1.0 + abs(radians(self.rate)) * rho

    def glsl_stretch(self, rho: str, lit) -> str:
        return f"(1.0 + {lit.num(abs(radians(self.rate)))} * {rho})"




# --- repetition --------------------------------------------------------------------------

def period_vec3(value, path: str) -> tuple[float, float, float]:
    """Three numbers >= 0, not all 0; a non-zero one at least limits.SMALLEST_DIVISOR."""
    from .limits import SMALLEST_DIVISOR

    v = non_negative_vec3(value, path)
    if not any(v):
        raise KeyPathError(path, "a period other than 0 on at least one axis (0: no repetition on that axis)",
                           list(v))
    for k, c in enumerate(v):
        if 0.0 < c < SMALLEST_DIVISOR:
            raise KeyPathError(f"{path}[{k}]", f"0 or at least {SMALLEST_DIVISOR:g} (the shader divides by it)", c)
    return v


def limit_vec3(value, path: str) -> tuple[int, int, int]:
    """Three integers >= 0: the cells -l .. l on each axis."""
    if not isinstance(value, list) or len(value) != 3:
        raise KeyPathError(path, "an array of 3 integers >= 0 (cells -l .. l on each axis)", value)
    for k, c in enumerate(value):
        if isinstance(c, bool) or not isinstance(c, int) or c < 0 or c > 2**31 - 1:
            raise KeyPathError(f"{path}[{k}]", "an integer >= 0", c)
    return tuple(value)


def copies_in(node, ctx) -> int:
    """How many copies of its leaves a node's mesh holds: each repeat multiplies what is below
    it, the other nodes add their children's (checked before manifold3d is called, which
    aborts the process when a mesh outgrows its memory)."""
    below = sum(copies_in(child, ctx) for child in node.children) if node.children else 1
    if isinstance(node, Repeat):
        tops = node.tops(ctx)
        return below * (2 * tops[0] + 1) * (2 * tops[1] + 1) * (2 * tops[2] + 1)
    return below


@register
@dataclass(frozen=True, kw_only=True)
class Repeat(Unary):
    """Repeat the child on a grid: copies at k * period (k an integer per axis; only -l .. l
    with ``limit``; an axis with period 0 is not repeated).

    With the child inside [a, b] along an axis, the copy nearest a point x is among the cells
    k = round((x - c) / period) for c in [a, b]: from round((x - b) / period) to
    round((x - a) / period), at most (b - a) / period + 1 cells, clamped to -l .. l.  So

        SDF(p) = min over those cells of d(p - k period)

    the exact distance to the union of the copies where the child's is exact.  A child that
    fits its cell ([a, b] within half a period of its origin) needs one or two cells per
    axis; a wider one more (the loader warns), and the march stays safe either way, since
    every copy that could be nearest is evaluated."""

    type_name: ClassVar[str] = "repeat"
    DOC: ClassVar = ('`period` (three numbers >= 0, not all 0; 0: that axis is not repeated), '
                     '`limit` (optional: three integers >= 0, the cells -l .. l; absent: infinite)',
                     'copies of the child at k * period',
                     'exact where the child is: every copy that may be nearest is evaluated')
    KEYS: ClassVar = {"children": CHILDREN, "period": period_vec3, "limit": limit_vec3}
    EXAMPLES: ClassVar = ({"period": [0.8, 0.0, 0.9], "limit": [1, 0, 1], "children": [
        {"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.3}]},)
    period: tuple[float, float, float]
    limit: tuple[int, int, int] | None = None

    def check(self, path: str) -> None:
        if self.child_box() is None:
            raise KeyPathError(f"{path}.children[0]", "a bounded node (a repeat needs the child's extent to find "
                                                      "the copies that may be nearest)", self.children[0].type_name)

    def advice(self, path: str) -> list[str]:
        lo, hi = self.child_box()
        wide = [f"{'xyz'[k]}: {lo[k]:g} .. {hi[k]:g} against +-{s / 2:g}"
                for k, s in enumerate(self.period) if s > 0.0 and (lo[k] < -s / 2 or hi[k] > s / 2)]
        if not wide:
            return []
        return [f"{path}.period: the child is wider than its cell ({'; '.join(wide)}); the march evaluates "
                "every copy that may be nearest, which costs more evaluations per step"]

    def child_box(self):
        from .cull import placed_box

        return placed_box(self.children[0])[0]

    def cells(self) -> list[tuple[int, float, float, float, int]]:
        """(axis, period, a, b, limit or -1) per repeated axis, [a, b] the child's extent."""
        lo, hi = self.child_box()
        return [(k, s, lo[k], hi[k], -1 if self.limit is None else self.limit[k])
                for k, s in enumerate(self.period) if s > 0.0]

    def cells_per_axis(self) -> list[int]:
        """The most cells one evaluation visits on each repeated axis (the GLSL loops' bounds)."""
        return [int((b - a) / s) + 2 if limit < 0 else min(int((b - a) / s) + 2, 2 * limit + 1)
                for _, s, a, b, limit in self.cells()]

    def calls_per_child(self) -> float:
        return float(prod(self.cells_per_axis()))

    def distance(self, children: tuple[SDF, ...]) -> SDF:
        """The min over the cells, one repeated axis at a time: the cells an axis may need
        depend on that coordinate alone, so the min over the grid's cells is the min over
        the first axis's cells of the min over the next axis's, and so on."""
        f = children[0]
        for k, s, a, b, limit in reversed(self.cells()):
            f = _repeated_along(f, k, s, a, b, limit)
        return f

    def sample(self, children: tuple, material: int):
        """The distance closure over the child's samples, keeping the nearest copy's material."""
        child = children[0]
        best = [1e30, material]
        f = self.distance((lambda x, y, z: _remember(child(x, y, z), best),))

        def sample(x: float, y: float, z: float) -> tuple[float, int]:
            best[:] = [1e30, material]
            return f(x, y, z), best[1]

        return sample

    def glsl_body(self, p: str, children: list[str], lit) -> str:
        return self._glsl(p, children[0], lit, sample=False)

    def glsl_sample_body(self, p: str, children: list[str], material: str, lit) -> str:
        return self._glsl(p, children[0], lit, sample=True)

    def _glsl(self, p: str, child: str, lit, sample: bool) -> str:
        """Nested loops, one per repeated axis, over the cells that may be nearest (see the docstring)."""
        n = lit.num
        lines = ["    real op_best = real(1e30);\n"] + (["    real op_m = 0.0;\n"] if sample else [])
        lines.append(f"    vec3r op_q = {p};\n")
        indent = "    "
        for (k, s, a, b, limit), most in zip(self.cells(), self.cells_per_axis(), strict=True):
            axis = "xyz"[k]
            first = f"floor(({p}.{axis} - {n(b)}) / {n(s)} + 0.5)"
            last = f"floor(({p}.{axis} - {n(a)}) / {n(s)} + 0.5)"
            if limit >= 0:
                first = f"clamp({first}, {n(-limit)}, {n(limit)})"
                last = f"clamp({last}, {n(-limit)}, {n(limit)})"
            lines += [f"{indent}real op_first_{axis} = {first};\n", f"{indent}real op_last_{axis} = {last};\n",
                      f"{indent}for (int op_j_{axis} = 0; op_j_{axis} < {most}; ++op_j_{axis}) {{\n",
                      f"{indent}    real op_k_{axis} = op_first_{axis} + real(op_j_{axis});\n",
                      f"{indent}    if (op_k_{axis} > op_last_{axis}) break;\n",
                      f"{indent}    op_q.{axis} = {p}.{axis} - op_k_{axis} * {n(s)};\n"]
            indent += "    "
        if sample:
            lines += [f"{indent}vec2r op_s = {child}(op_q);\n",
                      f"{indent}if (op_s.x < op_best) {{ op_best = op_s.x; op_m = op_s.y; }}\n"]
        else:
            lines.append(f"{indent}op_best = min(op_best, {child}(op_q));\n")
        for _ in self.cells():
            indent = indent[:-4]
            lines.append(f"{indent}}}\n")
        lines.append("    return vec2r(op_best, op_m);\n" if sample else "    return op_best;\n")
        return "".join(lines)

    def bounds(self, children: list[Bounds]) -> Bounds:
        box = children[0]
        if box is None or self.limit is None:
            return None
        lo, hi = list(box[0]), list(box[1])
        for k, s in enumerate(self.period):
            lo[k] -= self.limit[k] * s
            hi[k] += self.limit[k] * s
        return tuple(lo), tuple(hi)

    def bounded_below(self, children: list[bool]) -> bool:
        return self.limit is not None and children[0]  # the min over copies, each above its box

    def exact(self, children: list[bool]) -> bool:
        return children[0]  # the min over every copy that may be nearest

    def copies(self, ctx) -> list[tuple[float, float, float]]:
        """The offsets of the copies a mesh holds: every cell of a limited repeat; for an infinite
        one, the cells within reach, |k period| <= max_distance + |camera| (all the marcher can
        see from the camera, measured generously).  At most limits.MESH_COPIES of them."""
        from .limits import MESH_COPIES

        reach = self.mesh_reach(ctx)
        tops = self.tops(ctx)
        count = (2 * tops[0] + 1) * (2 * tops[1] + 1) * (2 * tops[2] + 1)
        inner = copies_in(self.children[0], ctx)  # a repeat inside this one: its copies, copied again
        if count * inner > MESH_COPIES.value:
            if self.limit is not None:
                what, fix = "its limit", "give it a smaller limit"
            else:
                what, fix = f"an infinite repeat reaching {reach:g} from the origin", "give it a limit"
            if inner > 1:
                what += f", of a child that holds {inner:,} copies already (the repeats inside it)"
            raise MeshError(f"a repeat would need {count * inner:,} copies for {what}; a mesh holds at most "
                            f"{MESH_COPIES.value:,} ({MESH_COPIES.variable} raises it): {fix}")
        return self.offsets(tops)

    @staticmethod
    def mesh_reach(ctx) -> float:
        """How far from the origin an infinite repeat's mesh reaches: all the marcher sees."""
        return ctx.plane_half_size + sum(c * c for c in ctx.plane_centre) ** 0.5

    def tops(self, ctx) -> list[int]:
        """The largest |k| a mesh holds on each axis (0 on an axis not repeated)."""
        reach = self.mesh_reach(ctx)
        return [0 if s == 0.0 else (self.limit[k] if self.limit is not None else int(reach / s))
                for k, s in enumerate(self.period)]

    def offsets(self, tops) -> list[tuple[float, float, float]]:
        """Every k * period with |k| <= top on each axis (0 on an axis not repeated)."""
        from itertools import product

        return list(product(*[[j * s for j in range(-top, top + 1)] if s > 0.0 else [0.0]
                              for top, s in zip(tops, self.period, strict=True)]))

    def check_mesh(self, ctx) -> None:
        self.copies(ctx)

    def mesh(self, ctx, children: list):
        solid, m3d = children[0], ctx.m3d
        parts = [solid.translate(offset) for offset in self.copies(ctx)]
        return m3d.Manifold.batch_boolean(parts, m3d.OpType.Add) if len(parts) > 1 else parts[0]

    def spans(self, o, d, children, obj):
        """A limited repeat: the union of the copies' spans (the ray moved by each offset)."""
        from . import spans as analytic

        if self.limit is None:
            from .nodes import NoGroundTruth

            raise NoGroundTruth("an infinite repeat has no finite set of copies to intersect")
        child = self.children[0]
        out: list = []
        for offset in self.offsets(self.limit):
            shifted = tuple(o[k] - offset[k] for k in range(3))
            out = analytic.union(out, analytic.spans_of(child, shifted, d, obj))
        return out


def _repeated_along(f: SDF, k: int, s: float, a: float, b: float, limit: int) -> SDF:
    """Repeat.distance along axis k alone: the min of f over the copies shifted by j * s,
    j from round((h - b) / s) to round((h - a) / s), clamped to -limit .. limit (limit -1:
    no clamp), h the point's coordinate k."""

    def repeated(x: float, y: float, z: float) -> float:
        h = x if k == 0 else (y if k == 1 else z)
        first, last = floor((h - b) / s + 0.5), floor((h - a) / s + 0.5)
        if limit >= 0:
            first = -limit if first < -limit else (limit if first > limit else first)
            last = -limit if last < -limit else (limit if last > limit else last)
        if first == last:  # one cell, as at most points: the loop's numbers, without the loop
            shift = first * s
            d = f(x - shift, y, z) if k == 0 else (f(x, y - shift, z) if k == 1 else f(x, y, z - shift))
            return d if d < 1e30 else 1e30
        best = 1e30
        for j in range(first, last + 1):
            shift = j * s
            d = f(x - shift, y, z) if k == 0 else (f(x, y - shift, z) if k == 1 else f(x, y, z - shift))
            if d < best:
                best = d
        return best

    return repeated


def _remember(sample: tuple[float, int], best: list) -> float:
    """Keep the material of the smallest distance seen (Repeat.sample)."""
    if sample[0] < best[0]:
        best[0], best[1] = sample
    return sample[0]
