"""OpenPortals as a Blender extension: the repository root is the extension package.

Inside Blender this package is ``bl_ext.<repo>.openportals``; it registers the add-on
(:mod:`.openportals_addon`), which imports the core relatively (``from .. import core``), so
the add-on is only ever imported inside this package: by Blender, or by
``tools/openportals.py``, which loads the repository as the package ``openportals`` for the
bpy module. From the repository root, ``import core`` works as a plain top-level package
(tests, benchmarks, tools).
"""


def register():
    from . import openportals_addon
    openportals_addon.register()


def unregister():
    from . import openportals_addon
    openportals_addon.unregister()
