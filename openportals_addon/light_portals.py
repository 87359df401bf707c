"""Cycles light portals from the openings: one AREA light marked as a portal per window or door.

Take the scene's extraction (the last one, or a new one with the panel's settings and
``border="empty"``: the world is the air around the scene), measure the openings with
:func:`core.light_portals`, and make, in the collection "OpenPortals Light Portals", one
rectangular area light per opening to the world, facing the interior (an area light emits along its local -Z), with
``light.cycles.is_portal``. Everything is made first; only then is the previous collection
replaced, so a failure leaves the scene as it was and a rerun never duplicates.
"""

import bpy
import numpy as np
from bpy.props import FloatProperty
from mathutils import Matrix

from .. import core
from . import scene as scene_mod
from . import session
from .operators import Refused, reporting
from .scene import TAG

COLLECTION = "OpenPortals Light Portals"
OBJECT = "Light Portal"


def _frame(rect):
    """(centre, normal, u, v) of a :class:`core.LightPortal` or a 4-tuple."""
    if hasattr(rect, "centre"):
        return rect.centre, rect.normal, rect.u, rect.v
    return rect


def portal_matrix(centre, normal, u, v):
    """World matrix of an area light on the rectangle, its -Z along ``normal`` (into the room).

    Returns (matrix, size along local X, size along local Y).
    """
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    x = np.asarray(v, float)
    y = np.asarray(u, float)
    sx, sy = 2 * np.linalg.norm(x), 2 * np.linalg.norm(y)
    if sx <= 0 or sy <= 0:
        raise ValueError("A light portal needs a rectangle with two non-zero sides")
    x, y = x / np.linalg.norm(x), y / np.linalg.norm(y)
    z = -n
    if np.dot(np.cross(x, y), z) < 0:  # keep the frame right-handed: swap the sides
        x, y, sx, sy = y, x, sy, sx
    m = Matrix.Identity(4)
    for r in range(3):
        m[r][0], m[r][1], m[r][2], m[r][3] = x[r], y[r], z[r], float(centre[r])
    return m, float(sx), float(sy)


def remove_light_portals(name=COLLECTION):
    """Remove the add-on's light-portal collection, its objects and their lights."""
    coll = bpy.data.collections.get(name)
    if coll is None or not coll.get(TAG):
        return
    for ob in list(coll.objects):
        data = ob.data
        bpy.data.objects.remove(ob)
        if data is not None and data.users == 0 and data.get(TAG):
            bpy.data.lights.remove(data)
    bpy.data.collections.remove(coll)


def build_light_portals(scene, rectangles):
    """Make one portal AREA light per rectangle in the "OpenPortals Light Portals" collection.

    Parameters
    ----------
    scene : bpy.types.Scene the collection is linked to.
    rectangles : :class:`core.LightPortal` objects (``.exterior``), or
        ``(centre, normal, u, v)`` tuples in world units, the normal pointing into the room.

    Returns
    -------
    list of the new light objects. A previous collection is replaced; on any error nothing
    is made and the previous one stays.
    """
    rects = [_frame(r) for r in rectangles]
    if not rects:
        raise ValueError("No opening to the world was found (a closed scene, or one lit by lamps "
                               "only): no light portal made")
    made, objs = [], []
    try:
        coll = bpy.data.collections.new(COLLECTION + " (new)")
        made.append(coll)
        coll[TAG] = "collection"
        for i, (centre, normal, u, v) in enumerate(rects):
            m, sx, sy = portal_matrix(centre, normal, u, v)
            light = bpy.data.lights.new(f"{OBJECT} {i + 1} (new)", "AREA")
            made.append(light)
            light[TAG] = "light_portal"
            light.shape = "RECTANGLE"
            light.size, light.size_y = sx, sy
            light.cycles.is_portal = True
            ob = bpy.data.objects.new(f"{OBJECT} {i + 1} (new)", light)
            made.append(ob)
            ob[TAG] = "light_portal"
            ob["area"] = sx * sy
            ob.matrix_world = m
            coll.objects.link(ob)
            objs.append(ob)
    except BaseException:
        for idb in reversed(made):
            kind = bpy.data.objects if isinstance(idb, bpy.types.Object) else (
                bpy.data.lights if isinstance(idb, bpy.types.Light) else bpy.data.collections)
            kind.remove(idb)
        raise
    remove_light_portals(COLLECTION)
    coll.name = COLLECTION
    for i, ob in enumerate(objs):
        ob.name = ob.data.name = f"{OBJECT} {i + 1}"
    scene.collection.children.link(coll)
    return objs


