"""TAMs as Blender data: the node-group carrier, assets, the built-in library, and their operators."""
