"""Every node type of the registry, as the tests meet it: its EXAMPLES, loaded by the real
loader, each also moved by a transform.  The tests that walk the registry take their
nodes from here, so a new node type is tested by registering it, and nothing else."""

from __future__ import annotations

import copy

from raymarch_core.nodes import NODE_TYPES, Node
from raymarch_core.scene import scene_from_dict

CAMERA = {"position": [0.0, 0.8, 3.5], "target": [0.0, 0.0, 0.0]}
MOVE = {"scale": 1.2, "rotate": [20.0, 35.0, -50.0], "translate": [0.2, -0.1, 0.1]}


def example_table(name: str, k: int, moved: bool) -> dict:
    table = dict(copy.deepcopy(NODE_TYPES[name].EXAMPLES[k]), type=name)
    if moved:
        table.update(MOVE)
    return table


def load_node(table: dict) -> Node:
    data = {"format": 1, "camera": dict(CAMERA), "objects": [table]}
    return scene_from_dict(data, f"{table['type']}.toml").objects[0]


SHAPES = [name for name, cls in NODE_TYPES.items() if cls.ARITY == (0, 0)]
ONE_CHILD = [name for name, cls in NODE_TYPES.items() if cls.ARITY == (1, 1)]


def over(operator: str, shape: str, k: int = 0) -> dict:
    """The operator's first example with its child replaced by the shape's example ``k``."""
    table = example_table(operator, 0, False)
    table["children"] = [copy.deepcopy(example_table(shape, k, False))]
    return table


def registry_nodes() -> list[tuple[str, Node]]:
    """(id, node) for every example of every registered type, plain and moved."""
    found = []
    for name, cls in NODE_TYPES.items():
        for k in range(len(cls.EXAMPLES)):
            for moved in (False, True):
                found.append((f"{name}-{k}{'-moved' if moved else ''}", load_node(example_table(name, k, moved))))
    return found


EXTREMES = (1e-18, 1e-6, 1e6, 1e18)
"""The smallest and largest magnitudes the loader takes (limits.py), and two between."""


def extreme_tables() -> list[tuple[str, dict]]:
    """(id, node table) for every numeric key of every example of every node type, set to each
    of EXTREMES: a scalar key whole, a vector key one component at a time and all at once (so a
    ratio between its components is extreme too).  The loader may refuse some: the sweep checks
    that it does so with the key path, and that what it accepts works in every face."""
    found = []
    for name, cls in NODE_TYPES.items():
        for k, example in enumerate(cls.EXAMPLES):
            for key, value in example.items():
                if key in ("type", "children", "material") or isinstance(value, bool):
                    continue
                for v in EXTREMES:
                    if isinstance(value, int | float):
                        table = dict(copy.deepcopy(example), type=name)
                        table[key] = v
                        found.append((f"{name}-{k}.{key}={v:g}", table))
                    elif isinstance(value, list) and value and all(
                            isinstance(c, int | float) and not isinstance(c, bool) for c in value):
                        for comp in [*range(len(value)), None]:
                            table = dict(copy.deepcopy(example), type=name)
                            table[key] = [v] * len(value) if comp is None else [*value[:comp], v, *value[comp + 1:]]
                            found.append((f"{name}-{k}.{key}[{'*' if comp is None else comp}]={v:g}", table))
    return found


def extreme_scene(table: dict, size: tuple[int, int] = (4, 3)) -> dict:
    return {"format": 1, "camera": dict(CAMERA), "render": {"width": size[0], "height": size[1]},
            "objects": [table]}
