"""A level set meshed in one batch: the gl engine's own generated distance evaluated on every
grid point at once, then marching tetrahedra in numpy (mesh.MeshContext's fast path).

``Manifold.level_set`` calls the pure-Python SDF once per grid point (and off the grid, to
put each vertex on the surface): fine for the Blender add-on, which has neither numpy nor
moderngl, but a million calls for a grid of 100^3.  Here instead:

1. **Evaluate.** The node's GLSL (``TreeWriter``, the shader the gl engine draws with) runs
   on a target of one pixel per grid point, the point computed from the pixel's index;
   the distances come back as one float32 array.
2. **March.** Each cube of the grid is cut into the six tetrahedra around its main diagonal
   (Kuhn's: neighbouring cubes share their faces' diagonals, so the surface closes).  A
   tetrahedron whose corners change sign holds one triangle (one corner apart) or two (two
   and two), with a vertex on each edge that changes sign, at the zero of the linear
   interpolant.  Vertices are shared by their edge, so the mesh is one watertight manifold;
   each triangle faces from the inside corner to the outside one (a table per sign pattern,
   turned round in the three tetrahedra of negative orientation).
3. **Refine.** Every vertex is moved along its edge by false position (regula falsi) with
   its distance, evaluated again in one batch, as manifold3d's level_set refines its own:
   REFINEMENTS rounds.

The grid is the one manifold3d would sample (the same box and spacing), so both paths build
the same surface within the tolerance (tests/test_levelset.py).
"""

from __future__ import annotations

import importlib.util
import itertools
from functools import lru_cache

try:
    import numpy as np
except ImportError:  # the Blender add-on: mesh.py asks ``available`` first
    np = None

from ..nodes import Node
from ..scene import Camera, Scene
from .glsl.templates import COMMON, HEADER_SINGLE
from .glsl.tree import Literals, TreeWriter

REFINEMENTS = 3
WIDTH = 4096
"""Points per row of the evaluation target (the rows follow)."""

EVALUATE = """
uniform int u_count;
uniform int u_from_grid;
uniform vec3 u_lo;
uniform vec3 u_step;
uniform ivec3 u_size;
uniform sampler2D u_points;
out vec4 out_distance;

void main() {
    int index = int(gl_FragCoord.y) * WIDTH + int(gl_FragCoord.x);
    if (index >= u_count) { out_distance = vec4(0.0); return; }
    vec3 p;
    if (u_from_grid == 1) {
        int i = index % u_size.x;
        int j = (index / u_size.x) % u_size.y;
        int k = index / (u_size.x * u_size.y);
        p = u_lo + vec3(float(i), float(j), float(k)) * u_step;
    } else {
        p = texelFetch(u_points, ivec2(int(gl_FragCoord.x), int(gl_FragCoord.y)), 0).xyz;
    }
    out_distance = vec4(float(DISTANCE(vec3r(p))), 0.0, 0.0, 0.0);
}
"""


def available() -> bool:
    """Whether this path can run here: numpy, moderngl and an OpenGL context (Mesa's will do),
    in a process that is not a fork of one with a context (gl.forked_from_a_context: a
    worker forked to build meshes takes the pure-Python path)."""
    if np is None or importlib.util.find_spec("moderngl") is None:
        return False
    from .gl import GLUnavailableError, context, forked_from_a_context

    if forked_from_a_context():
        return False
    try:
        context()
    except GLUnavailableError:
        return False
    return True


def shader(node: Node) -> str:
    """The node's distance functions (children first, helpers once) and the evaluating main."""
    scene = Scene(camera=Camera(position=(0.0, 0.0, 1.0), target=(0.0, 0.0, 0.0)), objects=(node,))
    tree = TreeWriter(scene, Literals(False))
    name = tree.node_function(node)
    return "".join([HEADER_SINGLE, COMMON, *tree.helpers(), *tree.functions,
                    EVALUATE.replace("WIDTH", str(WIDTH)).replace("DISTANCE", name)])


@lru_cache(maxsize=8)
def _program(source: str):
    from .gl import program

    return program(source)


