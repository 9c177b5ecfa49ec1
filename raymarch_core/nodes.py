"""The node registry: every node type of the scene format, defined once.

A node type is a frozen dataclass that subclasses :class:`Node` and is decorated
with :func:`register`.  Its class carries all of its faces:

* ``KEYS``      -- how the loader checks each of its keys (its fields give defaults);
* ``distance``  -- the Python face: a closure ``f(x, y, z) -> float``, the SDF the
  reference marcher evaluates;
* ``GLSL`` and ``glsl`` -- the GLSL face: the helper function the shader needs and
  the call that evaluates this node (see :mod:`raymarch_core.glsl`).

Primitives live in :mod:`raymarch_core.sdf` (lesson 2), the CSG operators in
:mod:`raymarch_core.csg` (lesson 5).  Transforms are common to every node and live
in :mod:`raymarch_core.transform`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

from .schema import Check
from .vec import Vec3

SDF = Callable[[float, float, float], float]
"""A signed distance function on bare coordinates: ``f(x, y, z) -> distance``."""

NODE_TYPES: dict[str, type[Node]] = {}


def CHILDREN(value, path):  # noqa: N802 - a marker the loader recognises
    """The ``children`` key of a CSG node: the loader reads these nodes itself."""
    raise AssertionError("the loader reads children")


def node_type_names() -> list[str]:
    """Every node type, primitives first (as the lessons meet them)."""
    return sorted(NODE_TYPES, key=lambda name: "children" in NODE_TYPES[name].KEYS)


def register(cls: type[Node]) -> type[Node]:
    """Add a node class to the registry under its ``type_name``."""
    NODE_TYPES[cls.type_name] = cls
    return cls


@dataclass(frozen=True, kw_only=True)
class Node:
    """What every node has: an optional material and a transform.

    The transform is applied in the format's order: ``scale`` (uniform), then
    ``rotate`` (degrees about X, then Y, then Z), then ``translate``.
    """

    type_name: ClassVar[str] = ""
    KEYS: ClassVar[dict[str, Check]] = {}
    material: str | None = None
    scale: float = 1.0
    rotate: Vec3 = (0.0, 0.0, 0.0)
    translate: Vec3 = (0.0, 0.0, 0.0)
    children: tuple[Node, ...] = ()
    """Only CSG nodes have children; their loader asks for at least two."""

    @property
    def has_transform(self) -> bool:
        return self.scale != 1.0 or self.rotate != (0.0, 0.0, 0.0) or self.translate != (0.0, 0.0, 0.0)

    def distance(self, children: tuple[SDF, ...]) -> SDF:
        """The Python face: this node's SDF before its transform."""
        raise NotImplementedError

    GLSL: ClassVar[str] = ""
    """The GLSL face: helper functions, written with the types ``real``/``vec3r``."""

    def glsl_source(self) -> str:
        """The helper source this node needs in the shader."""
        return self.GLSL

    def walk(self):
        """This node and all below it, depth first."""
        yield self
        for child in self.children:
            yield from child.walk()
