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
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from mathutils import Matrix, Vector

from .. import core
from ..core.lights.merge import merged_by_wall
from ..core.lights.rooms import openings_of_rooms
from . import scene as scene_mod
from . import session, world_sampling
from . import sun as sun_mod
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

    :func:`core.extract_light_portals` with the extraction's settings and ``border="empty"``:
    it chooses the frame to measure in; on the world's axes it reuses the remembered
    extraction if nothing changed. Each rectangle is snapped to the scene's triangles."""
    scene = scene or context.scene
    overrides = {"border": "empty", **overrides}
    prepared = session.prepare(context, scene, **overrides)
    settings, vertices, triangles, _ = prepared

    def square():
        ex, v, t = session.current(context, scene, prepared=prepared, **overrides)
        return ex.analysis, session.ray_scene(v, t)

    found = core.extract_light_portals(vertices, triangles, settings, min_size=min_size,
                                       rays=session.ray_backend(), analysis=square)
    return found, found.frame


def make_light_portals(context, scene=None, min_size=None, merge_walls=False, keep=None, allow_sun=False,
                       **overrides):
    """Find the openings and make the portal lights; refuses where the world gives no light.

    ``keep``: None, or a callable that takes the LightPortals found and returns those to make
    (:func:`rooms_keep`). With ``merge_walls`` the openings of each wall get one portal over them all
    (:func:`core.lights.merge.merged_by_wall`). Returns (objects, LightPortals), kept and merged if asked.
    Raises ValueError with a message for the info area: no light from the world, no opening to
    it, or a sun in the world's image (portals make a sunlit image noisier, measured 0.70-0.82x at
    equal time), unless ``allow_sun`` (the caller takes the sun into a lamp: Sun as a Lamp). Then
    nothing is made.
    """
    scene = scene or context.scene
    if not world_gives_light(scene):
        raise ValueError(f"The world of scene '{scene.name}' gives no light (no world, or a black or "
                         "zero-strength background): light portals only guide the world's light, none made")
    found_sun = None if allow_sun else sun_mod.world_sun(scene)
    if found_sun is not None and found_sun.kind == "image":
        raise ValueError(sun_mod.sun_refusal(scene, found_sun))
    found, _ = find_openings(context, scene, min_size, **overrides)
    if not found.exterior:
        raise ValueError(f"No opening to the world in scene '{scene.name}' (a closed scene, or "
                         "openings under the minimum size): no light portal made")
    if keep is not None:
        found = keep(found)
    if merge_walls:
        found = merged_by_wall(found)
    return build_light_portals(scene, found.exterior), found


def see_through_panes(scene) -> list:
    """Names of the scene's see-through mesh objects (glass) whose Shadow ray visibility is on.

    Cycles' shadow rays stop at them, so a portal over a glazed window guides no light through
    it (measured on the benchmark's room with a Glass pane: the same error as no portal at 32
    samples, half the light)."""
    return sorted(o.name for o in scene.objects if o.type == "MESH" and o.visible_shadow
                  and any(scene_mod.see_through(slot.material) for slot in o.material_slots))


def glass_note(scene) -> str:
    """'' or a warning: the :func:`see_through_panes` that stop the portals' light."""
    names = see_through_panes(scene)
    if not names:
        return ""
    shown = scene_mod.first_names(names)
    return (f"; {len(names)} see-through object{'s' if len(names) != 1 else ''} ({shown}) stop Cycles' "
            "shadow rays: turn off their Shadow ray visibility (Object > Visibility) so the portals' light "
            "passes the glass, or redo with Let Light Portals Through Glass")


def let_light_through(scene) -> list:
    """Turn off Shadow ray visibility on the :func:`see_through_panes` (nothing else of them
    changes); returns their names."""
    names = see_through_panes(scene)
    for name in names:
        scene.objects[name].visible_shadow = False
    return names


def through_note(names) -> str:
    """'' or what :func:`let_light_through` changed, for the report."""
    if not names:
        return ""
    return (f"; Shadow ray visibility turned off on {len(names)} see-through object{'s' if len(names) != 1 else ''} "
            f"({scene_mod.first_names(names)}) so the portals' light passes the glass")


ROOMS = (("ALL", "All Rooms", "A portal over every opening to the world"),
         ("CAMERA", "The Camera's Room", "Only the openings of the room the scene's camera stands in"),
         ("COLLECTION", "A Collection's Rooms", "Only the openings of the rooms the collection's objects are in"))


def _world_box(ob):
    corners = [ob.matrix_world @ Vector(c) for c in ob.bound_box]
    return tuple(min(c[k] for c in corners) for k in range(3)), tuple(max(c[k] for c in corners) for k in range(3))


