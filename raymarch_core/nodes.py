"""The node registry: every node type of the scene format, defined once, with all its faces.

A node type is a frozen dataclass that subclasses :class:`Node` and is decorated
with :func:`register`.  Its class answers every question any mirror asks, and
nothing outside the node classes asks which kind a node is:

=============  ======================================================================
``ARITY``      how many children it takes: (least, most); most None for no limit
``KEYS``       how the loader checks each of its keys (its fields give defaults)
``check``      its own cross-key validation (a key that depends on another)
``advice``     the warnings the loader prints for it (valid, but likely not what was meant)
``distance``   the Python face: ``f(x, y, z) -> float`` from its children's closures
``sample``     the same with the material: ``f(x, y, z) -> (distance, material)``
``glsl_body``  the GLSL face: statements ending in ``return``, from its children's
               function names (``glsl_sample_body``: the same returning (d, material));
               ``glsl_helpers``: the named helpers it calls, each written once
``spans``      the analytic face: the intervals of t where a ray is inside it, from its
               children's (or :class:`NoGroundTruth`: it has no exact intersection)
``mesh``       the mesh face: a manifold3d solid from its children's (``check_mesh``: what it
               refuses, asked of every node before any is built)
``bounds``     a conservative box around its surface, from its children's (None: unbounded)
``slack``      how far the distance may dip below the distance to that box (1: not at all,
               as ``bounded_below`` says of exact nodes; an operator that grows the box by r
               grows it by slack x r, and a level-set mesh samples that box)
``halfspace``  (n, offset) when its distance is exactly n . p + offset (escape.py), else None
``calls_per_child``  how many times one evaluation calls each child's SDF, at most (the work
               budget, budget.py): 1, but a repeat's cells
``blender_boolean``  the Blender face: the Boolean modifier operation that builds it
               from its children's meshes, or None (built as one manifold3d mesh)
``exact``      its maths, declared: whether, outside the solid, the value is the distance to
``lipschitz``  the surface (else a bound, never more), its Lipschitz constant, and its volume
``volume``     in closed form where one is known; the registry tests check each against the
               node's own distance and mesh (tests/maths.py)
``EXAMPLES``   a few node tables for the tests that walk the registry
``DOC``        its row in scenes/README.md's node tables: (keys, what, exact or bound), which
               tools/sync_excerpts.py writes there, with the lists of node names in the docs
=============  ======================================================================

Every face works in the node's own frame; the transform every node may carry (scale,
rotate, translate) is applied around it, once per face, by :mod:`raymarch_core.transform`.
The material rides with the distance: a node's own material wins over everything
below it, a primitive without one is "default", and each operator decides which
child's material a point takes along with its distance (see ``sample``).

Primitives live in :mod:`raymarch_core.sdf` (lesson 2), the CSG operators in
:mod:`raymarch_core.csg` (lesson 5).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

from .schema import Check
from .vec import Vec3

SDF = Callable[[float, float, float], float]
"""A signed distance function on bare coordinates: ``f(x, y, z) -> distance``."""

Sample = Callable[[float, float, float], tuple[float, int]]
"""A distance with its material: ``f(x, y, z) -> (distance, index into scene.materials)``."""

Bounds = tuple[Vec3, Vec3] | None
"""(lowest corner, highest corner) of a box that holds the surface, or None: unbounded."""

NODE_TYPES: dict[str, type[Node]] = {}


@dataclass(frozen=True)
class Helper:
    """A named piece of GLSL (helper functions), with the helpers it calls.  The name is what
    makes it one: two nodes that need ``cylinder`` get it written once."""

    name: str
    source: str
    needs: tuple[Helper, ...] = ()


def helper_order(helpers) -> list[Helper]:
    """Each helper once, every one after the helpers it needs, in the order first met.  One
    name with two sources is a bug in a node type, and says so."""
    done: dict[str, Helper] = {}

    def visit(helper: Helper) -> None:
        if helper.name in done:
            if done[helper.name].source != helper.source:
                raise AssertionError(f"two GLSL helpers are both named {helper.name!r}")
            return
        for need in helper.needs:
            visit(need)
        done[helper.name] = helper

    for helper in helpers:
        visit(helper)
    return list(done.values())


class MeshError(RuntimeError):
    """A node's mesh face could not build it (or refuses to): the message names the reason, and
    the mesh build (engines/mesh.py) adds the node's key path."""


class NoGroundTruth(ValueError):  # noqa: N818 - reads better at the raise site
    """A node with no exact ray intersection (smooth CSG, and node types without one)."""


