"""Every node type of the scene format, registered: importing this module imports each node
module, whose ``@register`` adds its classes to nodes.NODE_TYPES.

The one module above the node types that knows them all (the loader imports it); a new node
module is added here.  Primitives first, as the lessons meet them: lesson 2's (sdf), lesson 5's
CSG (csg), lesson 6's shapes and operators.
"""

from __future__ import annotations

from . import csg, operators, sdf, shapes  # noqa: F401 - importing them registers the node types
