"""The scene model and its loader: one validated, immutable scene for every back-end.

``load_scene(path)`` reads a TOML file (format 1, see scenes/README.md), checks
every key and returns a :class:`Scene`, or raises :class:`SceneError` whose
message names the file, the key path and what was expected.
"""

from __future__ import annotations

import tomllib
from dataclasses import MISSING, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from . import limits, node_types  # noqa: F401 - importing node_types registers the node types
from .camera import fallback_up, is_parallel
from .nodes import CHILDREN, NODE_TYPES, Node, node_type_names
from .schema import (
    REQUIRED,
    KeyPathError,
    SceneError,
    boolean,
    choice,
    colour,
    direction,
    divisor,
    integer,
    non_negative,
    number,
    positive,
    read_table,
    string,
    unit_interval,
    vec3,
)
from .vec import Vec3, length, sub, unit

FORMAT = 1
SHADINGS = ("mask", "depth", "steps", "flat", "normals", "lit")
SHADOWS = ("none", "hard", "soft")


@dataclass(frozen=True)
class Camera:
    position: Vec3
    target: Vec3
    up: Vec3 = (0.0, 1.0, 0.0)
    fov: float = 45.0


@dataclass(frozen=True)
class AmbientOcclusion:
    """``render.ambient_occlusion``: light.ambient_occlusion's samples along the normal."""

    samples: int = 5
    step: float = 0.1
    strength: float = 1.0


@dataclass(frozen=True)
class Render:
    width: int = 320
    height: int = 240
    background: Vec3 = (0.0, 0.0, 0.0)
    shading: str = "lit"
    shadows: str = "hard"
    soft_shadow_k: float = 16.0
    max_bounces: int = 0
    max_steps: int = 256
    epsilon: float = 1e-4
    relative_epsilon: bool = False
    max_distance: float = 100.0
    normal_epsilon: float = 1e-4
    relaxation: float = 1.0
    """omega of over-relaxed sphere tracing, 1 <= omega < 2; 1 is the seed's plain loop."""
    enhanced_step: bool = False
    """The step from a planar model of the last two samples (march.march_enhanced); it
    replaces relaxation when both are set."""
    ambient_occlusion: AmbientOcclusion | None = None
    """None: off (absent or false in the file)."""
    samples: int = 1
    """Anti-aliasing: samples x samples rays per pixel (camera.sub_pixels), colours averaged."""


@dataclass(frozen=True)
class Light:
    type: str
    direction: Vec3 | None = None
    """Directional lights: the unit direction the light travels."""
    position: Vec3 | None = None
    color: Vec3 = (1.0, 1.0, 1.0)
    intensity: float = 1.0


@dataclass(frozen=True)
class Material:
    name: str
    color: Vec3 = (0.8, 0.8, 0.8)
    ambient: float = 0.1
    diffuse: float = 0.9
    specular: float = 0.0
    shininess: float = 32.0
    reflectivity: float = 0.0


DEFAULT_MATERIAL = Material("default")


@dataclass(frozen=True)
class Scene:
    camera: Camera
    render: Render = Render()
    lights: tuple[Light, ...] = ()
    materials: tuple[Material, ...] = (DEFAULT_MATERIAL,)
    objects: tuple[Node, ...] = ()
    source: str = "<scene>"
    warnings: tuple[str, ...] = field(default=(), compare=False)

    def material_index(self, name: str | None) -> int:
        name = name or "default"
        for k, m in enumerate(self.materials):
            if m.name == name:
                return k
        raise KeyError(name)

    def nodes(self):
        """Every node of every object, depth first."""
        for obj in self.objects:
            yield from obj.walk()

    def with_render(self, **changes: Any) -> Scene:
        return replace(self, render=replace(self.render, **changes))


def relaxation_factor(value: Any, path: str) -> float:
    omega = number(value, path)
    if not 1.0 <= omega < 2.0:
        raise KeyPathError(path, "an over-relaxation factor omega with 1 <= omega < 2", value)
    return omega


AO_KEYS = {
    "samples": (integer(1, limits.AO_SAMPLES), AmbientOcclusion.samples),
    "step": (divisor, AmbientOcclusion.step),
    "strength": (non_negative, AmbientOcclusion.strength),
}


def ambient_occlusion(value: Any, path: str) -> AmbientOcclusion | None:
    """false (off), true (the defaults), or a table of AO_KEYS."""
    if value is False:
        return None
    if value is True:
        return AmbientOcclusion()
    if not isinstance(value, dict):
        raise KeyPathError(path, "false, true, or a table { samples, step, strength }", value)
    return AmbientOcclusion(**read_table(value, path, AO_KEYS))


