"""Culling by bounding boxes: a sharp union skips the children that cannot be nearest.

A union's distance is min(a, b, ...).  If a child's surface lies in a box, and the
child's distance is never below the signed distance to that box (``Node.bounded_below``:
true of the exact primitives and of unions and differences of them), then wherever
the box is already at least as far as the best distance found, the child cannot lower
the minimum, and need not be evaluated.  The value is unchanged, bit for bit: culling
only skips evaluations that could not win.

The children are arranged once per union (``plan``): those without a box (a plane, a
bound that may dip below its box; or, when all have one, the first child) are evaluated
first, then the boxed ones in a small tree of boxes, split along the longest axis,
each box tested before what it holds.  A box is only tested when it holds at least
``WORTH`` primitives: a test costs about as much as a primitive, and on SIMD hardware
(llvmpipe, GPUs) skipping one or two costs more time than it saves.
Both engines follow the same plan: the reference's closures here and the shader's nested
ifs (``glsl``), and checks/cost.py counts each box test as one evaluation.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .nodes import SDF, Bounds, Helper, Node, Sample
from .transform import placed_bounds

Box = tuple[tuple[float, float, float], tuple[float, float, float]]


def placed_box(node: Node) -> tuple[Bounds, bool]:
    """(the node's box in its parent's frame, whether culling by it is exact)."""
    kids = [placed_box(child) for child in node.children]
    box = placed_bounds(node, node.bounds([k[0] for k in kids]))
    return box, box is not None and node.bounded_below([k[1] for k in kids])


def own_box(node: Node) -> Bounds:
    """The node's box in its own frame (its transform left out): where a level set samples it."""
    return node.bounds([placed_box(child)[0] for child in node.children])


def leaves(node: Node) -> int:
    return 1 if not node.children else sum(leaves(child) for child in node.children)


@dataclass(frozen=True)
class Item:
    """One child: evaluated as it is (``box`` None), or tested against its own box first."""

    index: int
    box: Box | None


@dataclass(frozen=True)
class Group:
    """Children held in one box, tested before them."""

    box: Box
    parts: tuple  # of Item | Group | a tuple of Items, evaluated one after the other


@dataclass(frozen=True)
class Plan:
    always: tuple[int, ...]
    """The children evaluated at every point, in order."""
    boxed: Item | Group | tuple


WORTH = 3
"""Primitives a box must hold to be tested first: on SIMD hardware (llvmpipe, GPUs) a test that
skips only one or two primitives costs more time than it saves (docs/PERFORMANCE.md)."""


def plan(children: tuple[Node, ...]) -> Plan | None:
    """How a sharp union of these children culls; None when culling would save nothing."""
    info = [placed_box(child) for child in children]
    boxed = [k for k, (box, exact) in enumerate(info) if exact]
    if len(boxed) == len(children):  # with nothing found yet, a first test could skip nothing
        boxed = boxed[1:]
    always = tuple(k for k in range(len(children)) if k not in boxed)

    def item(k: int) -> Item:
        return Item(k, info[k][0] if leaves(children[k]) >= WORTH else None)

    def build(ks: list[int]) -> Item | Group | tuple:
        if len(ks) == 1:
            return item(ks[0])
        if sum(leaves(children[k]) for k in ks) < WORTH:  # too few to be worth a test: one after the other
            return tuple(item(k) for k in ks)
        box = enclosing([info[k][0] for k in ks])
        axis = max(range(3), key=lambda a: box[1][a] - box[0][a])
        ks = sorted(ks, key=lambda k: info[k][0][0][axis] + info[k][0][1][axis])
        half = len(ks) // 2
        return Group(box, (build(ks[:half]), build(ks[half:])))

    if sum(leaves(children[k]) for k in boxed) < WORTH:
        return None
    return Plan(always, build(boxed))


def enclosing(boxes: list[Box]) -> Box:
    return (tuple(min(b[0][a] for b in boxes) for a in range(3)), tuple(max(b[1][a] for b in boxes) for a in range(3)))


def centre_and_half(box: Box) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The box as sdf.Box's centre and half-sizes (both engines test the same box)."""
    lo, hi = box
    return tuple(0.5 * (lo[a] + hi[a]) for a in range(3)), tuple(0.5 * (hi[a] - lo[a]) for a in range(3))


# --- the reference: closures ------------------------------------------------------------

Step = Callable[[float, float, float, float], float]
"""step(x, y, z, d) -> the smaller of d and what it holds (skipped where its box is not nearer)."""


def compile_plan(p: Plan, children: tuple[SDF, ...], bound: Callable[[Box], SDF]) -> SDF:
    always = [children[k] for k in p.always]
    held = _step(p.boxed, children, bound)

    def union(x: float, y: float, z: float) -> float:
        d = 1e30
        for f in always:
            e = f(x, y, z)
            if e < d:
                d = e
        return held(x, y, z, d)

    return union


