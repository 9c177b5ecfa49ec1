"""Half-spaces and boxes stepped along the ray: long, exact steps where a ray passes by.

Sphere tracing steps by f(p), the distance to the nearest surface in *any* direction.  A
ray that runs low over a floor toward the horizon stays close to the floor's plane, so f
stays small and every short step evaluates every object, though the floor is far away
*along the ray*.  A ray that passes beside an object is held back by it in the same way,
though it never meets it.  Along the ray, both distances are known exactly:

* a half-space's value along the ray is the straight line a + b t (a its distance at the
  sample, b = n . d), which reaches zero after a / -b when b < 0, and never when b >= 0;
* an object whose distance is never below that of its box (``Node.bounded_below``) has
  its surface in the box; grown by 2 hit on every side, the box is an interval of the ray,
  [enter, leave], or nothing (``spans``: slab tests, once per ray).  Before ``enter`` the
  ray cannot meet the object before ``enter + 1.5 hit`` (a step of 1.5 hit into the grown
  box stays hit / 2 outside the box itself, so a ray that meets the box's face head on
  lands within hit of it); after ``leave`` it never meets it again (a box is convex); in
  between, its own distance is the step.  Outside the grown box its value is at least
  2 hit, so it cannot be a hit there, and it is not evaluated;
* a convex primitive that a ray meets in closed form (``Node.along_span``: a sphere, a box)
  needs no box: the ray is within 2 hit of it on an exact interval, and meets it at an
  exact ``meet``.  A ray that meets it steps straight there and lands on its surface (and
  is evaluated from meet - hit on): where the lesson's march stops at its first sample
  within hit of the surface, a ray that enters at a grazing angle now goes on to where it
  truly meets it.  One that only passes within 2 hit is stepped as in a box; one that
  never does, a shadow ray leaving the sphere it starts on among them, never evaluates it.

So in a sharp union of the others (distance f_rest), boxed objects B and half-spaces H,
at a sample t

    f = min( f_rest,  min over B with t in [enter, leave] of f_B,  min over H of a )
    s = min( f_rest,  min over B ahead (t < enter) of enter + 1.5 hit - t (or meet - t),
             min over B with t in [enter, leave] of f_B,  min over H with b < 0 of a / -b )

and f < hit is the true SDF's hit test (but for the grazing entries above), so no surface
is passed.  A ray that meets a plane
lands on it (a = 0) instead of creeping up to it; a ray past every box that recedes from
every plane steps to infinity, a miss, at once (so it needs no escape.py).  A soft shadow's
penumbra, k f / t, needs the true f at each sample: its boxed objects are evaluated
everywhere (``stepper``'s ``everywhere``), and only its half-spaces are stepped along.
Past ``escape.MOST_BOXES`` boxed objects, their union is one boxed object, in the box
that holds them all (a slab test per object and ray would cost more than it saves).

This is a separate path from the lessons' ``march.march`` and ``light.hard_shadow`` /
``soft_shadow``, which stay the seed's loops (the exercises are graded against them, and
``lesson --check`` draws with them).  Both engines take it for the top-level objects with
the plain march, and not for the "steps" shading, whose picture is the lesson's count;
checks/cost.py counts each half-space as one evaluation, and each slab test as one.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from math import inf

from .csg import Union
from .cull import Box, enclosing, placed_box
from .escape import BOX_GROWTH, MOST_BOXES
from .march import HIT, MISS, OUT_OF_STEPS
from .nodes import SDF, Node
from .scene import Scene
from .spans import box_span
from .transform import glsl_local_ray, placed_along_span, placed_halfspace
from .vec import Vec3


@dataclass(frozen=True)
class Split:
    """A scene's top-level objects, parted: ``rest`` (the union of those that are neither
    half-spaces nor bounded below by a box, None where there are none), ``boxes``, each (its
    node, its box), and ``planes``, each (its node, its unit normal)."""

    rest: Node | None
    boxes: tuple[tuple[Node, Box], ...]
    planes: tuple[tuple[Node, Vec3], ...]

    def compiled(self, compile: Callable[[Node | None], SDF]) -> Pieces:
        return Pieces(None if self.rest is None else compile(self.rest),
                      tuple((compile(node), span_of(node, box)) for node, box in self.boxes),
                      tuple((compile(node), n) for node, n in self.planes))


AlongSpan = tuple[float, float | None, float]
"""(enter, meet, leave), as Node.along_span: where a ray is within grow of an object, and meets it."""


def span_of(node: Node, box: Box) -> Callable[[Vec3, Vec3, float], AlongSpan | None]:
    """(o, d, grow) -> where the ray is within grow of the object: its own along_span, exact,
    where it has one; else its box's (and no meet)."""
    if node.ALONG:
        return placed_along_span(node)
    lo, hi = box

    def in_box(o: Vec3, d: Vec3, grow: float) -> AlongSpan | None:
        span = box_span(o, d, lo, hi, grow)
        return None if span is None else (span[0], None, span[1])

    return in_box


