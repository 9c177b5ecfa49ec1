"""Where the add-on finds the scene loader and the node registry.

The add-on reads scene files through the very same loader as the marcher.  In the
built extension, ``tools/build_extension.py`` copies the standard-library-only part
of ``raymarch_core`` into the extension as a subpackage, so nobody copies code by
hand; run from a checkout (the headless command and the tests), the repository's
own ``raymarch_core`` is used.
"""

try:  # the built extension: raymarch_core vendored next to this file
    from .raymarch_core import camera, compile, scene, schema, vec
    from .raymarch_core.engines import mesh
except ImportError:  # a checkout of the repository
    from raymarch_core import camera, compile, scene, schema, vec
    from raymarch_core.engines import mesh

__all__ = ["camera", "compile", "mesh", "scene", "schema", "vec"]