def evaluate(node: Node, grid: tuple | None = None, points: np.ndarray | None = None) -> np.ndarray:
    """The node's distance (its own frame) at every grid point, as an (nx, ny, nz) array, for
    ``grid`` = (lo, step, (nx, ny, nz)); or at each of ``points`` (n, 3)."""
    from .gl import context, set_uniform

    ctx = context()
    prog = _program(shader(node))
    count = int(np.prod(grid[2])) if grid is not None else len(points)
    rows = max(1, -(-count // WIDTH))
    target = ctx.texture((WIDTH, rows), 1, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[target])
    vao = ctx.vertex_array(prog, [])
    texture = None
    try:
        set_uniform(prog, "u_count", count)
        if grid is not None:
            lo, step, size = grid
            set_uniform(prog, "u_from_grid", 1)
            set_uniform(prog, "u_lo", tuple(float(v) for v in lo))
            set_uniform(prog, "u_step", tuple(float(v) for v in step))
            set_uniform(prog, "u_size", tuple(int(n) for n in size))
        else:
            data = np.zeros((rows * WIDTH, 3), dtype=np.float32)
            data[:count] = points
            texture = ctx.texture((WIDTH, rows), 3, data.tobytes(), dtype="f4")
            texture.filter = (ctx.NEAREST, ctx.NEAREST)
            texture.use(0)
            set_uniform(prog, "u_from_grid", 0)
            set_uniform(prog, "u_points", 0)
        fbo.use()
        ctx.viewport = (0, 0, WIDTH, rows)
        vao.render(vertices=3)
        values = np.frombuffer(target.read(), dtype=np.float32)[:count].astype(np.float64)
    finally:
        for thing in (vao, fbo, target, texture):
            if thing is not None:
                thing.release()
    if grid is not None:
        return values.reshape(tuple(reversed(grid[2]))).transpose(2, 1, 0)  # x fastest in the index
    return values


def grid_of(bounds: tuple[float, ...], edge: float) -> tuple[np.ndarray, np.ndarray, tuple[int, int, int]]:
    """manifold3d's grid for a box and an edge length: n = floor(size / edge) + 1 points a side,
    spaced size / (n - 1), from the box's low corner."""
    lo, hi = np.array(bounds[:3], dtype=np.float64), np.array(bounds[3:], dtype=np.float64)
    size = np.maximum(hi - lo, 0.0)
    counts = np.maximum(np.floor(size / edge).astype(np.int64) + 1, 2)
    return lo, size / (counts - 1), tuple(int(n) for n in counts)


CORNERS = list(itertools.product((0, 1), repeat=3))  # (dx, dy, dz), x slowest
TETRAHEDRA = [[0, *(sum(4 >> axis for axis in order[:m + 1]) for m in range(3))]
              for order in itertools.permutations(range(3))]
"""Kuhn's six tetrahedra of a cube, as corner numbers (4 dx + 2 dy + dz): from corner 0 along
the axes in each order to corner 7."""


def _triangle_table() -> list[list[list[tuple[int, int]]]]:
    """For each of the 16 sign patterns of a tetrahedron's corners (bit i: corner i inside),
    its triangles, each three (inside corner, outside corner) edges, facing from inside to
    outside in a tetrahedron of positive orientation (det(c1 - c0, c2 - c0, c3 - c0) > 0)."""
    corner = np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], dtype=float)
    table = []
    for code in range(16):
        ins = [i for i in range(4) if code >> i & 1]
        outs = [i for i in range(4) if not code >> i & 1]
        if len(ins) in (0, 4):
            triangles = []
        elif len(ins) == 1:
            triangles = [[(ins[0], o) for o in outs]]
        elif len(ins) == 3:
            triangles = [[(i, outs[0]) for i in ins]]
        else:  # two and two: the quad a-c, a-d, b-d, b-c as two triangles
            (a, b), (c, d) = ins, outs
            triangles = [[(a, c), (a, d), (b, d)], [(a, c), (b, d), (b, c)]]
        for k, triangle in enumerate(triangles):
            mid = [0.5 * (corner[a] + corner[b]) for a, b in triangle]
            outward = corner[triangle[0][1]] - corner[triangle[0][0]]
            if np.dot(np.cross(mid[1] - mid[0], mid[2] - mid[0]), outward) < 0.0:
                triangles[k] = triangle[::-1]
        table.append(triangles)
    return table


TRIANGLES = _triangle_table() if np is not None else []
CUBE = [np.array([dx, dy, dz]) for dx, dy, dz in CORNERS] if np is not None else []
TURNED = [np.linalg.det(np.array([CUBE[t[m]] - CUBE[t[0]] for m in (1, 2, 3)])) < 0.0 for t in TETRAHEDRA] \
    if np is not None else []
"""Which of the six tetrahedra are of negative orientation: their triangles face the other way."""


def _edge_table() -> tuple[np.ndarray, np.ndarray]:
    """TRIANGLES as arrays, for one lookup per tetrahedron instead of a pass per sign pattern:
    the triangle count of each pattern, and [pattern, turned, triangle, vertex] -> (inside
    corner, outside corner), a turned tetrahedron's triangles in the reverse order."""
    count = np.array([len(t) for t in TRIANGLES], dtype=np.int8)
    table = np.zeros((16, 2, 2, 3, 2), dtype=np.intp)
    for code, triangles in enumerate(TRIANGLES):
        for k, triangle in enumerate(triangles):
            table[code, 0, k] = triangle
            table[code, 1, k] = triangle[::-1]
    return count, table


TRIANGLE_COUNT, EDGE_TABLE = _edge_table() if np is not None else (None, None)


