"""OpenPortals, the Blender glue: properties, operators, panels, objects, export, command line.

Thin: it reads the scene (:mod:`.scene`, :mod:`.session`), hands plain arrays and one
:class:`core.Settings` to the core, and turns the :class:`core.Extraction` into Blender data
(:mod:`.objects`). Every module here touches bpy; everything that could run without Blender
lives in the core (``from .. import core``: the repository root is the extension package).
"""

import bpy

from .. import core
from . import cli, light_portals, operators, panels, properties

_cli_handle = None


def register():
    global _cli_handle
    if hasattr(bpy.types.Scene, "openportals"):
        return  # already registered
    properties.register()
    operators.register()
    light_portals.register()
    panels.register()
    if hasattr(bpy.utils, "register_cli_command"):
        _cli_handle = bpy.utils.register_cli_command("openportals", cli.cli_handler)


def unregister():
    global _cli_handle
    if not hasattr(bpy.types.Scene, "openportals"):
        return  # not registered
    if _cli_handle is not None:
        bpy.utils.unregister_cli_command(_cli_handle)
        _cli_handle = None
    panels.unregister()
    light_portals.unregister()
    operators.unregister()
    properties.unregister()
    core.analysis.workers.shutdown()  # the analysis' worker processes, if any were started
