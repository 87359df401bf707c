"""The scene's OpenPortals settings: one PropertyGroup, turned into the core's one
:class:`core.Settings` (checked there, once) by :meth:`OpenPortalsSettings.to_settings`."""

import json
import types

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from .. import core
from ..core.options import OPTIONS


def _declared(name, **extra) -> dict:
    """The keywords of a bpy property for the setting ``name`` as :mod:`core.options` declares it."""
    o = OPTIONS[name]
    kw = dict(name=o.label, description=o.help, default=o.default)
    if o.choices:
        kw.update(items=[(v.upper(), label, text) for v, label, text in o.choices], default=o.default.upper())
    for key, value in (("min", o.minimum), ("max", o.maximum), ("soft_max", o.soft_maximum)):
        if value is not None:
            kw[key] = value
    kw.update(extra)
    return kw

#: The extension's package (``bl_ext.<repo>.openportals``): what Blender keys its preferences by.
PACKAGE = __package__.rpartition(".")[0]


def _merge_changed(props, context):
    """The Merge slider re-cuts the shown extraction (no new extraction): the overlay and the
    portal objects follow at once; the ray bundle's routes are dropped with the old regions."""
    import time

    from . import objects, session

    scene = props.id_data
    ex = session.recut(scene, float(props.merge))
    if ex is None:
        return  # nothing extracted yet: the next extraction uses the new level
    t = time.perf_counter()
    objects.build(scene, ex)
    stats = dict(props.stats, **ex.stats)
    stats["seconds"] = dict(ex.stats["seconds"], blender_data=round(time.perf_counter() - t, 4))
    props.stats_json = json.dumps(stats)
    props.ray_stats_json = ""


class OpenPortalsPreferences(bpy.types.AddonPreferences):
    bl_idname = PACKAGE

    threads: IntProperty(**_declared("threads"))

    def draw(self, context):
        self.layout.prop(self, "threads")


def threads_preference():
    """The thread count the user chose (None: every core, also where the add-on is not enabled
    through Blender's preferences, e.g. under the bpy module)."""
    addon = bpy.context.preferences.addons.get(PACKAGE)
    n = int(addon.preferences.threads) if addon is not None and addon.preferences is not None else 0
    return n or None


def _is_mesh_like(_self, obj):
    return obj.type in {"MESH", "CURVE", "SURFACE", "FONT", "META", "EMPTY"}