def rooms_keep(scene, rooms="CAMERA", collection="", reach=0):
    """(keep, results) for :func:`make_light_portals`: ``keep`` keeps the openings of the camera's
    room (``rooms`` "CAMERA") or of the rooms ``collection``'s objects are in ("COLLECTION"), and
    of the rooms up to ``reach`` doors beyond (:func:`core.lights.rooms.openings_of_rooms`);
    ``results`` gets its Rooms. Raises ValueError (nothing made) without a camera or collection,
    or when no opening is kept."""
    if rooms == "CAMERA":
        if scene.camera is None:
            raise ValueError(f"Scene '{scene.name}' has no camera: no room to keep the openings of")
        what, points, boxes = f"the camera's room ('{scene.camera.name}')", None, ()
    else:
        coll = bpy.data.collections.get(collection)
        obs = [] if coll is None else [o for o in coll.all_objects if o.type in {"MESH", "CURVE", "EMPTY", "LIGHT"}]
        if not obs:
            raise ValueError(f"No collection '{collection}' with objects in it: no room to keep the openings of")
        what, points, boxes = f"the rooms of collection '{collection}'", (), [_world_box(o) for o in obs]
    results = []

    def keep(found):
        at = [tuple(scene.camera.matrix_world.translation)] if points is None else points
        r = openings_of_rooms(found, points=at, boxes=boxes, reach=reach)
        results.append((r, what))
        if not r.kept.exterior:
            beyond = f" or {reach} doors beyond" if reach else ""
            raise ValueError(f"None of the {len(r.skipped)} openings to the world is in {what}{beyond}: "
                             "no light portal made (raise Doors Beyond)")
        return r.kept

    return keep, results


def rooms_note(results) -> str:
    """'' or what :func:`rooms_keep` skipped, for the report."""
    if not results:
        return ""
    r, what = results[-1]
    if not r.skipped:
        return f"; every opening is in {what}"
    at = ", ".join("(" + ", ".join(f"{x:.2f}" for x in s.centre) + ")" for s in r.skipped[:3])
    more = "" if len(r.skipped) <= 3 else f" and {len(r.skipped) - 3} more"
    return (f"; {len(r.skipped)} opening{'s' if len(r.skipped) != 1 else ''} to the world skipped, not in {what}: "
            f"at {at}{more}")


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
    through_glass: BoolProperty(
        name="Let Light Portals Through Glass", default=False,
        description="Turn off Shadow ray visibility on the see-through objects (glass) that stop Cycles' shadow "
                    "rays, so the portals' light passes them; nothing else of them changes, and Undo restores it")
    merge_walls: BoolProperty(
        name="One Portal per Wall", default=False,
        description="One portal over all the openings of each wall instead of one per opening")
    sun_lamp: BoolProperty(
        name="Sun as a Lamp", default=False,
        description="Where the world's image has a sun, which light portals make noisier (0.70-0.82x at equal "
                    "time; without this option none are made there), take it out of the world (a copy of the "
                    "image with the sun painted out) into a Sun lamp aimed at it, so the portals guide the sky "
                    "alone (1.01-1.45x); the user's image stays, and Undo restores it")
    rooms: EnumProperty(
        name="Rooms", items=ROOMS, default="ALL",
        description="Portals over the openings of every room, or only of the camera's room or a collection's rooms "
                    "(the rooms: the empty space between doors); the report names the openings skipped")
    rooms_collection: StringProperty(
        name="Collection", default="",
        description="The collection whose objects' rooms get portals (Rooms: A Collection's)")
    rooms_reach: IntProperty(name="Doors Beyond", default=0, min=0, max=16,
                             description="Also the rooms this many doors beyond those (0: those rooms alone)")
    world_sampling: BoolProperty(
        name="Tune World Sampling", default=False,
        description="Set the world sampling measured best with portals: a plain-colour world's Sampling None "
                    "(1.45x at equal time, against 0.99 on Automatic), a Sky Texture's Manual 256 map (1.54x, "
                    "against 1.44) and no sun-disc flag where no disc is drawn (15-20 % less noise); path guiding off "
                    "(on top of portals 0.77-0.89x); an image's world left as it is. The world is shared by the "
                    "scenes using it; reported, and Undo restores it")

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def execute(self, context):
        results = []
        try:
            with reporting(self):
                keep = None
                if self.rooms != "ALL":
                    keep, results = rooms_keep(context.scene, self.rooms, self.rooms_collection, self.rooms_reach)
                found_sun = sun_mod.world_sun(context.scene)  # once: the refusal below finds it again, and says why
                safe = self.sun_lamp or found_sun is None or found_sun.kind != "image"
                objs, found = make_light_portals(context, min_size=self.min_size or None, merge_walls=self.merge_walls,
                                                 keep=keep, allow_sun=safe)
        except Refused:
            return {"CANCELLED"}
        tuned = ""
        if self.world_sampling:
            tuned = world_sampling.tuned_note(context.scene, world_sampling.tune_world_sampling(context.scene))
        glass = through_note(let_light_through(context.scene)) if self.through_glass else glass_note(context.scene)
        warn = bool(glass) and not self.through_glass
        if self.sun_lamp and found_sun is not None and found_sun.kind == "image":
            sun = sun_mod.sun_as_lamp(context.scene, found_sun)
        else:
            sun = sun_mod.sun_note(found_sun)
            warn = warn or bool(sun)
        self.report({"WARNING"} if warn else {"INFO"},
                    f"OpenPortals: {len(objs)} light portal{'s' if len(objs) != 1 else ''}"
                    f"{' (one per wall)' if self.merge_walls else ''} "
                    f"({len(found.interior)} interior openings not used){frame_note(found)}{rooms_note(results)}"
                    f"{glass}{sun}{tuned}")
        return {"FINISHED"}


def register():
    bpy.utils.register_class(OPENPORTALS_OT_light_portals)


def unregister():
    bpy.utils.unregister_class(OPENPORTALS_OT_light_portals)
