"""A level set meshed in one batch: the gl engine's own generated distance evaluated on every
grid point at once, then marching cubes in numpy (mesh.MeshContext's fast path).

``Manifold.level_set`` calls the pure-Python SDF once per grid point (and off the grid, to
put each vertex on the surface): fine for the Blender add-on, which has neither numpy nor
moderngl, but a million calls for a grid of 100^3.  Here instead:

1. **Evaluate.** The node's GLSL (``TreeWriter``, the shader the gl engine draws with) runs
   on a target of one pixel per grid point, the point computed from the pixel's index;
   the distances come back as one float32 array.
2. **March.** A cube of the grid whose corners change sign holds up to five triangles (made
   by ``cube_triangles`` from its sign pattern and, on an ambiguous face, the sign of the
   face's centre, which both cubes that share the face read alike, so the surface closes), with a
   vertex on each edge that changes sign, at the zero of the linear interpolant.  Vertices
   are shared by their edge, so the mesh is one watertight manifold; each triangle faces
   from the inside to the outside.
3. **Refine.** Every vertex is moved along its edge by false position (regula falsi) with
   its distance, evaluated again in one batch, as manifold3d's level_set refines its own:
   REFINEMENTS rounds.

The grid is the one manifold3d would sample (the same box and spacing), so both paths build
the same surface within the tolerance (tests/test_levelset.py).
"""

from __future__ import annotations

import importlib.util
import itertools
from functools import cache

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


def evaluate(node: Node, grid: tuple | None = None, points: np.ndarray | None = None) -> np.ndarray:
    """The node's distance (its own frame) at every grid point, as an (nx, ny, nz) array, for
    ``grid`` = (lo, step, (nx, ny, nz)); or at each of ``points`` (n, 3)."""
    from .gl import context, program, set_uniform

    ctx = context()
    prog = program(shader(node))  # gl's cache, which forget_programs empties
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


CORNERS = list(itertools.product((0, 1), repeat=3))  # (dx, dy, dz), x slowest: corner 4 dx + 2 dy + dz
BIT = (4, 2, 1)
"""A corner number's bit for each axis."""
CUBE_EDGES = [(a, a | BIT[axis]) for axis in range(3) for a in range(8) if not a & BIT[axis]]
"""A cube's 12 edges as (low corner, high corner): the four along x, then y, then z."""


def _faces() -> list[list[int]]:
    """A cube's six faces, each its four corners in cyclic order."""
    faces = []
    for axis in range(3):
        u, w = [BIT[a] for a in range(3) if a != axis]
        for side in (0, BIT[axis]):
            faces.append([side, side | u, side | u | w, side | w])
    return faces


FACES = _faces()