class OpenPortalsSettings(bpy.types.PropertyGroup):
    size_mode: EnumProperty(
        name="Grid Size", default="RESOLUTION",
        items=[("RESOLUTION", "Resolution", "Number of voxels along the longest side of the bounds"),
               ("VOXEL_SIZE", "Voxel Size", "Side of one voxel in scene units"),
               ("OPENING", "Narrowest Opening",
                "The resolution that keeps an opening this wide open (three voxels across it), "
                "within the memory budget")])
    resolution: IntProperty(**_declared("resolution"))
    # A length must be > 0; the panel's smallest step stands for that bound.
    narrowest_opening: FloatProperty(**_declared("narrowest_opening", min=1e-4, subtype="DISTANCE", unit="LENGTH"))
    voxel_size: FloatProperty(**_declared("voxel_size", min=1e-6, soft_min=0.001, subtype="DISTANCE", unit="LENGTH"))
    memory_budget_mb: FloatProperty(**_declared("budget_mb", min=1.0))
    border: EnumProperty(**_declared("border"))
    fill: BoolProperty(**_declared("fill"))
    reachable: EnumProperty(
        name="Empty Space", default="COUNTED",
        items=[("COUNTED", "Camera/Lights, else Largest",
                "The empty space 6-connected to the camera or a visible light, else the largest connected "
                "space; the air sealed inside columns, walls and closed boxes is left out (counted as sealed)"),
               ("ALL", "All", "Every empty voxel (the paper), sealed pockets included"),
               ("CURSOR", "Reachable from Cursor", "Only empty space 6-connected to the 3D cursor"),
               ("CAMERA_LIGHTS", "Reachable from Camera/Lights",
                "Only empty space 6-connected to the scene camera or a visible light")])
    labeling: EnumProperty(**_declared("labeling"))
    # merge, bounds_object: added by register() (callback_properties)
    source: EnumProperty(
        name="Objects", default="VISIBLE",
        items=[("VISIBLE", "Visible Meshes", "Every visible mesh of the view layer, instances expanded"),
               ("COLLECTION", "Collection", "Only the objects of a chosen collection")])
    collection: PointerProperty(name="Collection", type=bpy.types.Collection)
    skip_see_through: BoolProperty(
        name="Glass Is Open", default=True,
        description="Leave out the faces of see-through materials (a Glass, Transparent or Refraction BSDF, "
                    "or a Principled BSDF with Transmission or Alpha, at the material output): a glazed window "
                    "is an opening for light and rays")
    # Diagnostics
    ray_origin: EnumProperty(
        name="Origin", default="CURSOR",
        items=[("CURSOR", "3D Cursor", "Rays start at the 3D cursor"),
               ("OBJECT", "Active Object", "Rays start at the active (selected) object")])
    ray_strategy: EnumProperty(
        name="Strategy", default="LOCAL",
        items=[("LOCAL", "Local Sphere", "Uniform directions on the sphere around the origin"),
               ("HEMISPHERE", "Local Hemisphere",
                "Uniform directions on the hemisphere around the origin's Z axis (cursor or object rotation)"),
               ("PORTAL", "Portals", "Through the portals of the origin's region, area-weighted")])
    ray_count: IntProperty(name="Rays", default=128, min=1, max=100000)
    ray_seed: IntProperty(name="Seed", default=0, min=0)
    ray_radius: FloatProperty(name="Ray Radius", default=0.0, min=0.0, subtype="DISTANCE",
                              description="Thickness of the drawn rays (0: a fraction of the voxel size)")
    # Results of the last runs (JSON), shown on the panel
    stats_json: StringProperty(name="Statistics", default="")
    ray_stats_json: StringProperty(name="Ray Statistics", default="")
    show_stages: BoolProperty(name="Time per Stage", default=False)

    def to_settings(self, bounds=None, seeds=None, **overrides) -> core.Settings:
        """The core's :class:`core.Settings` for these properties (the command line passes its
        arguments as ``overrides``, the core checks the result once). ``bounds`` and ``seeds``
        are what the scene gives (the bounds object's box, the camera and lights)."""
        kw = dict(resolution=int(self.resolution), padding=1,
                  voxel_size=float(self.voxel_size) if self.size_mode == "VOXEL_SIZE" else None,
                  narrowest_opening=float(self.narrowest_opening) if self.size_mode == "OPENING" else None,
                  max_bytes=int(self.memory_budget_mb * 2**20), border=self.border.lower(),
                  labeling=self.labeling.lower(), merge=float(self.merge), fill=bool(self.fill),
                  bounds=bounds, seeds=seeds, space="all" if self.reachable == "ALL" else "reachable",
                  threads=threads_preference())
        kw.update(overrides)
        return core.Settings(**kw)

    @property
    def stats(self):
        return json.loads(self.stats_json) if self.stats_json else {}

    @property
    def ray_stats(self):
        return json.loads(self.ray_stats_json) if self.ray_stats_json else {}


def callback_properties() -> dict:
    """The properties of ``OpenPortalsSettings`` with a Python callback (a poll, an update).

    They are added to the registered class and deleted before the class is unregistered: bpy 4.2
    does not release a callback declared in a class's annotations when the class is unregistered,
    and crashes when the interpreter exits (as a property added afterwards, it is released)."""
    return {"merge": FloatProperty(**_declared("merge", subtype="FACTOR", update=_merge_changed)),
            "bounds_object": PointerProperty(name="Bounds", type=bpy.types.Object, poll=_is_mesh_like,
                                             description="Optional object whose bounding box is the grid")}


classes = (OpenPortalsPreferences, OpenPortalsSettings)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    for name, prop in callback_properties().items():
        setattr(OpenPortalsSettings, name, prop)
    bpy.types.Scene.openportals = PointerProperty(type=OpenPortalsSettings)
    # Progress of a running extraction: window-manager state, never saved, never undone.
    bpy.types.WindowManager.openportals_progress = FloatProperty(
        name="Progress", default=0.0, min=0.0, max=100.0, subtype="PERCENTAGE")
    bpy.types.WindowManager.openportals_stage = StringProperty(name="Stage", default="")


def unregister():
    del bpy.types.WindowManager.openportals_stage
    del bpy.types.WindowManager.openportals_progress
    del bpy.types.Scene.openportals
    for name in callback_properties():
        delattr(OpenPortalsSettings, name)
    for c in reversed(classes):
        bpy.utils.unregister_class(c)


def release_at_exit():
    """At exit under the bpy module, after :func:`unregister`: bpy 4.2 frees Blender when the
    ``bpy`` module object is freed, and keeps an unregistered PropertyGroup class alive; its
    Python functions (their module's globals) then keep ``bpy`` alive past the interpreter, and
    the process crashes in Blender's static destructors (SIGSEGV). Drop them from the class; the
    process is ending, the class is not used again."""
    for name, value in list(vars(OpenPortalsSettings).items()):
        if isinstance(value, (types.FunctionType, property)):
            delattr(OpenPortalsSettings, name)
