"""OpenPortals as a Blender extension: the repository root is the extension package.

Inside Blender this package is ``bl_ext.<repo>.openportals``; it registers the add-on
(:mod:`.openportals_addon`), which imports the core relatively (``from .. import core``).
From the repository root, ``import core`` and ``import openportals_addon`` work as plain
top-level packages (tests, the command line under the bpy module).
"""


def register():
    from . import openportals_addon
    openportals_addon.register()


def unregister():
    from . import openportals_addon
    openportals_addon.unregister()
