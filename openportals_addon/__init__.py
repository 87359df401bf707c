"""OpenPortals, the Blender glue: settings, operators, panels, objects, export, command line.

Thin: it gathers triangles from Blender, calls the core through :mod:`.run`, and turns the
result into Blender data. The modules without bpy (:mod:`.run`, :mod:`.geometry`,
:mod:`.exchange`, :mod:`.rays`) import without Blender; the others are loaded by
:func:`register`.
"""

_cli_handle = None


def register():
    global _cli_handle
    import bpy

    from . import cli, operators, panels, properties
    if hasattr(bpy.types.Scene, "openportals"):
        return  # already registered
    properties.register()
    operators.register()
    panels.register()
    if hasattr(bpy.utils, "register_cli_command"):
        _cli_handle = bpy.utils.register_cli_command("openportals", cli.cli_handler)


def unregister():
    global _cli_handle
    import bpy

    from . import operators, panels, properties
    if not hasattr(bpy.types.Scene, "openportals"):
        return  # not registered
    if _cli_handle is not None:
        bpy.utils.unregister_cli_command(_cli_handle)
        _cli_handle = None
    panels.unregister()
    operators.unregister()
    properties.unregister()