@cache
def cube_triangles(code: int, joined: int = 0) -> tuple[tuple[tuple[int, int, int], ...], tuple[tuple[int, ...], ...]]:
    """The triangles of a cube whose corners have the sign pattern ``code`` (bit c: corner c
    inside), three vertices each, facing from inside to outside; and its centre vertices, each
    the loop of cube edges it is the middle of.  A vertex is a cube edge (0-11), or CENTRE + k.

    On each face the edges that change sign are paired: two join; four (an ambiguous face,
    its inside corners diagonal) are paired to cut each inside corner off on its own, or,
    where bit f of ``joined`` is set (the face's centre is inside, ``march``), each outside
    corner.  Either rule reads the face alone, so the two cubes that share a face pair its
    edges alike and the surface closes.  Each crossed edge is on two faces, so the pairs chain
    into loops; each loop is a polygon, turned to face out (its area vector along the
    inside-to-outside direction, ``faces_out``) and cut into triangles (``triangulated``), or,
    where no cut keeps off the faces, fanned round a vertex in its middle."""
    number = {pair: k for k, pair in enumerate(CUBE_EDGES)}
    inside = [bool(code >> c & 1) for c in range(8)]
    links: dict[int, list[int]] = {}
    for f, face in enumerate(FACES):
        ring = [(face[i], face[(i + 1) % 4]) for i in range(4)]
        crossed = [side for side in ring if inside[side[0]] != inside[side[1]]]
        if len(crossed) == 4:
            cut = (not inside[face[0]]) if joined >> f & 1 else inside[face[0]]  # cut off face[0] and face[2]?
            pairs = [((face[i - 1], face[i]), (face[i], face[(i + 1) % 4])) for i in range(4) if (i % 2 == 0) == cut]
        else:
            pairs = [tuple(crossed)] if crossed else []
        for pair in pairs:
            e, g = (number[(min(side), max(side))] for side in pair)
            links.setdefault(e, []).append(g)
            links.setdefault(g, []).append(e)
    triangles, centres, seen = [], [], set()
    for first in sorted(links):
        if first in seen:
            continue
        loop = [first, links[first][0]]
        while True:
            after = next(e for e in links[loop[-1]] if e != loop[-2])
            if after == first:
                break
            loop.append(after)
        seen.update(loop)
        if not faces_out(loop[0], loop[1], inside):
            loop.reverse()
        inner = triangulated(tuple(loop))
        if inner is None:  # every way across joins two edges of one face: a vertex in the middle
            centre = CENTRE + len(centres)
            centres.append(tuple(loop))
            inner = [(loop[i], loop[(i + 1) % len(loop)], centre) for i in range(len(loop))]
        triangles += inner
    return tuple(triangles), tuple(centres)


CENTRE = 12
"""In a cube's triangles, 12 + k is its k-th centre vertex (``cube_triangles``)."""


def faces_out(e: int, g: int, inside: list[bool]) -> bool:
    """Whether a loop that runs from cube edge e to g, a pair on one face, turns round the
    normal N of the surface (inside to outside) the right way: the patch, inside the cube, on
    its left, that is the step along (-n_F) x N, n_F the face's outward normal.  On the face
    N is the sum of the two edges' inside-to-outside directions."""
    corner = np.array(CORNERS, dtype=float)
    face = next(f for f in FACES if set(CUBE_EDGES[e]) <= set(f) and set(CUBE_EDGES[g]) <= set(f))
    axis = next(a for a in range(3) if len({c & BIT[a] for c in face}) == 1)
    n_face = np.zeros(3)
    n_face[axis] = 1.0 if face[0] & BIT[axis] else -1.0
    normal = np.zeros(3)
    for a, b in (CUBE_EDGES[e], CUBE_EDGES[g]):
        normal += (corner[b] - corner[a]) * (1.0 if inside[a] else -1.0)
    step = corner[list(CUBE_EDGES[g])].mean(axis=0) - corner[list(CUBE_EDGES[e])].mean(axis=0)
    return float(np.dot(step, np.cross(-n_face, normal))) > 0.0


def on_one_face(e: int, g: int) -> bool:
    """Whether two cube edges lie on a common face."""
    return any(set(CUBE_EDGES[e]) <= set(face) and set(CUBE_EDGES[g]) <= set(face) for face in FACES)


def triangulated(loop: tuple[int, ...]) -> list[tuple[int, int, int]] | None:
    """A triangulation of the polygon ``loop`` none of whose diagonals joins two edges of one
    face, or None.  Such a diagonal would lie on that face, where the neighbouring cube may
    draw it too: four triangles on one edge.  The loop's own sides are the face's pairs, each
    drawn once by each of the two cubes, so every edge of the mesh is in two triangles."""
    n = len(loop)

    def free(a: int, b: int) -> bool:
        return b - a == 1 or (a, b) == (0, n - 1) or not on_one_face(loop[a], loop[b])

    @cache
    def across(i: int, j: int):  # the polygon loop[i..j], closed by the side or chord (i, j)
        if j - i < 2:
            return ()
        for k in range(i + 1, j):
            if free(i, k) and free(k, j):
                left, right = across(i, k), across(k, j)
                if left is not None and right is not None:
                    return (*left, (loop[i], loop[k], loop[j]), *right)
        return None

    found = across(0, n - 1)
    return None if found is None else list(found)


