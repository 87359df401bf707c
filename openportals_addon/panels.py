"""The sidebar panels (View3D > Sidebar > OpenPortals): settings, run, statistics, diagnostics."""

import bpy

from .. import core

SIZE_PROPERTY = {"RESOLUTION": "resolution", "VOXEL_SIZE": "voxel_size", "OPENING": "narrowest_opening"}


class _Base:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "OpenPortals"


class OPENPORTALS_PT_main(_Base, bpy.types.Panel):
    bl_label = "OpenPortals"

    def draw(self, context):
        p = context.scene.openportals
        wm = context.window_manager
        col = self.layout.column()
        col.use_property_split = True
        col.use_property_decorate = False
        col.prop(p, "size_mode")
        col.prop(p, SIZE_PROPERTY[p.size_mode])
        col.prop(p, "memory_budget_mb")
        col.prop(p, "border")
        col.prop(p, "labeling")
        col.prop(p, "merge", slider=True)
        col.prop(p, "fill")
        col.prop(p, "reachable")
        col.prop(p, "source")
        if p.source == "COLLECTION":
            col.prop(p, "collection")
        col.prop(p, "skip_see_through")
        col.prop(p, "bounds_object")
        if wm.openportals_stage:
            self.layout.prop(wm, "openportals_progress", text=f"{wm.openportals_stage.title()} (Esc cancels)",
                             slider=True)
        self.layout.operator("openportals.extract", icon="VIEW_PERSPECTIVE")
        self.layout.operator("openportals.light_portals", icon="LIGHT_AREA")
        self.layout.operator("openportals.export", icon="EXPORT")


class OPENPORTALS_PT_stats(_Base, bpy.types.Panel):
    bl_label = "Statistics"
    bl_parent_id = "OPENPORTALS_PT_main"

    def draw(self, context):
        p = context.scene.openportals
        s = p.stats
        col = self.layout.column(align=True)
        if not s:
            col.label(text="No run yet")
            return
        sh = s["shape"]
        col.label(text=f"Grid {sh[0]} x {sh[1]} x {sh[2]}, voxel {s['voxel_size']:.4g}")
        col.label(text=f"{s['regions']} regions, {s['portals']} portals ({s['portal_polygons']} polygons)")
        if s.get("sealed_regions"):
            col.label(text=f"{s['sealed_regions']} of them sealed (no portal: Fill Solids fills hollow objects)")
        if s.get("merge"):
            col.label(text=f"merged from {s.get('paper_regions', '?')} regions of the paper (Merge {s['merge']:.2f})")
        col.label(text=f"Memory: peak ~{s['memory_mb']:.0f} MB, kept {s.get('result_mb', 0):.0f} MB")
        col.label(text=f"{s['triangles']} triangles of {s.get('objects', 0)} objects")
        if s.get("skipped"):
            col.label(text=s["skipped"].capitalize(), icon="ERROR")
        col.label(text=f"Total {s['seconds']['total']:.2f} s")
        col.prop(p, "show_stages")
        if p.show_stages:
            for k, x in s["seconds"].items():
                col.label(text=f"  {k}: {x:.3f} s")


class OPENPORTALS_PT_diagnostics(_Base, bpy.types.Panel):
    bl_label = "Ray Bundle"
    bl_parent_id = "OPENPORTALS_PT_main"

    def draw(self, context):
        p = context.scene.openportals
        col = self.layout.column()
        col.use_property_split = True
        col.prop(p, "ray_origin")
        col.prop(p, "ray_strategy")
        col.prop(p, "ray_count")
        col.prop(p, "ray_seed")
        col.prop(p, "ray_radius")
        self.layout.operator("openportals.ray_bundle", icon="LIGHT_SUN")
        backend = "Embree" if core.rays.embree_available() else "Blender BVHTree (no embreex wheel here)"
        self.layout.label(text=f"Rays: {backend}")
        s = p.ray_stats
        if s:
            box = self.layout.box().column(align=True)
            box.label(text=f"{s['rays']} rays from region {s['origin_region']} ({s['strategy']})")
            box.label(text=f"Leave the region: {100 * s['fraction_left']:.1f}%")
            box.label(text=f"Hit geometry first: {s['hit_first']}")
            box.label(text=f"Left the grid: {s['escaped_grid']}")
            if s.get("shadow"):
                box.label(text="The origin is in a shadow: no ray can pass its portals", icon="ERROR")
            for lab, n in s["neighbours"].items():
                box.label(text=f"  reach region {lab}: {n}")


def _menu_object(self, context):
    # Menu search (F3) finds operators that are in a menu.
    self.layout.separator()
    self.layout.operator("openportals.extract", icon="VIEW_PERSPECTIVE")
    self.layout.operator("openportals.ray_bundle", icon="LIGHT_SUN")


def _menu_export(self, context):
    self.layout.operator("openportals.export", text="OpenPortals Portals (.ply, .json, .gltf)")


classes = (OPENPORTALS_PT_main, OPENPORTALS_PT_stats, OPENPORTALS_PT_diagnostics)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.VIEW3D_MT_object.append(_menu_object)
    bpy.types.TOPBAR_MT_file_export.append(_menu_export)


def unregister():
    bpy.types.TOPBAR_MT_file_export.remove(_menu_export)
    bpy.types.VIEW3D_MT_object.remove(_menu_object)
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
