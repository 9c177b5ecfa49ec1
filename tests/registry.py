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


def registry_nodes() -> list[tuple[str, Node]]:
    """(id, node) for every example of every registered type, plain and moved."""
    found = []
    for name, cls in NODE_TYPES.items():
        for k in range(len(cls.EXAMPLES)):
            for moved in (False, True):
                found.append((f"{name}-{k}{'-moved' if moved else ''}", load_node(example_table(name, k, moved))))
    return found