CAMERA_KEYS = {
    "position": (vec3, REQUIRED),
    "target": (vec3, REQUIRED),
    "up": (vec3, Camera.up),
    "fov": (positive, Camera.fov),
}
RENDER_KEYS = {
    "width": (integer(1, limits.SIDE), Render.width),
    "height": (integer(1, limits.SIDE), Render.height),
    "background": (colour, Render.background),
    "shading": (choice(*SHADINGS), Render.shading),
    "shadows": (choice(*SHADOWS), Render.shadows),
    "soft_shadow_k": (positive, Render.soft_shadow_k),
    "max_bounces": (integer(0, limits.BOUNCES), Render.max_bounces),
    "max_steps": (integer(1, limits.STEPS), Render.max_steps),
    "epsilon": (non_negative, Render.epsilon),
    "relative_epsilon": (boolean, Render.relative_epsilon),
    "max_distance": (positive, Render.max_distance),
    "normal_epsilon": (positive, Render.normal_epsilon),
    "relaxation": (relaxation_factor, Render.relaxation),
    "enhanced_step": (boolean, Render.enhanced_step),
    "ambient_occlusion": (ambient_occlusion, Render.ambient_occlusion),
    "samples": (integer(1, limits.SAMPLES), Render.samples),
}
LIGHT_KEYS = {
    "type": (choice("directional", "point"), REQUIRED),
    "direction": (direction, None),
    "position": (vec3, None),
    "color": (colour, Light.color),
    "intensity": (non_negative, Light.intensity),
}
MATERIAL_KEYS = {
    "color": (colour, DEFAULT_MATERIAL.color),
    "ambient": (non_negative, DEFAULT_MATERIAL.ambient),
    "diffuse": (non_negative, DEFAULT_MATERIAL.diffuse),
    "specular": (non_negative, DEFAULT_MATERIAL.specular),
    "shininess": (positive, DEFAULT_MATERIAL.shininess),
    "reflectivity": (unit_interval, DEFAULT_MATERIAL.reflectivity),
}
TRANSFORM_KEYS = {
    "material": (string, None),
    "scale": (divisor, 1.0),
    "rotate": (vec3, (0.0, 0.0, 0.0)),
    "translate": (vec3, (0.0, 0.0, 0.0)),
}
TOP_KEYS = {"format", "camera", "render", "lights", "materials", "objects"}


def load_scene(path: str | Path, overrides: dict[str, Any] | None = None) -> Scene:
    """Read and validate a scene file.  ``overrides`` maps dotted keys
    (``"render.width"``) to values applied before validation."""
    path = Path(path)
    most = limits.SCENE_BYTES.value
    try:
        with path.open("rb") as handle:  # reads no further than the limit: /dev/zero is a file too
            raw = handle.read(most + 1)
    except OSError as err:
        raise SceneError(str(path), "", "a readable scene file", err.strerror or str(err)) from None
    if len(raw) > most:
        raise SceneError(str(path), "", f"a scene file of {limits.SCENE_BYTES.advice()}")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SceneError(str(path), "", "a UTF-8 text file") from None
    return loads_scene(text, str(path), overrides)


def loads_scene(text: str, source: str = "<scene>", overrides: dict[str, Any] | None = None) -> Scene:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SceneError(source, "", f"valid TOML ({err})") from None
    except RecursionError:
        raise SceneError(source, "", f"TOML nested less deeply (tomllib gave up); a scene allows "
                                     f"{limits.DEPTH.advice()}") from None
    return scene_from_dict(data, source, overrides)


def scene_from_dict(data: dict[str, Any], source: str = "<scene>", overrides: dict[str, Any] | None = None) -> Scene:
    try:
        for key, value in (overrides or {}).items():
            _override(data, key, value)
        check_size(data)
        return _read_scene(data, source)
    except KeyPathError as err:
        raise SceneError(source, err.path, err.expected, err.got, err.problem) from None


def _override(data: dict[str, Any], dotted: str, value: Any) -> None:
    section, _, key = dotted.partition(".")
    known = {"render": RENDER_KEYS, "camera": CAMERA_KEYS}
    if section not in known or key not in known[section]:
        raise KeyPathError(dotted, "a key of [render] or [camera]: " + ", ".join(
            f"{s}.{k}" for s in known for k in known[s]), problem="unknown key for --set")
    target = data.setdefault(section, {})
    if not isinstance(target, dict):
        raise KeyPathError(section, "a table", target)
    target[key] = value


