"""OpenPortals, the Blender glue: properties, operators, panels, objects, export, command line.

Thin: it reads the scene (:mod:`.scene`, :mod:`.session`), hands plain arrays and one
:class:`core.Settings` to the core, and turns the :class:`core.Extraction` into Blender data
(:mod:`.objects`). Every module here touches bpy; everything that could run without Blender
lives in the core (``from .. import core``: the repository root is the extension package).
"""

import atexit

import bpy

from .. import core
from . import cli, light_portals, operators, panels, properties

_cli_handle = None


def in_bpy_module() -> bool:
    """True under the ``bpy`` module (``pip install bpy``), False in the Blender program.

    Blender 4.5+ says so (``bpy.app.module``); before, the module's ``bpy.app.binary_path`` is
    empty and the program's is the path of the ``blender`` executable."""
    return bool(getattr(bpy.app, "module", not bpy.app.binary_path))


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
    if in_bpy_module():
        # The Blender program unregisters its add-ons when it quits; the bpy module does not.
        # Under bpy 4.5 a command line still registered then crashes the exit (SIGSEGV), and
        # bpy 4.2 frees Blender only if nothing of an add-on outlives the interpreter. Do what
        # the program does, before bpy's own exit hook (atexit runs the last registered first).
        atexit.unregister(properties.release_at_exit)
        atexit.register(_unregister_at_exit)


def unregister():
    """Undo everything :func:`register` did (also run at exit under the bpy module)."""
    global _cli_handle
    atexit.unregister(_unregister_at_exit)
    if not hasattr(bpy.types.Scene, "openportals"):
        return  # not registered
    if _cli_handle is not None:
        bpy.utils.unregister_cli_command(_cli_handle)
        _cli_handle = None
    panels.unregister()
    light_portals.unregister()
    operators.unregister()
    properties.unregister()
    core.shutdown()  # the analysis' worker processes, if any were started
    if in_bpy_module():
        atexit.register(properties.release_at_exit)  # bpy 4.2 keeps the unregistered class: see there


def _unregister_at_exit():
    """Installed by :func:`register` under the bpy module, removed by :func:`unregister`."""
    unregister()
    properties.release_at_exit()
