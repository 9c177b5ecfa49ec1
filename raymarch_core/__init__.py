"""raymarch_core: sphere tracing signed distance functions, lesson by lesson.

The reference marcher needs only the standard library:

* lesson 1  :mod:`.camera` (one ray per pixel) and :mod:`.march` (the loop)
* lesson 2  :mod:`.sdf` (sphere, box, plane, torus) and :mod:`.transform`
* lesson 3  :mod:`.light` (normals, Lambert, Blinn-Phong, shadows)
* lesson 4  :mod:`.reflect` (mirrors)
* lesson 5  :mod:`.csg` (union, intersection, difference)

:mod:`.scene` loads and validates scene files, :mod:`.compile` turns them into
closures, :mod:`.render` renders them, :mod:`.image` writes PNG/EXR files
(OpenImageIO) and :mod:`.cli` is the ``raymarch`` command.
"""

__version__ = "0.2.0"