def world_gives_light(scene) -> bool:
    """Whether the scene's world emits: a Background reaching the output with some strength."""
    world = scene.world
    if world is None:
        return False
    nt = world.node_tree
    if nt is None:
        return max(world.color) > 0
    for node in nt.nodes:
        if node.type != "BACKGROUND" or not any(link.to_node.type == "OUTPUT_WORLD" for out in node.outputs
                                                 for link in out.links):
            continue
        strength, color = node.inputs["Strength"], node.inputs["Color"]
        if (strength.is_linked or strength.default_value > 0) and (color.is_linked or max(color.default_value[:3]) > 0):
            return True
    return False


def find_openings(context, scene=None, min_size=None, **overrides):
    """The scene's openings: ``(core.LightPortals, angle)`` (``angle`` also its ``frame``). ``overrides`` are
    :class:`core.Settings` keywords (the command line's).

    For a building square to the world's axes (``angle`` 0), those of its extraction with
    ``border="empty"`` (the remembered one if nothing changed); for one turned about z by
    ``angle`` radians (:func:`core.wall_frame`), measured in its own frame
    (:func:`core.extract_light_portals`), the extraction's settings applied there. Each
    rectangle is snapped to the scene's triangles."""
    scene = scene or context.scene
    overrides = {"border": "empty", **overrides}
    prepared = session.prepare(context, scene, **overrides)
    settings, vertices, triangles, _ = prepared
    angle = core.wall_frame(vertices, triangles)
    if angle != 0.0:
        return core.extract_light_portals(vertices, triangles, settings, min_size=min_size, angle=angle,
                                          rays=session.ray_backend()), angle
    ex, vertices, triangles = session.current(context, scene, prepared=prepared, **overrides)
    rays = session.ray_scene(vertices, triangles)
    return core.light_portals(ex.analysis, min_size=min_size, mesh=rays), angle


def make_light_portals(context, scene=None, min_size=None, **overrides):
    """Find the openings and make the portal lights; refuses where the world gives no light.

    Returns (objects, LightPortals). Raises ValueError with a message for the
    info area: no light from the world, or no opening to it. Then nothing is made.
    """
    scene = scene or context.scene
    if not world_gives_light(scene):
        raise ValueError(f"The world of scene '{scene.name}' gives no light (no world, or a black or "
                         "zero-strength background): light portals only guide the world's light, none made")
    found, _ = find_openings(context, scene, min_size, **overrides)
    if not found.exterior:
        raise ValueError(f"No opening to the world in scene '{scene.name}' (a closed scene, or "
                         "openings under the minimum size): no light portal made")
    return build_light_portals(scene, found.exterior), found


def glass_note(scene) -> str:
    """'' or a warning: see-through objects whose Shadow ray visibility is on. Cycles' shadow rays
    stop at glass, so a portal over a glazed window guides no light through it (measured on the
    issue's room with a Glass pane: the same error as no portal at 32 samples, half the light)."""
    names = sorted(o.name for o in scene.objects if o.type == "MESH" and o.visible_shadow
                   and any(scene_mod.see_through(slot.material) for slot in o.material_slots))
    if not names:
        return ""
    shown = scene_mod.first_names(names)
    return (f"; {len(names)} see-through object{'s' if len(names) != 1 else ''} ({shown}) stop Cycles' "
            "shadow rays: turn off their Shadow ray visibility (Object > Visibility) so the portals' light "
            "passes the glass")


def frame_note(found) -> str:
    """'' or how the openings were measured, for a turned building."""
    if not found.frame:
        return ""
    return f"; measured square to the walls, turned {np.degrees(found.frame):.2f} degrees about Z"


class OPENPORTALS_OT_light_portals(bpy.types.Operator):
    """Make a Cycles light portal (an area light marked Portal) over every window and door to the world"""

    bl_idname = "openportals.light_portals"
    bl_label = "Make Light Portals"
    bl_options = {"REGISTER", "UNDO"}

    min_size: FloatProperty(name="Smallest Opening", default=0.0, min=0.0, subtype="DISTANCE",
                            description="Openings with a side shorter than this are skipped (0: two voxels)")

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def execute(self, context):
        try:
            with reporting(self):
                objs, found = make_light_portals(context, min_size=self.min_size or None)
        except Refused:
            return {"CANCELLED"}
        glass = glass_note(context.scene)
        self.report({"WARNING"} if glass else {"INFO"},
                    f"OpenPortals: {len(objs)} light portal{'s' if len(objs) != 1 else ''} "
                    f"({len(found.interior)} interior openings not used){frame_note(found)}{glass}")
        return {"FINISHED"}


def register():
    bpy.utils.register_class(OPENPORTALS_OT_light_portals)


def unregister():
    bpy.utils.unregister_class(OPENPORTALS_OT_light_portals)