@dataclass(frozen=True)
class Pieces:
    """A split, each piece compiled to its distance (a boxed one with its span_of)."""

    rest: SDF | None
    boxes: tuple[tuple[SDF, Callable[[Vec3, Vec3, float], AlongSpan | None]], ...]
    planes: tuple[tuple[SDF, Vec3], ...]


def applies(render) -> bool:
    """Whether a scene's march takes the step (with the split): the plain march, and any
    shading but "steps"."""
    return not (render.shading == "steps" or render.relaxation != 1.0 or render.enhanced_step
                or render.relative_epsilon)


def split(scene: Scene) -> Split | None:
    """The scene's split, or None where no top-level object is a half-space or boxed."""
    planes, boxes, rest = [], [], []
    for obj in scene.objects:
        halfspace = placed_halfspace(obj)
        box, bounded_below = placed_box(obj)
        if halfspace is not None:
            planes.append((obj, halfspace[0]))
        elif bounded_below:
            boxes.append((obj, box))
        else:
            rest.append(obj)
    if not planes and not boxes:
        return None
    if len(boxes) > MOST_BOXES:
        boxes = [(Union(children=tuple(node for node, _ in boxes)), enclosing([box for _, box in boxes]))]
    return Split(_union(rest), tuple(boxes), tuple(planes))


def _union(nodes: list[Node]) -> Node | None:
    return nodes[0] if len(nodes) == 1 else (Union(children=tuple(nodes)) if nodes else None)


ARRIVAL = 1.5
"""How far past a grown box's entry, in hits, the step to a boxed object goes (the module text)."""

Span = tuple[float, float, float, SDF]
"""(from where it is evaluated, where a step toward it lands, where it is left behind, the
object's distance): enter, enter + ARRIVAL hit, leave; or meet - hit, meet, leave."""


def spans(boxes: tuple, o: Vec3, d: Vec3, hit: float) -> list[Span]:
    """The boxed objects that the ray o + t d comes within 2 hit of, with where."""
    met = []
    for f, within in boxes:
        span = within(o, d, BOX_GROWTH * hit)
        if span is None:
            continue
        enter, meet, leave = span
        met.append((enter, enter + ARRIVAL * hit, leave, f) if meet is None else (meet - hit, meet, leave, f))
    return met


Stepper = Callable[[float], tuple[float, float]]
"""t -> (the scene's distance f at the ray's point o + t d, the step s)."""


def stepper(pieces: Pieces, o: Vec3, d: Vec3, hit: float, everywhere: bool = False) -> Stepper:
    """f and s of the module text along the ray o + t d, with the hit threshold ``hit``;
    ``everywhere``: every boxed object evaluated at every sample (a soft shadow's)."""
    ox, oy, oz = o
    dx, dy, dz = d
    rest = pieces.rest
    met = [(-inf, -inf, inf, f) for f, _ in pieces.boxes] if everywhere else spans(pieces.boxes, o, d, hit)
    planes = [(f, -(n[0] * dx + n[1] * dy + n[2] * dz)) for f, n in pieces.planes]  # -b: how fast it nears

    def f_and_s(t: float) -> tuple[float, float]:
        x, y, z = ox + t * dx, oy + t * dy, oz + t * dz
        f = s = inf if rest is None else rest(x, y, z)
        for enter, arrive, leave, g in met:
            if t < enter:  # ahead
                if arrive - t < s:
                    s = arrive - t
            elif t <= leave:  # within: its own distance
                v = g(x, y, z)
                if v < f:
                    f = v
                if v < s:
                    s = v
        for plane, rate in planes:
            a = plane(x, y, z)
            if a < f:
                f = a
            if rate > 0.0 and a / rate < s:
                s = a / rate
        return f, s

    return f_and_s


def march_along(pieces: Pieces, origin: Vec3, direction: Vec3, max_steps: int, epsilon: float,
                max_distance: float) -> tuple[float, int, int]:
    """march.march with the step s: (t, steps taken, HIT | MISS | OUT_OF_STEPS)."""
    step = stepper(pieces, origin, direction, epsilon)
    t = 0.0
    for count in range(1, max_steps + 1):
        f, s = step(t)
        if f < epsilon:
            return t, count, HIT
        t += s
        if t >= max_distance:
            return t, count, MISS
    return t, max_steps, OUT_OF_STEPS


def shadow_along(pieces: Pieces, p: Vec3, n: Vec3, l: Vec3, t_max: float, delta: float, max_steps: int,
                 k: float | None) -> float:
    """light.hard_shadow (k None) or light.soft_shadow (k) with the step s."""
    hit = 0.25 * delta
    step = stepper(pieces, (p[0] + delta * n[0], p[1] + delta * n[1], p[2] + delta * n[2]), l, hit,
                   everywhere=k is not None)
    t = delta
    shade = 1.0
    for _ in range(max_steps):
        if t >= t_max:
            break
        f, s = step(t)
        if f < hit:
            return 0.0
        if k is not None and k * f / t < shade:
            shade = k * f / t
        t += s
    return shade


