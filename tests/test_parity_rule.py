"""The float32 parity rule's allowance: 0.1% of the pixels, and never less than one pixel."""

from __future__ import annotations

import pytest

from raymarch_core.checks.compare import Comparison


def comparison(width: int, height: int, over: int, outside: int = 0) -> Comparison:
    return Comparison(width, height, "single", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), over / (width * height), 60.0,
                      0, 0.0, 0.0, 10, over - outside, outside, 0.0)


@pytest.mark.parametrize(("width", "height", "over", "passed"), [
    (8, 6, 1, True),  # 0.1% of 48 pixels is a twentieth of one: one pixel on an edge is allowed
    (8, 6, 2, False),
    (1000, 1000, 1000, True),
    (1000, 1000, 1001, False),
])
def test_at_least_one_pixel_may_differ_on_the_edge_band_at_any_size(width, height, over, passed):
    assert comparison(width, height, over).passed is passed


def test_a_pixel_outside_the_edge_band_always_fails():
    assert not comparison(8, 6, 1, outside=1).passed