def check_size(data: dict[str, Any]) -> None:
    """Refuse, before reading any node, a tree deeper or larger than the limits, and any value
    nested deeper than a tree may be.  Walked with an explicit stack: no recursion to run out of."""
    most_depth, most_nodes = limits.DEPTH.value, limits.NODES.value
    objects = data.get("objects", [])
    stack: list[tuple[Any, str, int]] = [(v, f"objects[{k}]", 1) for k, v in
                                         enumerate(objects if isinstance(objects, list) else [])][::-1]
    count = 0
    while stack:
        node, path, depth = stack.pop()
        if not isinstance(node, dict):
            continue
        count += 1
        if count > most_nodes:
            raise KeyPathError(path, f"a scene of {limits.NODES.advice()}", problem="too many nodes")
        if depth > most_depth:
            raise KeyPathError(path, f"a tree of {limits.DEPTH.advice()}", problem="nested too deeply")
        kids = node.get("children")
        if isinstance(kids, list):
            stack.extend((kid, f"{path}.children[{k}]", depth + 1) for k, kid in reversed(list(enumerate(kids))))
    values: list[tuple[Any, str, int]] = [(data, "", 0)]
    most_nesting = 2 * most_depth + 8  # a node level is a table and its children array
    while values:
        value, path, nesting = values.pop()
        if nesting > most_nesting:
            raise KeyPathError(path, f"values nested at most {most_nesting} levels (a scene allows "
                                     f"{limits.DEPTH.advice()})", problem="nested too deeply")
        if isinstance(value, dict):
            values.extend((v, f"{path}.{k}" if path else str(k), nesting + 1) for k, v in value.items())
        elif isinstance(value, list):
            values.extend((v, f"{path}[{k}]", nesting + 1) for k, v in enumerate(value))


def check_pixels(render: Render) -> None:
    most = limits.PIXELS.value
    if render.width * render.height > most:
        raise KeyPathError("render.width", f"an image of {limits.PIXELS.advice()}",
                           f"{render.width}x{render.height} = {render.width * render.height:,} pixels")


def _read_scene(data: dict[str, Any], source: str) -> Scene:
    for key in data:
        if key not in TOP_KEYS:
            raise KeyPathError(key, "one of the known keys: " + ", ".join(sorted(TOP_KEYS)), problem="unknown key")
    if "format" not in data:
        raise KeyPathError("format", f"this required key (format = {FORMAT})")
    if isinstance(data["format"], bool) or data["format"] != FORMAT:
        raise KeyPathError("format", f"{FORMAT}", data["format"])
    if "camera" not in data:
        raise KeyPathError("camera", "this required table")

    warnings: list[str] = []
    camera = _read_camera(data["camera"], warnings)
    render = Render(**read_table(data.get("render", {}), "render", RENDER_KEYS))
    check_pixels(render)
    if len(_array(data, "lights")) > limits.LIGHTS.value:
        raise KeyPathError(f"lights[{limits.LIGHTS.value}]", f"a scene of {limits.LIGHTS.advice()}",
                           problem=f"{len(data['lights'])} lights")
    lights = tuple(_read_light(v, f"lights[{k}]") for k, v in enumerate(_array(data, "lights")))
    materials = _read_materials(data.get("materials", {}))
    names = {m.name for m in materials}
    objects = tuple(_read_node(v, f"objects[{k}]", names) for k, v in enumerate(_array(data, "objects")))
    for k, obj in enumerate(objects):
        check_scale_chain(obj, f"objects[{k}]")
        warnings.extend(_advice(obj, f"objects[{k}]"))
    if not objects:
        warnings.append("the scene has no objects: every ray misses")
    return Scene(camera, render, lights, materials, objects, source, tuple(warnings))


def check_scale_chain(node: Node, path: str, above: float = 1.0) -> None:
    """Scales multiply down the tree: the product from the top to each node must stay within
    the one number rule (limits.py), as each scale does, or the gl engine's float32 overflows
    where the reference still draws."""
    scale = above * node.scale
    if node.scale != 1.0 and not limits.SMALLEST_DIVISOR <= scale <= limits.MAGNITUDE:
        raise KeyPathError(f"{path}.scale", f"scales whose product from the top of the tree stays within "
                                            f"{limits.SMALLEST_DIVISOR:g} .. {limits.MAGNITUDE:g}",
                           node.scale, problem=f"the scales above and here multiply to {scale:.3g}")
    for k, child in enumerate(node.children):
        check_scale_chain(child, f"{path}.children[{k}]", scale)


