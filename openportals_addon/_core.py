"""The core package, wherever it lives.

Inside Blender the repository root is the extension package, so the core is the sibling
``bl_ext.<repo>.openportals.core`` and is imported relatively (Blender's extension
guidelines: no ``sys.path`` edits). Used as a library from the repository root (tests, the
``bpy`` module, the command line under plain Python) there is no parent package and the
core is the top-level ``core``.
"""

try:
    from .. import core
except ImportError:  # no parent package: library use from the repository root
    import core

__all__ = ["core"]
