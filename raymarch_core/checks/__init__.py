"""The checks: the exact ray caster (analytic.py), reference against gl (compare.py), the
stress suite, the accuracy study, the meshes and Blender against the marcher."""