def CHILDREN(value, path):  # noqa: N802 - a marker the loader recognises
    """The ``children`` key of a node with children: the loader reads these nodes itself."""
    raise AssertionError("the loader reads children")


def node_type_names() -> list[str]:
    """Every node type, primitives first (as the lessons meet them)."""
    return sorted(NODE_TYPES, key=lambda name: NODE_TYPES[name].ARITY[0] > 0)


def register(cls: type[Node]) -> type[Node]:
    """Add a node class to the registry under its ``type_name``."""
    NODE_TYPES[cls.type_name] = cls
    return cls


def unregister(name: str) -> None:
    """Remove a node type (tests register throwaway ones)."""
    NODE_TYPES.pop(name, None)


@dataclass(frozen=True, kw_only=True)
class Node:
    """What every node has: an optional material and a transform.

    The transform is applied in the format's order: ``scale`` (uniform), then
    ``rotate`` (degrees about X, then Y, then Z), then ``translate``.
    """

    type_name: ClassVar[str] = ""
    KEYS: ClassVar[dict[str, Check]] = {}
    ARITY: ClassVar[tuple[int, int | None]] = (0, 0)
    EXAMPLES: ClassVar[tuple[dict, ...]] = ()
    material: str | None = None
    scale: float = 1.0
    rotate: Vec3 = (0.0, 0.0, 0.0)
    translate: Vec3 = (0.0, 0.0, 0.0)
    children: tuple[Node, ...] = ()

    @property
    def has_transform(self) -> bool:
        return self.scale != 1.0 or self.rotate != (0.0, 0.0, 0.0) or self.translate != (0.0, 0.0, 0.0)

    def check(self, path: str) -> None:
        """Cross-key validation, after every key passed its own check; raise KeyPathError."""

    def advice(self, path: str) -> list[str]:
        """Warnings the loader prints for this node (valid, but likely not what was meant)."""
        return []

    # --- the Python faces -----------------------------------------------------------
    def distance(self, children: tuple[SDF, ...]) -> SDF:
        """This node's SDF in its own frame, from its children's."""
        raise NotImplementedError

    def sample(self, children: tuple[Sample, ...], material: int) -> Sample:
        """(distance, material) in its own frame.  A leaf shows ``material`` (its own, or the
        default); a node with children decides between theirs."""
        f = self.distance(())

        def leaf(x: float, y: float, z: float) -> tuple[float, int]:
            return f(x, y, z), material

        return leaf

    # --- the GLSL face (see glsl.py), written with the types real / vec3r / vec2r ---
    GLSL: ClassVar[str] = ""
    """The helper functions of this node type (its ``helper``, named by the type)."""

    @classmethod
    def helper(cls) -> Helper:
        return Helper(cls.type_name, cls.GLSL)

    def glsl_helpers(self, lit) -> tuple[Helper, ...]:
        """The helpers this node calls in the shader of ``lit``'s precision: each written once
        per scene, after the helpers it needs, however many nodes ask for it (engines/glsl/tree.py)."""
        return (self.helper(),) if self.GLSL else ()

    def glsl(self, p: str, lit) -> str:
        """A leaf's distance as one GLSL expression of the point expression ``p``."""
        raise NotImplementedError

    def glsl_body(self, p: str, children: list[str], lit) -> str:
        """Statements that return this node's distance at ``p``; ``children`` are the names of
        the children's ``real f(vec3r)`` functions."""
        return f"    return {self.glsl(p, lit)};\n"

    def glsl_sample_body(self, p: str, children: list[str], material: str, lit) -> str:
        """Statements that return vec2r(distance, material); ``children`` name the children's
        ``vec2r f(vec3r)`` functions, ``material`` is this leaf's index as a GLSL literal."""
        return f"    return vec2r({self.glsl(p, lit)}, {material});\n"

    # --- the step along the ray (along.py): a convex primitive that a ray meets in closed form
    ALONG: ClassVar[str] = ""
    """The GLSL helper of ``along_span`` (its ``glsl_along``); empty where the type has neither."""

    def along_span(self) -> Callable[[Vec3, Vec3, float], tuple[float, float | None, float] | None]:
        """(o, d, grow) -> in the node's own frame, exactly: (enter, meet, leave), where the ray
        o + t d is within ``grow`` of the solid (enter <= t <= leave) and where it meets it (None
        where it does not at t >= 0); None where it never comes within grow.  Only where
        ``ALONG`` is set."""
        raise NotImplementedError(f"a {self.type_name} has no along span")

    def glsl_along(self, o: str, d: str, grow: str, lit) -> str:
        """The call of ``ALONG`` that sets the GLSL variables enter, meet (-1: none) and leave
        (enter > leave: never within grow), with the ray ``o``, ``d`` in the node's frame."""
        raise NotImplementedError(f"a {self.type_name} has no along span")

    # --- the other mirrors ------------------------------------------------------------
    def spans(self, o: Vec3, d: Vec3, children: list, obj: int) -> list:
        """The intervals of t where o + t d is inside (see spans.py), from the children's."""
        raise NoGroundTruth(f"a {self.type_name} has no exact ray intersection")

    def mesh(self, ctx, children: list):
        """A manifold3d solid in the node's own frame (see mesh.py), from the children's."""
        raise NotImplementedError(f"{self.type_name} has no mesh")

    def mesh_uses_children(self) -> bool:
        """Whether the mesh face reads its children's meshes (a level set sampled in the node's
        own box does not, and mesh.build then leaves them unbuilt)."""
        return True

    def mesh_child_share(self) -> float:
        """The share of the tolerance its children's meshes are built to: 1, or less where the
        mesh face adds their errors up (a boolean's rims, mesh.py)."""
        return 1.0

    def check_mesh(self, ctx) -> None:
        """Refuse, before any mesh of the scene is built, what this node's mesh face would
        refuse or crash on (raise MeshError); most nodes can only tell once their children are built."""

    def bounds(self, children: list[Bounds]) -> Bounds:
        """A box holding the surface, in the node's own frame, from the children's."""
        return None

    def bounded_below(self, children: list[bool]) -> bool:
        """Whether the distance is never below the signed distance to the ``bounds`` box
        (``children``: the same of each child).  Then a union may skip the node wherever
        that box is no nearer than its best distance, and the result is exact (cull.py).
        True of exact distances (the default follows ``exact``: the distance to a solid is never
        below the distance to a box that holds it); False where the value is only a bound."""
        return self.exact(children)

    def slack(self, children: list[float | None]) -> float | None:
        """G >= 1 such that outside the ``bounds`` box the distance is never below (the distance
        to the box) / G, from the children's (None: no such G is known).  Then the solid
        {SDF <= s} lies within G s of the box, which is what an operator that moves the surface
        out by s (round, onion, smooth CSG) must grow the box by.  1 wherever ``bounded_below``
        holds (an exact distance); a bound declares its own (an ellipsoid: its radii's ratio)."""
        return 1.0 if self.bounded_below([g == 1.0 for g in children]) else None

    # --- the maths it declares (checked by tests/maths.py over every example) --------------
    def exact(self, children: list[bool]) -> bool:
        """Whether, at every point outside the solid, the value is the distance to the nearest
        surface point (True), or only a bound: never more than it (False, the safe answer)."""
        return False

    def lipschitz(self, children: list[float]) -> float:
        """L with |SDF(p) - SDF(q)| <= L |p - q| everywhere, from the children's: 1 for a distance
        or a bound that a march may step by (an operator that only takes min, max, or moves the
        point rigidly keeps its children's largest)."""
        return max(children, default=1.0)

    def volume(self) -> float | None:
        """The solid's volume in closed form, in the node's own frame; None where none is known."""
        return None

    def halfspace(self) -> tuple[Vec3, float] | None:
        """(unit n, offset) when the distance is exactly n . p + offset, a half-space (a shadow
        ray receding from one can never meet it: escape.py); None for everything else."""
        return None

    def calls_per_child(self) -> float:
        """The most times one evaluation of this node calls each child (budget.py)."""
        return 1.0

    DOC: ClassVar[tuple[str, ...]] = ()
    """(keys, what it is, exact or bound): its row in scenes/README.md (tools/sync_excerpts.py
    writes the tables from the registry); the seed's primitives and CSG have their own sections."""

    blender_boolean: ClassVar[str | None] = None
    """The Blender Boolean modifier operation ("UNION", ...) that combines the children's
    meshes into this node, or None: built as one manifold3d mesh."""

    def walk(self):
        """This node and all below it, depth first."""
        yield self
        for child in self.children:
            yield from child.walk()


def slack_of(node: Node) -> float | None:
    """The node's ``slack``, from its children's (a transform keeps it: a uniform scale scales
    the distance and the box alike, and a turned box is held in a larger one)."""
    return node.slack([slack_of(child) for child in node.children])

