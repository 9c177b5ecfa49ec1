"""The mesh tolerance is a promise: every registry example's mesh, at two tolerances, measured
point by point against the true surface (raymarch_core/checks/mesherror.py says how).

* Meshes of exact pieces (manifold3d's primitives and their sharp booleans) stay within T
  everywhere.
* Level-set meshes (smooth CSG, the operators) stay within T wherever the surface is smooth
  at the grid's scale: 95% of the points do; at sharp features (a box's edges, twisted) the
  error follows the grid instead, and stays within its spacing.
"""

from __future__ import annotations

import pytest
from registry import registry_nodes

from raymarch_core.checks.mesherror import mesh_error
from raymarch_core.engines import mesh

m3d = pytest.importorskip("manifold3d")

TOLERANCES = (1e-2, 4e-3)
"""Absolute (the registry's scenes have the camera 1 from... their reach is set to 1 here)."""

EXAMPLES = [(name, node) for name, node in registry_nodes() if not name.endswith("-moved")]


class Watched(mesh.MeshContext):
    """A mesh context that records the spacing of every level-set grid it samples."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.grids: list[float] = []

    def level_set(self, node, bounds):
        self.grids.append(self.grid_edge(bounds))
        return super().level_set(node, bounds)


@pytest.mark.parametrize("tolerance", TOLERANCES)
@pytest.mark.parametrize(("name", "node"), EXAMPLES, ids=[name for name, _ in EXAMPLES])
def test_every_mesh_keeps_its_tolerance(name, node, tolerance):
    ctx = Watched(m3d, tolerance, 100.0, (0.0, 0.8, 3.5), 1.0)
    solid = mesh.build(node, ctx)
    error = mesh_error(node, solid, 0.1 * tolerance, (ctx.plane_centre, ctx.plane_half_size))
    assert error.points > 0
    where = f"{name} at T = {tolerance:g}: {error.kind} distance {error.worst:.3g} at {error.at}"
    if not ctx.grids:  # exact pieces: everywhere
        assert error.worst <= tolerance * (1.0 + 1e-6), where
    else:
        assert error.p95 <= tolerance, f"{where}; 95th percentile {error.p95:.3g}"
        assert error.worst <= max(ctx.grids), f"{where}; the grid's spacing {max(ctx.grids):.3g}"


def test_the_measure_finds_a_mesh_too_coarse():
    """The check could fail: a sphere built to 10 T is measured past T."""
    node = dict(EXAMPLES)["sphere-0"]
    coarse = mesh.build(node, mesh.MeshContext(m3d, 1e-1, 100.0, (0.0, 0.8, 3.5), 1.0))
    assert mesh_error(node, coarse, 1e-3).worst > 1e-2


def test_manifold_spheres_sag_as_measured():
    """The sphere's segments come from its real sag (mesh.sphere_sag): about 2.7 times a circle's."""
    assert 2.0 < mesh.sphere_sag(m3d) < 3.5
    ctx = mesh.MeshContext(m3d, 1e-3, 100.0, (0.0, 0.0, 5.0), 1.0)
    assert ctx.sphere_segments(1.0) > ctx.segments(1.0)


def test_a_tolerance_too_fine_for_the_grid_is_refused_before_any_work(tmp_path, capsys):
    """Exit 2, the object's key path, the finest tolerance that fits and the variable that
    raises the limit, nothing written; and that finest tolerance works."""
    import time

    from raymarch_core.cli import main
    from raymarch_core.paths import SCENES

    out = tmp_path / "blend.stl"
    start = time.perf_counter()
    code = main(["mesh", str(SCENES / "lesson5" / "smooth_blend.toml"), "-o", str(out), "--tolerance", "1e-5"])
    took = time.perf_counter() - start
    error = capsys.readouterr().err
    assert code == 2 and not out.exists() and list(tmp_path.iterdir()) == []
    assert "smooth_blend.toml: objects[0]: its level set at this tolerance needs a grid of" in error, error
    assert "RAYMARCH_MAX_MESH_GRID" in error
    assert took < 5.0, "refused before any mesh was built"
    finest = error.split("the finest --tolerance that fits is ")[1].split()[0].rstrip(";.")
    assert 1e-5 < float(finest) < mesh.DEFAULT_TOLERANCE
