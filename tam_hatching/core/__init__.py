"""Tonal art maps in plain numpy: strokes, rasterization, generation, packing, files.

Nothing in this package imports bpy, so it runs (and is tested) in plain Python.
"""
