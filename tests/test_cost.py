"""The cost counter: both engines count the same primitive evaluations per pixel, per phase."""

from __future__ import annotations

import numpy as np
import pytest

from raymarch_core.checks.cost import PHASES, Counter, counted_distance, gl_costs, reference_costs, summary
from raymarch_core.cli import main
from raymarch_core.compile import compile_distance, scene_root
from raymarch_core.paths import lesson_scenes
from raymarch_core.scene import load_scene


@pytest.mark.parametrize("path", lesson_scenes(), ids=lambda p: p.stem)
def test_both_engines_count_the_same_evaluations(path):
    scene = load_scene(path).with_render(width=32, height=24)
    ours, theirs = reference_costs(scene), gl_costs(scene)
    for k, phase in enumerate(PHASES):
        same = float((ours[..., k] == theirs[..., k]).mean())
        # float32 steps differ at a few edges; and a ray that lands on a floor (along.py) lands on y = 0, where
        # the boxes of the objects standing on it begin: whether a box is nearer is then a rounding apart
        assert same >= 0.97, f"{phase}: {same:.3f} of the pixels agree"
        assert abs(ours[..., k].mean() - theirs[..., k].mean()) <= 0.02 * max(1.0, ours[..., k].mean()), phase
    assert ours[..., 0].min() >= 1  # every primary ray evaluates at least once


def test_the_counts_follow_the_scene():
    sphere = load_scene(next(p for p in lesson_scenes() if p.stem == "sphere_mask")).with_render(width=8, height=6)
    costs = reference_costs(sphere)
    assert costs[..., 1:].sum() == 0  # mask: no normal, no shadow, no bounce
    mirrors = load_scene(next(p for p in lesson_scenes() if p.stem == "mirrors")).with_render(width=16, height=12)
    costs = reference_costs(mirrors)
    assert (costs.sum(axis=(0, 1)) > 0).all()  # lit, shadows and mirrors: every phase counts
    assert reference_costs(mirrors.with_render(max_bounces=0))[..., 3].sum() == 0


def test_counting_does_not_change_the_distance():
    scene = load_scene(next(p for p in lesson_scenes() if p.stem == "smooth_blend"))
    counter = Counter()
    counted, plain = counted_distance(scene_root(scene), counter), compile_distance(scene_root(scene))
    rng = np.random.default_rng(3)
    for p in rng.uniform(-2, 2, (200, 3)):
        assert counted(*p) == plain(*p)
    everything = 200 * sum(1 for n in scene.nodes() if not n.children)
    assert 200 <= counter.counts[0] < everything  # culling (cull.py) skipped some, box tests included


def test_render_stats_prints_each_phase(tmp_path, capsys):
    path = next(p for p in lesson_scenes() if p.stem == "shadows")
    assert main(["render", str(path), "-o", str(tmp_path / "s.png"), "--size", "16x12", "--stats"]) == 0
    out = capsys.readouterr().out
    for name in (*PHASES, "total"):
        assert f"  {name:<11} mean" in out
    rows = summary(reference_costs(load_scene(path).with_render(width=16, height=12)))
    assert f"total       mean {rows[-1][1]:9.1f}" in out
    assert main(["render", str(path), "-o", str(tmp_path / "s.png"), "--size", "16x12", "--stats",
                 "--engine", "mesh"]) == 2