def march(values: np.ndarray, lo: np.ndarray, step: np.ndarray):
    """Marching tetrahedra over the grid ``values`` (f > 0 outside), padded by one point of
    outside each way: (the edges that change sign, (m, 2) flat indices into the padded grid,
    the inside end first; their linear zero's t from it; triangles (k, 3) of edge numbers,
    facing out; the padded grid's shape, low corner and step)."""
    top = float(np.abs(values).max()) + 1.0
    v = np.pad(values, 1, constant_values=top)  # outside beyond the box: the surface closes
    lo = lo - step
    shape = v.shape
    flat_v = v.ravel()
    inside = v < 0.0
    cells = tuple(n - 1 for n in shape)
    count = inside[:-1, :-1, :-1].astype(np.int8)
    for dx, dy, dz in CORNERS[1:]:  # how many of each cube's corners are inside
        count = count + inside[dx:dx + cells[0], dy:dy + cells[1], dz:dz + cells[2]]
    flat = np.flatnonzero(((count > 0) & (count < 8)).ravel())
    i, rest = np.divmod(flat, cells[1] * cells[2])
    j, k = np.divmod(rest, cells[2])
    flat = (i * shape[1] + j) * shape[2] + k  # the cube's low corner, in the padded grid
    offsets = np.array([(dx * shape[1] + dy) * shape[2] + dz for dx, dy, dz in CORNERS])
    tets = (flat[:, None] + offsets[None, :])[:, np.array(TETRAHEDRA)].reshape(-1, 4)
    ins = inside.ravel()[tets]
    code = ins[:, 0] + 2 * ins[:, 1] + 4 * ins[:, 2] + 8 * ins[:, 3]
    directions = np.array(sorted((dx * shape[1] + dy) * shape[2] + dz for dx, dy, dz in CORNERS[1:]))
    turned = np.tile(np.array(TURNED, dtype=np.intp), len(flat))
    starts, ends = [], []
    for slot in (0, 1):  # a tetrahedron's first triangle, then the second of those with two
        chosen = np.flatnonzero(TRIANGLE_COUNT[code] > slot)
        corners = EDGE_TABLE[code[chosen], turned[chosen], slot]  # (m, 3, 2)
        rows = tets[chosen]
        starts.append(np.take_along_axis(rows, corners[:, :, 0], axis=1))
        ends.append(np.take_along_axis(rows, corners[:, :, 1], axis=1))
    starts, ends = np.concatenate(starts), np.concatenate(ends)
    low, high = np.minimum(starts, ends), np.maximum(starts, ends)
    direction = np.zeros(int(directions[-1]) + 1, dtype=np.int64)
    direction[directions] = np.arange(7)
    keys = low * 7 + direction[high - low]  # one number per grid edge
    used = np.zeros(v.size * 7, dtype=bool)
    used[keys.ravel()] = True
    edge_keys = np.flatnonzero(used)
    number = np.empty(v.size * 7, dtype=np.int64)  # a grid edge's number among those used
    number[edge_keys] = np.arange(len(edge_keys))
    tri_edges = number[keys]
    first = np.zeros(len(edge_keys), dtype=np.int64)
    second = np.zeros(len(edge_keys), dtype=np.int64)
    first[tri_edges.ravel()] = starts.ravel()  # the inside end
    second[tri_edges.ravel()] = ends.ravel()
    pairs = np.stack([first, second], axis=1)
    va, vb = flat_v[first], flat_v[second]
    t_zero = va / (va - vb)
    return pairs, t_zero, tri_edges, (shape, lo, step)


def _corner(index: np.ndarray, shape, lo, step) -> np.ndarray:
    i, rest = np.divmod(index, shape[1] * shape[2])
    j, k = np.divmod(rest, shape[2])
    return lo + np.stack([i, j, k], axis=1) * step


def _end_values(values: np.ndarray, pairs: np.ndarray, shape) -> tuple[np.ndarray, np.ndarray]:
    """The grid's values at each edge's two ends (flat indices into the padded grid)."""
    top = float(np.abs(values).max()) + 1.0
    padded = np.pad(values, 1, constant_values=top).ravel()
    return padded[pairs[:, 0]], padded[pairs[:, 1]]


def level_set(m3d, node: Node, bounds: tuple[float, ...], edge: float):
    """The manifold of the node's zero set in the box (its own frame), meshed in one batch."""
    lo, step, counts = grid_of(bounds, edge)
    values = evaluate(node, grid=(lo, step, counts))
    pairs, t, triangles, (shape, padded_lo, padded_step) = march(values, lo, step)
    a, b = _corner(pairs[:, 0], shape, padded_lo, padded_step), _corner(pairs[:, 1], shape, padded_lo, padded_step)
    fa, fb = _end_values(values, pairs, shape)
    t0, t1 = np.zeros_like(t), np.ones_like(t)
    for _ in range(REFINEMENTS):  # false position on [t0, t1], fa < 0 <= fb (the inside end is a)
        f = evaluate(node, points=(a + t[:, None] * (b - a)).astype(np.float32))
        below = f < 0.0
        t0, fa = np.where(below, t, t0), np.where(below, f, fa)
        t1, fb = np.where(below, t1, t), np.where(below, fb, f)
        span = fb - fa
        t = np.where(span > 0.0, t0 - fa * (t1 - t0) / np.where(span > 0.0, span, 1.0), t)
    vertices = (a + t[:, None] * (b - a)).astype(np.float32)
    return m3d.Manifold(m3d.Mesh(vert_properties=np.ascontiguousarray(vertices),
                                 tri_verts=np.ascontiguousarray(triangles.astype(np.uint32))))
