"""Lesson 5: union, intersection and difference.

With SDFs, constructive solid geometry is arithmetic on distances:

    union(a, b)        = min(a, b)       the points inside either
    intersection(a, b) = max(a, b)       the points inside both
    difference(a, b)   = max(a, -b)      inside a and outside b

These are exact outside the result and *bounds* inside it (and for intersection
and difference, a bound outside too): never more than the true distance, so the
march stays safe.  A node with more than two children folds them from the left.

The smooth variants (``smooth = k``) are Inigo Quilez's polynomial smooth min
with blend radius k, and smooth max(a, b) = -smin(-a, -b):

    h = max(k - |a - b|, 0) / k
    smin(a, b) = min(a, b) - h^2 k / 4

Materials: a CSG node with a ``material`` colours its whole result.  Otherwise
the surface takes the material of the child whose distance decides the value:
the nearest for union, the farthest for intersection, and for difference the
first child, or, on a cut face, the child that carved it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from . import cull
from .nodes import CHILDREN, SDF, Bounds, Helper, Node, NoGroundTruth, register, slack_of
from .schema import smooth_radius
from .sdf import Box


def union(a: float, b: float) -> float:
    return a if a < b else b


def intersection(a: float, b: float) -> float:
    return a if a > b else b


def difference(a: float, b: float) -> float:
    return a if a > -b else -b


def smooth_union(a: float, b: float, k: float) -> float:
    h = k - abs(a - b)
    h = h / k if h > 0.0 else 0.0
    return (a if a < b else b) - h * h * k * 0.25


def smooth_intersection(a: float, b: float, k: float) -> float:
    return -smooth_union(-a, -b, k)


def smooth_difference(a: float, b: float, k: float) -> float:
    return -smooth_union(-a, b, k)


SHARP = {"union": union, "intersection": intersection, "difference": difference}
"""The sharp operators on two distances (the pair closures below inline the same lines)."""

FOLD_AS_LOOP = 8
"""Children past this many are folded by a loop (see Operator._fold_loop), not by nested calls."""

def box_distance(box: cull.Box) -> SDF:
    """The exact signed distance to a culling box: sdf.Box's (so the GLSL's bound_distance is the same)."""
    centre, half = cull.centre_and_half(box)
    return Box(center=centre, half_size=half).distance()


GLSL_SMIN = """
real smin(real a, real b, real k, real quarter_over_k) {
    real h = k - abs(a - b);
    real m = min(a, b);
    if (h > 0.0) m -= h * h * quarter_over_k;
    return m;
}
"""
SMIN = Helper("smin", GLSL_SMIN)

"""smooth_union in GLSL, exactly as Operator._smooth_pair computes it."""


@dataclass(frozen=True, kw_only=True)
class Operator(Node):
    """A CSG node: ``children`` (at least two) and an optional smooth radius."""

    KEYS: ClassVar = {"children": CHILDREN, "smooth": smooth_radius}
    ARITY: ClassVar = (2, None)
    smooth: float = 0.0

    signs: ClassVar = (1.0, 1.0, 1.0)
    """op(a, b) = sr * smin(sa * a, sb * b): union (1, 1, 1), intersection (-1, -1, -1),
    difference (-1, 1, -1)."""

    def distance(self, children: tuple[SDF, ...]) -> SDF:
        """Fold the children from the left: op(op(op(a, b), c), ...)."""
        f = children[0]
        for g in children[1:FOLD_AS_LOOP]:
            f = self._smooth_pair(f, g) if self.smooth > 0.0 else self._sharp_pair(f, g)
        if len(children) <= FOLD_AS_LOOP:
            return f
        return self._fold_loop(f, children[FOLD_AS_LOOP:])

    def _fold_loop(self, first: SDF, rest: tuple[SDF, ...]) -> SDF:
        """The same fold as a loop, for many children: nested pairs would nest as many calls."""
        combine = self._combine()

        def folded(x: float, y: float, z: float) -> float:
            a = first(x, y, z)
            for g in rest:
                a = combine(a, g(x, y, z))
            return a

        return folded

    def _combine(self):
        """op(a, b) on two distances, with exactly the arithmetic of the pair closures."""
        if self.smooth == 0.0:
            return SHARP[type(self).type_name]
        sa, sb, sr = self.signs
        k = self.smooth
        quarter_over_k = 0.25 / k

        def smooth(a: float, b: float) -> float:
            a, b = sa * a, sb * b
            h = k - abs(a - b)
            m = a if a < b else b
            if h > 0.0:
                m -= h * h * quarter_over_k
            return sr * m

        return smooth

    def _smooth_pair(self, f: SDF, g: SDF) -> SDF:
        """smin, with the signs that make it smax (see ``signs`` and ``_combine``)."""
        combine = self._combine()

        def smooth_pair(x: float, y: float, z: float) -> float:
            return combine(f(x, y, z), g(x, y, z))

        return smooth_pair

    def _sharp_pair(self, f: SDF, g: SDF) -> SDF:
        raise NotImplementedError

    # --- the material rides with the distance -------------------------------------
    def sample(self, children: tuple, material: int):
        """(distance, material): the distance of ``distance``, and the material of the child
        that decides it, the first one smallest among the signed values sa * a, sb * b, ..."""
        combine = self._combine()
        sa, sb, _ = self.signs
        first, rest = children[0], children[1:]

        def sample(x: float, y: float, z: float) -> tuple[float, int]:
            d, m = first(x, y, z)
            best = sa * d
            for g in rest:
                e, n = g(x, y, z)
                if sb * e < best:
                    best, m = sb * e, n
                d = combine(d, e)
            return d, m

        return sample

    # --- the GLSL face (see glsl.py) ------------------------------------------------
    GLSL_SHARP: ClassVar[str] = ""

    def glsl(self, a: str, b: str, lit) -> str:
        """op(a, b) for two distance expressions."""
        if self.smooth > 0.0:
            sa, sb, sr = ("-" if s < 0 else "" for s in self.signs)
            k = self.smooth
            return f"{sr}smin({sa}({a}), {sb}({b}), {lit.num(k)}, {lit.num(0.25 / k)})"
        return self.GLSL_SHARP.format(a=a, b=b)

    def glsl_helpers(self, lit) -> tuple[Helper, ...]:
        return (SMIN,) if self.smooth > 0.0 else ()

    def glsl_body(self, p: str, children: list[str], lit) -> str:
        """Folded left as statements: one long nested expression compiles slowly."""
        lines = [f"    real d = {children[0]}({p});\n"]
        lines += [f"    d = {self.glsl('d', f'{child}({p})', lit)};\n" for child in children[1:]]
        return "".join(lines) + "    return d;\n"

    def glsl_sample_body(self, p: str, children: list[str], material: str, lit) -> str:
        sa, sb, _ = ("-" if s < 0 else "" for s in self.signs)
        lines = [f"    vec2r s = {children[0]}({p});\n", "    real d = s.x;\n",
                 f"    real best = {sa}s.x;\n", "    real m = s.y;\n"]
        for child in children[1:]:
            lines += [f"    s = {child}({p});\n",
                      f"    if ({sb}s.x < best) {{ best = {sb}s.x; m = s.y; }}\n",
                      f"    d = {self.glsl('d', 's.x', lit)};\n"]
        return "".join(lines) + "    return vec2r(d, m);\n"

    # --- the mesh face (see mesh.py): manifold3d booleans, or a level set when smooth
    def level_set_box(self, ctx) -> tuple[float, ...] | None:
        """Where a smooth one's level set samples: its own box, with a margin of 8 tolerances;
        None for a sharp one, or without a box (a plane below: the children's meshes say)."""
        box = cull.own_box(self) if self.smooth > 0.0 else None
        if box is None:
            return None
        pad = ctx.margin()
        return tuple(v - pad for v in box[0]) + tuple(v + pad for v in box[1])

    def check_mesh(self, ctx) -> None:
        box = self.level_set_box(ctx)
        if box is not None:  # a grid past the limit is refused before any mesh is built
            ctx.check_level_set(self, box)

    def mesh(self, ctx, children):
        if self.smooth > 0.0:  # a level set in the bounds box (or, with a plane below, the meshes')
            box = cull.own_box(self)
            if box is None:
                lo, hi = [], []
                for solid in children:
                    mesh_box = solid.bounding_box()
                    lo.append(mesh_box[:3])
                    hi.append(mesh_box[3:])
                box = (tuple(min(b[k] for b in lo) - self.smooth for k in range(3)),
                       tuple(max(b[k] for b in hi) + self.smooth for k in range(3)))
            pad = ctx.margin()
            bounds = tuple(v - pad for v in box[0]) + tuple(v + pad for v in box[1])
            return ctx.level_set(self.without_transform(), bounds)
        result = children[0]
        for solid in children[1:]:
            result = self.mesh_pair(result, solid)
        return result

    def mesh_uses_children(self) -> bool:
        return self.smooth == 0.0 or cull.own_box(self) is None

    def mesh_child_share(self) -> float:
        """A half for sharp booleans: where two surfaces cross, the rim the boolean cuts lies
        on both meshes, so their sags add up there (mesh.py)."""
        return 0.5 if self.smooth == 0.0 else 1.0

    def without_transform(self) -> Operator:
        from dataclasses import replace

        return replace(self, scale=1.0, rotate=(0.0, 0.0, 0.0), translate=(0.0, 0.0, 0.0))

    def mesh_pair(self, a, b):
        raise NotImplementedError

    # --- the analytic face (see spans.py) -------------------------------------------
    def spans(self, o, d, children: list, obj: int) -> list:
        if self.smooth > 0.0:
            raise NoGroundTruth(f"smooth {self.type_name} (smooth = {self.smooth:g}) has no exact intersection")
        from . import spans as analytic

        result = children[0]
        for part in children[1:]:
            result = self.spans_pair(analytic, result, part, obj)
        return result

    def spans_pair(self, analytic, a: list, b: list, obj: int) -> list:
        raise NotImplementedError

    # --- the bounds face: smin and smax move a surface by at most k / 4 ------------
    def bounds(self, children: list) -> Bounds:
        box = self.bounds_of(children)
        if box is None or self.smooth == 0.0:
            return box
        growth = self.smooth_growth()
        if growth is None:  # a child whose box its distance may dip far below: no box holds it
            return None
        pad = 0.25 * self.smooth * growth
        return (tuple(c - pad for c in box[0]), tuple(c + pad for c in box[1]))

    def smooth_growth(self) -> float | None:
        """What the k / 4 pad is multiplied by: 1 (smax only moves the surface inward)."""
        return 1.0

    def bounds_of(self, children: list) -> Bounds:
        raise NotImplementedError

@register
@dataclass(frozen=True, kw_only=True)
class Union(Operator):
    """min of the children (smooth: smin)."""

    type_name: ClassVar[str] = "union"
    GLSL_SHARP: ClassVar[str] = "min({a}, {b})"
    blender_boolean: ClassVar[str] = "UNION"
    EXAMPLES: ClassVar = (
        {"children": [{"type": "sphere", "center": [-0.4, 0.0, 0.0], "radius": 0.6},
                      {"type": "box", "center": [0.4, 0.0, 0.0], "half_size": [0.4, 0.5, 0.3]}]},
        {"smooth": 0.3, "children": [{"type": "sphere", "center": [-0.4, 0.0, 0.0], "radius": 0.5},
                                     {"type": "sphere", "center": [0.4, 0.0, 0.0], "radius": 0.5}]},
        {"children": [{"type": "sphere", "center": [-0.6, 0.0, 0.0], "radius": 0.4},
                      {"type": "torus", "center": [0.0, 0.0, 0.0], "major_radius": 0.5, "minor_radius": 0.15,
                       "axis": "y"},
                      {"type": "box", "center": [0.6, 0.0, 0.0], "half_size": [0.3, 0.3, 0.3]}]},
    )

    def mesh_pair(self, a, b):
        return a + b

    def spans_pair(self, analytic, a, b, obj):
        return analytic.union(a, b)

    def bounds_of(self, children):
        if any(box is None for box in children):
            return None
        return (tuple(min(b[0][k] for b in children) for k in range(3)),
                tuple(max(b[1][k] for b in children) for k in range(3)))

    def bounded_below(self, children):
        return all(children)  # min of such, and smin lies within k/4 of min: the padded box holds

    def exact(self, children):
        return self.smooth == 0.0 and all(children)  # outside every child, min of the distances

    def slack(self, children):
        return None if None in children else max(children)  # min(a, b) >= min(d_A / G_a, d_B / G_b)

    def smooth_growth(self) -> float | None:
        """The children's largest slack G: smin lies within k / 4 below min, so the solid lies
        within k / 4 of the children's solids, which lie within G k / 4 of their boxes."""
        return self.slack([slack_of(child) for child in self.children])

    # --- culling: a sharp union skips the children whose box is no nearer (cull.py)
    def distance(self, children: tuple[SDF, ...], bound=None) -> SDF:
        culling = self.cull_plan()
        if culling is None:
            if self.smooth == 0.0 and len(children) in (3, 4):
                return _union_of(*children)
            return super().distance(children)
        return cull.compile_plan(culling, children, bound or box_distance)

    def sample(self, children: tuple, material: int):
        culling = self.cull_plan()
        if culling is None:
            return super().sample(children, material)
        return cull.compile_sample_plan(culling, children, box_distance)

    def cull_plan(self):
        return None if self.smooth > 0.0 else cull.plan(self.children)

    def glsl_helpers(self, lit) -> tuple[Helper, ...]:
        return (cull.BOUND,) if self.cull_plan() is not None else super().glsl_helpers(lit)

    def glsl_body(self, p: str, children: list[str], lit) -> str:
        culling = self.cull_plan()
        if culling is None:
            return super().glsl_body(p, children, lit)
        return cull.glsl(culling, p, children, lit)

    def _sharp_pair(self, f: SDF, g: SDF) -> SDF:
        def union_pair(x: float, y: float, z: float) -> float:
            a = f(x, y, z)
            b = g(x, y, z)
            return a if a < b else b

        return union_pair



def _union_of(f: SDF, g: SDF, h: SDF, k: SDF | None = None) -> SDF:
    """min of three or four children in one closure: the pair fold's comparisons, in its order,
    without its nested calls (the top level of most lesson scenes: the march's hot path)."""
    if k is None:
        def union3(x: float, y: float, z: float) -> float:
            a = f(x, y, z)
            b = g(x, y, z)
            a = a if a < b else b
            b = h(x, y, z)
            return a if a < b else b

        return union3

    def union4(x: float, y: float, z: float) -> float:
        a = f(x, y, z)
        b = g(x, y, z)
        a = a if a < b else b
        b = h(x, y, z)
        a = a if a < b else b
        b = k(x, y, z)
        return a if a < b else b

    return union4


@register
@dataclass(frozen=True, kw_only=True)
class Intersection(Operator):
    """max of the children (smooth: smax)."""

    type_name: ClassVar[str] = "intersection"
    signs: ClassVar = (-1.0, -1.0, -1.0)
    GLSL_SHARP: ClassVar[str] = "max({a}, {b})"
    blender_boolean: ClassVar[str] = "INTERSECT"
    EXAMPLES: ClassVar = (
        {"children": [{"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.8},
                      {"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.6, 0.6, 0.6]}]},
        {"smooth": 0.2, "children": [{"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.8},
                                     {"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.6, 0.6, 0.6]}]},
    )

    def mesh_pair(self, a, b):
        return a ^ b

    def spans_pair(self, analytic, a, b, obj):
        return analytic.intersection(a, b)

    def bounds_of(self, children):
        finite = [b for b in children if b is not None]
        if not finite:
            return None
        return (tuple(max(b[0][k] for b in finite) for k in range(3)),
                tuple(min(b[1][k] for b in finite) for k in range(3)))

    def slack(self, children):
        """sqrt(n) times the largest G of the n bounded children (a child without a box is
        unbounded, and its slack unknown): per axis the distance to the boxes' intersection is
        the largest of the distances to each, so it is at most sqrt(n) times the largest, and
        max(a, b, ...) is at least each child's distance over its G."""
        known = [g for g in children if g is not None]
        return len(known) ** 0.5 * max(known) if known else None

    def _sharp_pair(self, f: SDF, g: SDF) -> SDF:
        def intersection_pair(x: float, y: float, z: float) -> float:
            a = f(x, y, z)
            b = g(x, y, z)
            return a if a > b else b

        return intersection_pair



@register
@dataclass(frozen=True, kw_only=True)
class Difference(Operator):
    """The first child minus the others: max(a, -b), folded left (smooth: smax(a, -b))."""

    type_name: ClassVar[str] = "difference"
    signs: ClassVar = (-1.0, 1.0, -1.0)
    GLSL_SHARP: ClassVar[str] = "max({a}, -({b}))"
    blender_boolean: ClassVar[str] = "DIFFERENCE"
    EXAMPLES: ClassVar = (
        {"children": [{"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.6, 0.6, 0.6]},
                      {"type": "sphere", "center": [0.3, 0.3, 0.3], "radius": 0.6}]},
        {"smooth": 0.15, "children": [{"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.6, 0.6, 0.6]},
                                      {"type": "sphere", "center": [0.3, 0.3, 0.3], "radius": 0.6}]},
    )

    def mesh_pair(self, a, b):
        return a - b

    def spans_pair(self, analytic, a, b, obj):
        return analytic.intersection(a, analytic.complement(b, obj))

    def bounds_of(self, children):
        return children[0]

    def bounded_below(self, children):
        return children[0]  # max(a, -b) >= a, and smax(a, -b) >= max(a, -b)

    def slack(self, children):
        return children[0]  # the same: max(a, -b) >= a

    def _sharp_pair(self, f: SDF, g: SDF) -> SDF:
        def difference_pair(x: float, y: float, z: float) -> float:
            a = f(x, y, z)
            b = -g(x, y, z)
            return a if a > b else b

        return difference_pair

