"""Every registry example against the maths its node type declares (tests/maths.py), and the
checks themselves against planted wrong nodes, on which they must fail."""

from __future__ import annotations

from dataclasses import dataclass
from math import sin
from typing import ClassVar

import pytest
from maths import check_distance, check_lipschitz, check_volume
from registry import load_node, registry_nodes

from raymarch_core.operators import Round
from raymarch_core.sdf import Box

NODES = [(name, node) for name, node in registry_nodes() if not name.startswith("plane")]
IDS = [name for name, _ in NODES]


@pytest.mark.parametrize("name,node", NODES, ids=IDS)
def test_the_declared_maths_holds(name, node):
    """Lipschitz and volume for every example, plain and moved; the distance against the zero
    set for the plain ones (a rigid motion and a uniform scale keep it, test_registry.py)."""
    check_lipschitz(node)
    check_volume(node)
    if not name.endswith("-moved"):
        check_distance(node)


@dataclass(frozen=True, kw_only=True)
class BoxWithoutCorners(Box):
    """A wrong box: outside, max(q) in place of |max(q, 0)| (the corner term left out), still
    declared exact.  Near an edge or a corner it says too little."""

    type_name: ClassVar[str] = "box_without_corners"

    def distance(self, children=()):
        (cx, cy, cz), (bx, by, bz) = self.center, self.half_size

        def box(x, y, z):
            return max(abs(x - cx) - bx, abs(y - cy) - by, abs(z - cz) - bz)

        return box


@dataclass(frozen=True, kw_only=True)
class WobblyRound(Round):
    """A wrong displacement: the child moved out by r plus a ripple of slope 1.5, clipped to
    stay within r, still declaring the child's Lipschitz constant (1)."""

    type_name: ClassVar[str] = "wobbly_round"

    def distance(self, children):
        f, r = children[0], self.radius

        def wobbly(x, y, z):
            return f(x, y, z) - r - min(0.5 * r, max(-0.5 * r, 0.1 * sin(15.0 * x)))

        return wobbly


BOX = {"type": "box", "center": [0.0, 0.1, 0.0], "half_size": [0.6, 0.4, 0.5]}


def test_a_box_without_its_corner_term_fails_the_exactness_check():
    right = load_node(BOX)
    check_distance(right)
    wrong = BoxWithoutCorners(center=right.center, half_size=right.half_size)
    with pytest.raises(AssertionError, match="declared exact"):
        check_distance(wrong)


def test_a_ripple_past_the_declared_lipschitz_constant_fails_the_lipschitz_check():
    child = load_node({"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.6})
    right = Round(radius=0.12, children=(child,))
    check_lipschitz(right)
    wrong = WobblyRound(radius=0.12, children=(child,))
    with pytest.raises(AssertionError, match="declares Lipschitz 1"):
        check_lipschitz(wrong)


def test_a_wrong_closed_form_fails_the_volume_check():
    @dataclass(frozen=True, kw_only=True)
    class HalfBox(Box):
        type_name: ClassVar[str] = "half_box"

        def volume(self):
            return 4.0 * self.half_size[0] * self.half_size[1] * self.half_size[2]  # 8 is right

    right = load_node(BOX)
    check_volume(right)
    with pytest.raises(AssertionError, match="closed form"):
        check_volume(HalfBox(center=right.center, half_size=right.half_size))


def test_the_throwaway_nodes_declare_their_maths_as_the_guide_says():
    """tests/throwaway.py follows ARCHITECTURE.md's "Adding a node type", step 2 included."""
    import throwaway

    with throwaway.registered():
        for cls in throwaway.THROWAWAY:
            node = load_node(dict(cls.EXAMPLES[0], type=cls.type_name))
            check_lipschitz(node)
            check_volume(node)
            check_distance(node)