def _step(part, children: tuple[SDF, ...], bound: Callable[[Box], SDF]) -> Step:
    if isinstance(part, tuple):  # one after the other
        return _in_turn([_step(q, children, bound) for q in part])
    if isinstance(part, Item):
        f = children[part.index]
        if part.box is None:
            def plain(x: float, y: float, z: float, d: float) -> float:
                e = f(x, y, z)
                return e if e < d else d

            return plain
        test = bound(part.box)

        def boxed(x: float, y: float, z: float, d: float) -> float:
            if test(x, y, z) >= d:
                return d
            e = f(x, y, z)
            return e if e < d else d

        return boxed
    test = bound(part.box)
    first, second = (_step(q, children, bound) for q in part.parts)

    def group(x: float, y: float, z: float, d: float) -> float:
        if test(x, y, z) >= d:
            return d
        return second(x, y, z, first(x, y, z, d))

    return group


def _in_turn(steps: list) -> Callable:
    """Steps one after the other, each given what the one before returned (a Step's d, a
    SampleStep's best)."""

    def sequence(x: float, y: float, z: float, carried):
        for step in steps:
            carried = step(x, y, z, carried)
        return carried

    return sequence


# --- the material: the same plan, where a ray hit -------------------------------------------
# Union.sample's rule: the distance is the min, the material that of the first child (in the
# children's order) whose distance is that min.  On the plan, the children come in another
# order, so a tie goes to the lower index; and a box lets its children in on a tie, and a little
# past it (the rounded box distance may exceed a child's own by an ulp or so), so a child left
# out is strictly farther and could not have won.  The same material, where the lookup
# evaluated every child.  Not counted (checks/cost.py).  The reference's alone: in the shader
# (llvmpipe) the culled lookup cost as much as the plain one, so the shader evaluates them all.

TIE_SLACK = 1e-9
"""How far past the best distance, relative to 1 + |d|, a box still lets its children in for the
material lookup: double's rounding, with room to spare."""


def nearer(box: float, d: float) -> bool:
    """Whether a box at distance ``box`` may hold a child as near as ``d``, a tie included."""
    return box <= d + TIE_SLACK * (1.0 + abs(d))


Best = tuple[float, int, int]
"""(the smallest distance so far, its material, the index of the child that gave it)."""

SampleStep = Callable[[float, float, float, Best], Best]


def compile_sample_plan(p: Plan, children: tuple[Sample, ...], bound: Callable[[Box], SDF]) -> Sample:
    always = _in_turn([_sample_step(Item(k, None), children, bound) for k in p.always])
    held = _sample_step(p.boxed, children, bound)
    nothing: Best = (1e30, 0, len(children))

    def union(x: float, y: float, z: float) -> tuple[float, int]:
        d, m, _ = held(x, y, z, always(x, y, z, nothing))
        return d, m

    return union


def _sample_step(part, children: tuple[Sample, ...], bound: Callable[[Box], SDF]) -> SampleStep:
    if isinstance(part, tuple):
        return _in_turn([_sample_step(q, children, bound) for q in part])
    if isinstance(part, Item):
        g, k = children[part.index], part.index

        def plain(x: float, y: float, z: float, best: Best) -> Best:
            e, m = g(x, y, z)
            return (e, m, k) if e < best[0] or (e == best[0] and k < best[2]) else best

        if part.box is None:
            return plain
        test = bound(part.box)
        return lambda x, y, z, best: plain(x, y, z, best) if nearer(test(x, y, z), best[0]) else best
    test = bound(part.box)
    first, second = (_sample_step(q, children, bound) for q in part.parts)
    return lambda x, y, z, best: second(x, y, z, first(x, y, z, best)) if nearer(test(x, y, z), best[0]) else best


# --- the shader: nested ifs ---------------------------------------------------------------

GLSL_BOUND = """
real bound_distance(vec3r p, vec3r c, vec3r b) {  // csg.box_distance: sdf.Box's formula
    vec3r q = abs(p - c) - b;
    real inside = max(max(q.x, q.y), q.z);
    return length(max(q, vec3r(0.0))) + min(inside, real(0.0));
}
"""
BOUND = Helper("bound_distance", GLSL_BOUND)



def glsl(p: Plan, point: str, children: list[str], lit) -> str:
    """The union's body: ``real d`` folded over the plan, then returned."""
    lines = ["    real d = real(1e30);\n"]
    lines += [f"    d = min(d, {children[k]}({point}));\n" for k in p.always]
    lines += _glsl_step(p.boxed, point, children, lit, "    ")
    return "".join(lines) + "    return d;\n"


def _test(box: Box, point: str, lit) -> str:
    centre, half = centre_and_half(box)
    return f"bound_distance({point}, {lit.vec(centre)}, {lit.vec(half)}) < d"


def _glsl_step(part, point: str, children: list[str], lit, indent: str) -> list[str]:
    if isinstance(part, tuple):
        return [line for q in part for line in _glsl_step(q, point, children, lit, indent)]
    if isinstance(part, Item):
        line = f"d = min(d, {children[part.index]}({point}));\n"
        if part.box is None:
            return [indent + line]
        return [f"{indent}if ({_test(part.box, point, lit)}) {line}"]
    inner = [line for q in part.parts for line in _glsl_step(q, point, children, lit, indent + "    ")]
    return [f"{indent}if ({_test(part.box, point, lit)}) {{\n", *inner, f"{indent}}}\n"]