def _advice(node: Node, path: str) -> list[str]:
    """Every node's warnings (Node.advice), depth first, each with its key path."""
    found = list(node.advice(path))
    for k, child in enumerate(node.children):
        found += _advice(child, f"{path}.children[{k}]")
    return found


def _array(data: dict[str, Any], key: str) -> list[Any]:
    value = data.get(key, [])
    if not isinstance(value, list):
        raise KeyPathError(key, f"an array of tables ([[{key}]])", value)
    return value


def _read_camera(raw: Any, warnings: list[str]) -> Camera:
    cam = read_table(raw, "camera", CAMERA_KEYS)
    if cam["fov"] >= 180.0:
        raise KeyPathError("camera.fov", "a field of view below 180 degrees", cam["fov"])
    offset = sub(cam["target"], cam["position"])
    if offset == (0.0, 0.0, 0.0):
        raise KeyPathError("camera.target", "a point different from camera.position", list(cam["target"]))
    if length(offset) == 0.0:
        raise KeyPathError("camera.target", "a point farther from camera.position (their distance underflows "
                                            "to 0)", list(cam["target"]))
    if cam["up"] == (0.0, 0.0, 0.0):
        raise KeyPathError("camera.up", "a non-zero vector", list(cam["up"]))
    forward = unit(offset)
    if is_parallel(forward, cam["up"]):
        cam["up"] = fallback_up(forward)
        warnings.append(f"camera.up is parallel to the view direction; using {list(cam['up'])} instead")
    return Camera(**cam)


def _read_light(raw: Any, path: str) -> Light:
    light = read_table(raw, path, LIGHT_KEYS)
    needed = "direction" if light["type"] == "directional" else "position"
    unused = "position" if needed == "direction" else "direction"
    if light[needed] is None:
        raise KeyPathError(f"{path}.{needed}", f"this key, required for a {light['type']} light")
    if light[unused] is not None:
        raise KeyPathError(f"{path}.{unused}", f"no {unused} on a {light['type']} light")
    return Light(**light)


def _read_materials(raw: Any) -> tuple[Material, ...]:
    if not isinstance(raw, dict):
        raise KeyPathError("materials", "a table of named materials", raw)
    found = {"default": DEFAULT_MATERIAL}
    for name, value in raw.items():
        found[name] = Material(name, **read_table(value, f"materials.{name}", MATERIAL_KEYS))
    return tuple(found.values())


def _read_node(raw: Any, path: str, materials: set[str]) -> Node:
    if not isinstance(raw, dict):
        raise KeyPathError(path, "a node table", raw)
    if "type" not in raw:
        raise KeyPathError(f"{path}.type", "this required key: one of " + ", ".join(node_type_names()))
    cls = NODE_TYPES.get(raw["type"]) if isinstance(raw["type"], str) else None
    if cls is None:
        raise KeyPathError(f"{path}.type", "one of " + ", ".join(node_type_names()), raw["type"])

    defaults = {f.name: f.default for f in fields(cls) if f.default is not MISSING}
    spec = {key: (check, defaults.get(key, REQUIRED)) for key, check in cls.KEYS.items() if check is not CHILDREN}
    spec.update(TRANSFORM_KEYS)
    body = {k: v for k, v in raw.items() if k not in ("type", "children")}
    least, most = cls.ARITY
    if "children" in raw and most == 0:
        raise KeyPathError(f"{path}.children", f"no children on a {cls.type_name} (it takes none)")
    values = read_table(body, path, spec)

    if values["material"] is not None and values["material"] not in materials:
        raise KeyPathError(f"{path}.material", "a material defined under [materials] or \"default\"",
                           values["material"])
    if most != 0:
        kids = raw.get("children")
        if not isinstance(kids, list) or len(kids) < least or (most is not None and len(kids) > most):
            count = (f"exactly {least} node{'s' if least > 1 else ''}" if least == most else
                     f"at least {_count_words(least)} nodes" if most is None else f"{least} to {most} nodes")
            raise KeyPathError(f"{path}.children", f"an array of {count}", kids)
        values["children"] = tuple(
            _read_node(kid, f"{path}.children[{k}]", materials) for k, kid in enumerate(kids))
    node = cls(**values)
    node.check(path)
    return node


def _count_words(n: int) -> str:
    return {1: "one", 2: "two", 3: "three"}.get(n, str(n))


__all__ = ["Camera", "Light", "Material", "Node", "Render", "Scene", "SceneError", "load_scene", "loads_scene"]
