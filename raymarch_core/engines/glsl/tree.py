"""The scene's node tree as GLSL: one function per node, each written by the node's own
GLSL face (``glsl_body``, ``glsl_sample_body``), inside its transform (transform.glsl_local).

``real n<k>(vec3r p)`` is a node's distance, ``vec2r s<k>(vec3r p)`` its distance and
material (compile.compile_distance and compile.compile_sample); only the node types,
transforms and helpers the scene uses are written, each once.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...nodes import Node, helper_order
from ...scene import Scene
from ...transform import glsl_local


class UnwritableNumber(ValueError):  # noqa: N818 - a number, not a failure of the writer
    """A number the scene derives (a bound, an offset) that is infinite or NaN in the shader."""


@dataclass(frozen=True)
class Literals:
    """Numbers written into the source: float literals, or double ones (``lf``)."""

    double: bool

    def num(self, x: float) -> str:
        text = repr(float(x))
        if "inf" in text or "nan" in text:
            raise UnwritableNumber(f"cannot write {x} into GLSL")
        if "." not in text and "e" not in text:
            text += ".0"
        return text + ("lf" if self.double else "")

    def vec(self, v) -> str:
        return f"vec3r({self.num(v[0])}, {self.num(v[1])}, {self.num(v[2])})"


class TreeWriter:
    """Writes the functions of one scene's tree; ``functions`` collects them in order."""

    def __init__(self, scene: Scene, lit: Literals) -> None:
        self.scene = scene
        self.lit = lit
        self.functions: list[str] = []
        self.ids: dict[int, int] = {}
        self.sample_ids: dict[int, int] = {}
        self.count = False
        """With checks/cost.py's counting shader: each primitive adds one to g_cost when evaluated."""

    def helpers(self) -> list[str]:
        """The helper functions of the node types (and smin) that the scene uses, once each."""
        from ...compile import scene_root

        root = scene_root(self.scene)
        nodes = root.walk() if root is not None else ()  # the top-level union too
        return [helper.source for helper in helper_order(h for node in nodes for h in node.glsl_helpers(self.lit))]

    def node_function(self, node: Node) -> str:
        """Emit ``real n<k>(vec3r p)`` for a node (children first); return its name."""
        if id(node) in self.ids:
            return f"n{self.ids[id(node)]}"
        children = [self.node_function(child) for child in node.children]
        k = self.ids[id(node)] = len(self.ids)
        prelude, q, s = glsl_local(node, self.lit)
        body = node.glsl_body(q, children, self.lit)
        if self.count and not node.children:
            body = "    g_cost[g_phase] += 1.0;\n" + body
        if s:  # the scale s on the distance: the node's body in a function of its own
            self.functions.append(f"real n{k}_local(vec3r q) {{  // {node.type_name}\n{body}}}\n")
            body = f"    return {s} * n{k}_local(q);\n"
        self.functions.append(f"real n{k}(vec3r p) {{  // {node.type_name}\n{prelude}{body}}}\n")
        return f"n{k}"

    def sample_function(self, node: Node) -> str:
        """Emit ``vec2r s<k>(vec3r p)``: the distance and the material (compile.compile_sample)."""
        if id(node) in self.sample_ids:
            return f"s{self.sample_ids[id(node)]}"
        own = self.scene.material_index(node.material)
        material = self.lit.num(float(own))
        if node.material is not None and node.children:  # its own material wins: the distance alone
            distance = self.node_function(node)
            k = self.sample_ids[id(node)] = len(self.sample_ids)
            self.functions.append(f"vec2r s{k}(vec3r p) {{  // {node.type_name}, material {own}\n"
                                  f"    return vec2r({distance}(p), {material});\n}}\n")
            return f"s{k}"
        children = [self.sample_function(child) for child in node.children]
        k = self.sample_ids[id(node)] = len(self.sample_ids)
        prelude, q, s = glsl_local(node, self.lit)
        body = node.glsl_sample_body(q, children, material, self.lit)
        if s:
            self.functions.append(f"vec2r s{k}_local(vec3r q) {{  // {node.type_name}\n{body}}}\n")
            body = f"    vec2r local = s{k}_local(q);\n    return vec2r({s} * local.x, local.y);\n"
        self.functions.append(f"vec2r s{k}(vec3r p) {{  // {node.type_name}\n{prelude}{body}}}\n")
        return f"s{k}"

    def scene_sdf(self, root: Node | None) -> str:
        if root is None:
            return "real scene_sdf(vec3r p) { return real(1e30); }\n"
        return f"real scene_sdf(vec3r p) {{ return {self.node_function(root)}(p); }}\n"

    def scene_material(self, root: Node | None) -> str:
        expr = "0" if root is None else f"int({self.sample_function(root)}(p).y)"
        return f"int scene_material(vec3r p) {{ return {expr}; }}\n"