def _ambiguous() -> np.ndarray:
    """[pattern, face]: whether the face's inside corners are diagonal (four crossed edges)."""
    table = np.zeros((256, 6), dtype=bool)
    for code in range(256):
        for f, face in enumerate(FACES):
            signs = [code >> c & 1 for c in face]
            table[code, f] = signs[0] == signs[2] != signs[1] == signs[3]
    return table


AMBIGUOUS = _ambiguous() if np is not None else None


def triangle_table(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For each key (pattern x 64 + joined faces): its triangle count, [key, triangle] -> its
    three vertices (``cube_triangles``), its centre count, and [key, centre] -> the cube edges
    of its loop (-1 past the loop's end)."""
    shapes = [cube_triangles(int(key) >> 6, int(key) & 63) for key in keys]
    count = np.array([len(t) for t, _ in shapes], dtype=np.int64)
    centres = np.array([len(c) for _, c in shapes], dtype=np.int64)
    edges = np.zeros((len(keys), max(int(count.max(initial=0)), 1), 3), dtype=np.int64)
    loops = np.full((len(keys), max(int(centres.max(initial=0)), 1), 12), -1, dtype=np.int64)
    for k, (triangles, middles) in enumerate(shapes):
        if triangles:
            edges[k, :len(triangles)] = triangles
        for m, loop in enumerate(middles):
            loops[k, m, :len(loop)] = loop
    return count, edges, centres, loops


def march(values: np.ndarray, lo: np.ndarray, step: np.ndarray):
    """Marching cubes over the grid ``values`` (f > 0 outside), padded by one point of
    outside each way: (the edges that change sign, (m, 2) flat indices into the padded grid,
    the inside end first; their linear zero's t from it; triangles (k, 3) of vertex numbers,
    facing out, a crossed edge's number or, past them, a centre's; each centre's loop of
    vertex numbers, -1 past its end; the padded grid's shape, low corner and step)."""
    top = float(np.abs(values).max()) + 1.0
    v = np.pad(values, 1, constant_values=top)  # outside beyond the box: the surface closes
    lo = lo - step
    shape = v.shape
    flat_v = v.ravel()
    inside = v < 0.0
    cells = tuple(n - 1 for n in shape)
    code = np.zeros(cells, dtype=np.int16)
    for c, (dx, dy, dz) in enumerate(CORNERS):
        code |= inside[dx:dx + cells[0], dy:dy + cells[1], dz:dz + cells[2]].astype(np.int16) << c
    code = code.ravel()
    cubes = np.flatnonzero((code > 0) & (code < 255))
    code = code[cubes]
    i, rest = np.divmod(cubes, cells[1] * cells[2])
    j, k = np.divmod(rest, cells[2])
    low = (i * shape[1] + j) * shape[2] + k  # each cube's low corner, in the padded grid
    strides = (shape[1] * shape[2], shape[2], 1)
    offsets = np.array([dx * strides[0] + dy * strides[1] + dz for dx, dy, dz in CORNERS])
    # a grid edge's key: its low end's flat index x 3 + its axis; a cube edge's, from the cube's low corner
    edge_key = np.array([offsets[a] * 3 + axis for axis in range(3) for a in range(8) if not a & BIT[axis]])
    shapes, which = np.unique(code.astype(np.int64) * 64 + _joined(code, low, flat_v, offsets), return_inverse=True)
    table = triangle_table(shapes)
    which = which.ravel()
    centres = table[2][which]
    first_centre = np.cumsum(centres) - centres  # each cube's first centre, among all the centres
    entries, owners = _entries(table[0][which], table[1], which)
    grid_edge = entries < CENTRE
    keys = low[owners, None] * 3 + edge_key[np.where(grid_edge, entries, 0)]
    used = np.zeros(v.size * 3, dtype=bool)
    used[keys[grid_edge]] = True
    edge_keys = np.flatnonzero(used)
    number = np.empty(v.size * 3, dtype=np.int64)  # a grid edge's number among those used
    number[edge_keys] = np.arange(len(edge_keys))
    middle = len(edge_keys) + first_centre[owners, None] + entries - CENTRE  # centres after the edges
    tri_edges = np.where(grid_edge, number[np.where(grid_edge, keys, 0)], middle)
    ring_vertices = _rings(centres, first_centre, table[3], which, lambda cubes, ring: number[
        low[cubes, None] * 3 + edge_key[ring]])
    base, axis = np.divmod(edge_keys, 3)
    other = base + np.array(strides)[axis]
    base_inside = inside.ravel()[base]
    first, second = np.where(base_inside, base, other), np.where(base_inside, other, base)  # the inside end first
    pairs = np.stack([first, second], axis=1)
    va, vb = flat_v[first], flat_v[second]
    t_zero = va / (va - vb)
    return pairs, t_zero, tri_edges, ring_vertices, (shape, lo, step)


def _joined(code: np.ndarray, low: np.ndarray, flat_v: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Each cube's ambiguous faces whose centre (the mean of its corners) is inside, as bits."""
    joined = np.zeros(len(code), dtype=np.int64)
    ambiguous = AMBIGUOUS[code]
    for f, face in enumerate(FACES):
        rows = np.flatnonzero(ambiguous[:, f])
        if rows.size:
            centre = flat_v[low[rows, None] + offsets[face]].sum(axis=1)
            joined[rows] |= (centre < 0.0).astype(np.int64) << f
    return joined


def _entries(count: np.ndarray, edges: np.ndarray, which: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every cube's triangles as (k, 3) table vertices, and the cube each belongs to: each cube's
    first triangle, then the second of those with two, and so on."""
    entries, owners = [], []
    for slot in range(edges.shape[1]):
        chosen = np.flatnonzero(count > slot)
        entries.append(edges[which[chosen], slot])
        owners.append(chosen)
    return np.concatenate(entries), np.concatenate(owners)


def _rings(centres: np.ndarray, first_centre: np.ndarray, loops: np.ndarray, which: np.ndarray,
           vertex_of) -> np.ndarray:
    """Each centre's loop as vertex numbers (-1 past its end), in the centres' order;
    ``vertex_of(cubes, cube_edges)`` numbers those cubes' edges."""
    holders = np.flatnonzero(centres > 0)
    found, order = [np.zeros((0, 12), dtype=np.int64)], [np.zeros(0, dtype=np.int64)]
    for m in range(loops.shape[1]):
        cubes = holders[centres[holders] > m]
        ring = loops[which[cubes], m]
        found.append(np.where(ring >= 0, vertex_of(cubes, np.maximum(ring, 0)), -1))
        order.append(first_centre[cubes] + m)
    return np.concatenate(found)[np.argsort(np.concatenate(order))]


def positions(a: np.ndarray, b: np.ndarray, t: np.ndarray, rings: np.ndarray) -> np.ndarray:
    """The mesh's vertices: each crossed edge's at t from its end a to b, then each centre at the
    mean of its loop's."""
    on_edges = a + t[:, None] * (b - a)
    if not len(rings):
        return on_edges.astype(np.float32)
    present = rings >= 0
    summed = (on_edges[np.maximum(rings, 0)] * present[:, :, None]).sum(axis=1)
    return np.concatenate([on_edges, summed / present.sum(axis=1)[:, None]]).astype(np.float32)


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
    pairs, t, triangles, rings, (shape, padded_lo, padded_step) = march(values, lo, step)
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
    vertices = positions(a, b, t, rings)
    return m3d.Manifold(m3d.Mesh(vert_properties=np.ascontiguousarray(vertices),
                                 tri_verts=np.ascontiguousarray(triangles.astype(np.uint32))))