GLSL = """
real along_sdf(vec3r p, vec3r d, real t, out real s) {  // along.stepper
    real f = REST(p);
    s = f;
BOXESPLANES    return f;
}
"""

GLSL_BOX = """    if (t < along_enter[{k}]) s = min(s, along_arrive[{k}] - t);
    else if (t <= along_leave[{k}]) {{
        real v = {name}(p);
        f = min(f, v);
        s = min(s, v);
    }}
"""

GLSL_PLANE = """    {{
        real a = {plane}(p);
        real rate = -dot({n}, d);
        f = min(f, a);
        if (rate > 0.0) s = min(s, a / rate);
    }}
"""

GLSL_EXACT = """    {{
        real enter, meet, leave;
{local}        {call}
        bool missed = enter > leave || leave < 0.0;
        along_enter[{k}] = missed ? real(1e30) : (meet >= 0.0 ? meet - hit : enter);
        along_arrive[{k}] = missed ? real(1e30) : (meet >= 0.0 ? meet : enter + {arrival} * hit);
        along_leave[{k}] = missed ? real(-1e30) : leave;
    }}
"""

GLSL_SPANS = """
real along_enter[{count}];  // along.spans, of the ray now marching: where it enters each grown box,
real along_arrive[{count}];  // 1.5 hit past that,
real along_leave[{count}];  // and where it leaves the box

void along_spans(vec3r o, vec3r d, real hit) {{  // along.spans
    vec3r grow = vec3r({growth} * hit);
{spans}}}

void along_everywhere() {{  // along.stepper's everywhere
{everywhere}}}
"""

def glsl(rest: str | None, boxes: list[tuple[str, Node, Box]], planes: list[tuple[str, Vec3]], lit) -> str:
    """``along_sdf`` for the shader, after the spans' globals and setters where there are
    boxed objects: ``rest`` (None: none), each boxed object (with its node and box) and
    each plane are names of node functions.  The helpers of the exact spans
    (``Node.ALONG``) are the caller's to write, once (``helpers``)."""
    text = "".join(GLSL_BOX.format(k=k, name=name) for k, (name, _, _) in enumerate(boxes))
    text += "".join(GLSL_PLANE.format(plane=name, n=lit.vec(n)) for name, n in planes)
    body = GLSL.replace("REST(p)", "real(1e30)" if rest is None else f"{rest}(p)").replace("BOXESPLANES", text)
    if not boxes:
        return body
    arrival = lit.num(ARRIVAL)
    setters = ""
    for k, (_, node, (lo, hi)) in enumerate(boxes):
        if node.ALONG:
            statements, o, d, inv = glsl_local_ray(node, "o", "d", lit)
            grow = f"{lit.num(BOX_GROWTH)} * hit" + (f" * {inv}" if inv else "")
            setters += GLSL_EXACT.format(k=k, local=statements, call=node.glsl_along(o, d, grow, lit), arrival=arrival)
        else:
            setters += (f"    box_span(o, d, {lit.vec(lo)} - grow, {lit.vec(hi)} + grow, along_enter[{k}], "
                        f"along_leave[{k}]);\n    along_arrive[{k}] = along_enter[{k}] + {arrival} * hit;\n")
    everywhere = "".join(f"    along_enter[{k}] = real(-1e30);\n    along_leave[{k}] = real(1e30);\n"
                         for k in range(len(boxes)))
    return GLSL_SPANS.format(count=len(boxes), growth=lit.num(BOX_GROWTH), spans=setters,
                             everywhere=everywhere) + body


def helpers(split: Split) -> list[str]:
    """The GLSL helpers of the exact spans the split's boxed objects take, each once."""
    return list(dict.fromkeys(node.ALONG for node, _ in split.boxes if node.ALONG))


def glsl_loop(template: str, ray: str, spans: str | None = None) -> str:
    """A march or shadow template of engines/glsl with the step s: its sample of scene_sdf
    along ``ray`` (d or l) becomes along_sdf's, and its step the s it returns; ``spans``,
    where the scene has boxed objects: "spans" (along_spans with the loop's hit threshold)
    or "everywhere", set before the first sample."""
    name = "dist" if ray == "d" else "d"
    sample = f"real {name} = scene_sdf(o + t * {ray});"
    if sample not in template or f"t += {name};" not in template:
        raise ValueError(f"not a plain loop over scene_sdf along {ray}")
    stepped = f"real s_along;\n        real {name} = along_sdf(o + t * {ray}, {ray}, t, s_along);"
    text = template.replace(sample, stepped)
    text = text.replace(f"t += {name};", "t += s_along;")
    if spans is not None:
        start = "    real t = 0.0;\n" if ray == "d" else "    real t = delta;\n"
        hit = "u_epsilon" if ray == "d" else "hit"
        call = f"along_spans(o, {ray}, {hit});" if spans == "spans" else "along_everywhere();"
        if start not in text:
            raise ValueError("not a loop that starts its t where along.py expects")
        text = text.replace(start, f"{start}    {call}\n", 1)
    return re.sub(r"// (march\.march|light\.\w+_shadow)", r"// along (\1)", text)
