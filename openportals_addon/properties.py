"""The scene's OpenPortals settings: one PropertyGroup, turned into the core's one
:class:`core.Settings` (checked there, once) by :meth:`OpenPortalsSettings.to_settings`."""

import json

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from .. import core

#: The extension's package (``bl_ext.<repo>.openportals``): what Blender keys its preferences by.
PACKAGE = __package__.rpartition(".")[0]


class OpenPortalsPreferences(bpy.types.AddonPreferences):
    bl_idname = PACKAGE

    threads: IntProperty(name="Threads", default=0, min=0, max=256,
                         description="Cores for the analysis (0: every core); large grids then sweep in worker "
                                     "processes. The result is the same for any count")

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
    resolution: IntProperty(name="Resolution", default=core.Settings.resolution, min=1, soft_max=512, max=32767,
                            description="Voxels along the longest side of the bounds")
    narrowest_opening: FloatProperty(name="Narrowest Opening", default=0.3, min=1e-4, subtype="DISTANCE",
                                     unit="LENGTH",
                                     description="Width of the narrowest door, gap or window that must stay open")
    voxel_size: FloatProperty(name="Voxel Size", default=0.1, min=1e-6, soft_min=0.001,
                              subtype="DISTANCE", unit="LENGTH", description="Side of one voxel")
    memory_budget_mb: FloatProperty(name="Memory Budget (MB)", default=2048.0, min=1.0,
                                    description="Refuse grids whose estimated peak memory exceeds this")
    border: EnumProperty(
        name="Border", default="EMPTY",
        items=[("EMPTY", "Empty", "Outside the grid is empty space (the paper's convention)"),
               ("SOLID", "Solid", "Outside the grid is scene: closes open scenes")])
    fill: BoolProperty(name="Fill Solids", default=False,
                       description="Treat meshes as closed solids: their inside is scene too")
    reachable: EnumProperty(
        name="Empty Space", default="ALL",
        items=[("ALL", "All", "Every empty voxel (the paper)"),
               ("CURSOR", "Reachable from Cursor", "Only empty space 6-connected to the 3D cursor"),
               ("CAMERA_LIGHTS", "Reachable from Camera/Lights",
                "Only empty space 6-connected to the scene camera or a visible light")])
    labeling: EnumProperty(
        name="Labeling", default="FOREST",
        items=[("FOREST", "Opening Forest", "Regions grown from the opening forest (Definition 9)"),
               ("OPENING", "Opening", "Regions of constant opening (Definition 6)"),
               ("WATERSHED", "Watershed", "The opening map flooded from the region roots (the paper's future work)")])
    merge: FloatProperty(
        name="Merge", default=core.DEFAULT_MERGE, min=0.0, max=1.0, subtype="FACTOR",
        description="Merge the paper's regions into the spaces a person would name: two regions join when the "
                    "widest ball passing between them is more than (1 - Merge) times the larger one's "
                    "(0: the paper's regions)")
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
    bounds_object: PointerProperty(name="Bounds", type=bpy.types.Object, poll=_is_mesh_like,
                                   description="Optional object whose bounding box is the grid")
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
                  bounds=bounds, seeds=seeds,
                  threads=threads_preference())
        kw.update(overrides)
        return core.Settings(**kw)

    @property
    def stats(self):
        return json.loads(self.stats_json) if self.stats_json else {}

    @property
    def ray_stats(self):
        return json.loads(self.ray_stats_json) if self.ray_stats_json else {}


classes = (OpenPortalsPreferences, OpenPortalsSettings)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.openportals = PointerProperty(type=OpenPortalsSettings)
    # Progress of a running extraction: window-manager state, never saved, never undone.
    bpy.types.WindowManager.openportals_progress = FloatProperty(
        name="Progress", default=0.0, min=0.0, max=100.0, subtype="PERCENTAGE")
    bpy.types.WindowManager.openportals_stage = StringProperty(name="Stage", default="")


def unregister():
    del bpy.types.WindowManager.openportals_stage
    del bpy.types.WindowManager.openportals_progress
    del bpy.types.Scene.openportals
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
