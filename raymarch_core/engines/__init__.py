"""The engines: every way a scene becomes a picture (the registry is registry.py): the
GLSL fast path (glsl/, gl.py) and the manifold3d meshes (mesh.py)."""
