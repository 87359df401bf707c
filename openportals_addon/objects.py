"""Blender data from a :class:`core.Extraction`: portal objects, region overlays, materials, rays.

All data of a run is made at once, on the main thread, into a fresh collection; only when
everything exists is the previous "OpenPortals" collection removed and the new one put in its
place, so a failure leaves the scene as it was and a rerun never duplicates.
"""

import contextlib
import json

import bpy
import numpy as np

from .. import core
from ..core.io.graph import portal_name
from .scene import TAG

COLLECTION = "OpenPortals"
PORTALS = "OpenPortals Portals"
OVERLAY = "OpenPortals Regions"
RAYS = "OpenPortals Rays"
MAT_OVERLAY = "OpenPortals Regions"
MAT_PORTAL = "OpenPortals Portal"
MAT_RAYS = "OpenPortals Rays"
#: Colour of each ray outcome (:data:`core.OUTCOMES`: hit geometry first, entered a neighbour,
#: left the grid).
OUTCOME_COLORS = {"hit": (0.8, 0.08, 0.05, 1.0), "neighbour": (0.1, 0.75, 0.15, 1.0),
                  "escaped": (0.1, 0.35, 0.9, 1.0)}


class _Made:
    """Every datablock made so far, to remove them all if the run fails."""

    def __init__(self):
        self.ids = []
        self.names = []  # (idblock, wanted name): renamed once the old data is gone

    def add(self, idblock):
        self.ids.append(idblock)
        return idblock

    def remove_all(self):
        for idb in reversed(self.ids):
            with contextlib.suppress(ReferenceError):  # already gone with its owner
                _remove_id(idb)
        self.ids.clear()


def _remove_id(idb):
    coll = {bpy.types.Object: bpy.data.objects, bpy.types.Mesh: bpy.data.meshes,
            bpy.types.Material: bpy.data.materials, bpy.types.Collection: bpy.data.collections,
            bpy.types.Curves: bpy.data.hair_curves, bpy.types.Curve: bpy.data.curves}
    for t, c in coll.items():
        if isinstance(idb, t):
            c.remove(idb)
            return


def _mesh(name, polys, made):
    verts, faces = core.io.polygons.mesh_arrays(polys)
    if len(verts):
        verts, inv = np.unique(np.round(verts, 9), axis=0, return_inverse=True)
        faces = inv.reshape(-1)[faces]
    me = made.add(bpy.data.meshes.new(name))
    me[TAG] = "mesh"
    made.names.append((me, name))
    me.vertices.add(len(verts))
    me.vertices.foreach_set("co", verts.astype(np.float32).ravel())
    me.loops.add(faces.size)
    me.loops.foreach_set("vertex_index", faces.astype(np.int32).ravel())
    me.polygons.add(len(faces))
    me.polygons.foreach_set("loop_start", np.arange(0, faces.size, 4, dtype=np.int32))
    me.update()
    return me


def _mesh_ngons(name, ng, made):
    verts = ng.vertices
    idx = np.arange(len(verts))
    if len(verts):
        verts, inv = np.unique(np.round(verts, 9), axis=0, return_inverse=True)
        idx = inv.reshape(-1)
    me = made.add(bpy.data.meshes.new(name))
    me[TAG] = "mesh"
    made.names.append((me, name))
    me.vertices.add(len(verts))
    me.vertices.foreach_set("co", verts.astype(np.float32).ravel())
    me.loops.add(len(idx))
    me.loops.foreach_set("vertex_index", idx.astype(np.int32))
    me.polygons.add(len(ng))
    starts = np.r_[0, np.cumsum(ng.sizes)[:-1]] if len(ng) else np.zeros(0)
    me.polygons.foreach_set("loop_start", starts.astype(np.int32))
    me.update()
    return me


def _ngons_select(ng, mask):
    ends = np.cumsum(ng.sizes)
    keep = np.repeat(mask, ng.sizes)
    return core.io.NGons(ng.vertices[keep], ng.sizes[mask], ng.axis[mask], ng.normal[mask], ng.group[mask],
                          ng.area[mask]) if len(ends) else ng


def _attr(me, name, kind, domain, values):
    a = me.attributes.new(name, kind, domain)
    key = {"INT": "value", "FLOAT": "value", "FLOAT_COLOR": "color", "BYTE_COLOR": "color"}[kind]
    dtype = np.int32 if kind == "INT" else np.float32
    a.data.foreach_set(key, np.ascontiguousarray(values, dtype).ravel())
    return a


def _attribute_material(name, attribute, made, alpha=1.0, emission=0.0):
    """A material showing a colour attribute in EEVEE, Cycles and Material Preview."""
    mat = bpy.data.materials.get(name)
    if mat is not None and mat.get(TAG):
        return mat
    mat = made.add(bpy.data.materials.new(name))
    mat[TAG] = "material"
    if mat.node_tree is None:  # Blender < 5 makes materials without nodes
        mat.use_nodes = True
    nt = mat.node_tree
    bsdf = next(n for n in nt.nodes if n.type == "BSDF_PRINCIPLED")
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_type = "GEOMETRY"
    attr.attribute_name = attribute
    attr.location = (-300, 200)
    nt.links.new(attr.outputs["Color"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.8
    if emission:
        nt.links.new(attr.outputs["Color"], bsdf.inputs["Emission Color"])
        bsdf.inputs["Emission Strength"].default_value = emission
    if alpha < 1.0:
        bsdf.inputs["Alpha"].default_value = alpha
        if hasattr(mat, "surface_render_method"):
            mat.surface_render_method = "BLENDED"
    mat.diffuse_color = (0.8, 0.8, 0.8, alpha)
    return mat


def _object(name, data, coll, made, kind):
    ob = made.add(bpy.data.objects.new(name, data))
    ob[TAG] = kind
    made.names.append((ob, name))
    coll.objects.link(ob)
    return ob


def remove_collection(name=COLLECTION):
    """Remove a collection made by the add-on with its objects, meshes and child collections."""
    coll = bpy.data.collections.get(name)
    if coll is None or not coll.get(TAG):
        return
    for child in list(coll.children):
        remove_collection(child.name)
    for ob in list(coll.objects):
        data = ob.data
        bpy.data.objects.remove(ob)
        if data is not None and data.users == 0 and data.get(TAG):
            _remove_id(data)
    bpy.data.collections.remove(coll)


#: Colours of the region overlay. Blender's default Solid viewport colours a face by its
#: material's viewport colour, not by attributes, so the overlay carries one material per colour
#: of the palette as well as the colour attributes that renders and Material Preview show; both
#: agree. The regions take the palette's colours by size, largest first (its consecutive colours
#: are 137.5 degrees of hue apart), so the rooms one sees never share a hue with each other
#: while small sealed pockets use the later colours.
OVERLAY_COLOURS = 48


def region_slots(regions):
    """(labels + 1,) palette slot per region label (0: no region): 1 for the largest region,
    2 for the next, ..., cycling after :data:`OVERLAY_COLOURS`."""
    count = np.zeros(len(regions) + 1, np.int64)
    for g in regions:
        count[g.label] = g.voxel_count
    order = np.lexsort((np.arange(1, len(count)), -count[1:])) + 1  # largest first, then label
    slots = np.zeros(len(count), np.int64)
    slots[order] = np.arange(len(order)) % OVERLAY_COLOURS + 1
    return slots


def region_palette(regions):
    """(slots, colours): :func:`region_slots` and the (labels + 1, 4) linear RGBA of each label."""
    slots = region_slots(regions)
    return slots, core.io.region_colours_linear(OVERLAY_COLOURS)[slots]


def _overlay_materials(me, made):
    palette = core.io.region_colours_linear(OVERLAY_COLOURS)
    for k in range(OVERLAY_COLOURS):
        mat = _attribute_material(f"{MAT_OVERLAY} {k + 1:02d}", "region_color", made, emission=0.6)
        mat.diffuse_color = tuple(float(x) for x in palette[k + 1])
        me.materials.append(mat)


def _overlay(extraction, root, made, slots, colors):
    """The region overlay: each scene-voxel face coloured by the region of the empty voxel it faces."""
    op = extraction.overlay_polygons
    me = _mesh(OVERLAY, op, made)
    _attr(me, "region", "INT", "FACE", op.group)
    _attr(me, "region_color", "FLOAT_COLOR", "FACE", colors[op.group])
    # Colour attributes proper (solid-mode "Attribute" colouring) live on points or corners.
    _attr(me, "region_color_corner", "BYTE_COLOR", "CORNER", np.repeat(colors[op.group], 4, 0))
    me.color_attributes.active_color_name = "region_color_corner"
    me.color_attributes.render_color_index = me.color_attributes.active_color_index
    # Emission keeps the colours readable inside closed rooms lit by nothing.
    _overlay_materials(me, made)
    me.polygons.foreach_set("material_index", (slots[op.group] - 1).astype(np.int32))
    ov = _object(OVERLAY, me, root, made, "overlay")
    ov["regions"] = len(extraction.regions)
    return ov


def _portal_objects(extraction, pcoll, made, colors):
    """One object per portal, its faces merged into simple polygons."""
    ngons = extraction.portal_ngons
    pmat = _attribute_material(MAT_PORTAL, "portal_color", made, alpha=0.6, emission=0.5)
    vs2 = extraction.grid.voxel_size ** 2
    for i, portal in enumerate(extraction.portals):
        sub = _ngons_select(ngons, ngons.group == i)
        name = portal_name(portal.regions)
        pm = _mesh_ngons(name, sub, made)
        a, b = portal.regions
        nf = len(sub)
        _attr(pm, "portal_id", "INT", "FACE", np.full(nf, i))
        _attr(pm, "region_a", "INT", "FACE", np.full(nf, a))
        _attr(pm, "region_b", "INT", "FACE", np.full(nf, b))
        _attr(pm, "area", "FLOAT", "FACE", sub.area)
        nv = len(pm.vertices)
        # Point-domain copies with glTF's custom-attribute prefix, so they survive export.
        _attr(pm, "_portal_id", "INT", "POINT", np.full(nv, i))
        _attr(pm, "_region_a", "INT", "POINT", np.full(nv, a))
        _attr(pm, "_region_b", "INT", "POINT", np.full(nv, b))
        col = (0.5 * (colors[a] + colors[b])).copy()
        col[3] = 1.0
        _attr(pm, "portal_color", "FLOAT_COLOR", "FACE", np.repeat(col[None], nf, 0))
        pm.materials.append(pmat)
        po = _object(name, pm, pcoll, made, "portal")
        po["portal_id"] = i
        po["regions"] = [int(a), int(b)]
        po["area"] = float(portal.area) * vs2
        po["face_count"] = int(portal.face_count)
        po.color = tuple(float(x) for x in col)


def build(scene, extraction):
    """Make the run's collection (portals, overlay) and put it in place of the previous one.

    Returns the new collection. On any error, everything made is removed and the previous
    collection is untouched.
    """
    made = _Made()
    try:
        root = made.add(bpy.data.collections.new(COLLECTION + " (new)"))
        root[TAG] = "collection"
        pcoll = made.add(bpy.data.collections.new(PORTALS + " (new)"))
        pcoll[TAG] = "collection"
        root.children.link(pcoll)
        slots, colors = region_palette(extraction.regions)
        _overlay(extraction, root, made, slots, colors)
        _portal_objects(extraction, pcoll, made, colors)
        root["stats"] = json.dumps(extraction.stats)
    except BaseException:
        made.remove_all()
        raise
    # Everything exists: swap it in (keeping a previous ray bundle out: it belongs to the old run).
    remove_collection(COLLECTION)
    remove_collection(PORTALS)
    root.name = COLLECTION
    pcoll.name = PORTALS
    for idb, name in made.names:
        idb.name = name
    scene.collection.children.link(root)
    return root


def _outcome_materials(made):
    """One flat material per outcome, for the legacy-curve fallback (no attributes there)."""
    mats = []
    for k in core.OUTCOMES:
        name = f"{MAT_RAYS} {k}"
        mat = bpy.data.materials.get(name)
        if mat is None or not mat.get(TAG):
            mat = made.add(bpy.data.materials.new(name))
            mat[TAG] = "material"
            if mat.node_tree is None:
                mat.use_nodes = True
            bsdf = next(n for n in mat.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
            bsdf.inputs["Base Color"].default_value = OUTCOME_COLORS[k]
            bsdf.inputs["Emission Color"].default_value = OUTCOME_COLORS[k]
            bsdf.inputs["Emission Strength"].default_value = 1.0
            mat.diffuse_color = OUTCOME_COLORS[k]
        mats.append(mat)
    return mats


def _rays_curves(n, pts, outcome, radius, made):
    """Curves data (Blender 4.x hair curves): one two-point curve per ray, curve attributes."""
    cv = made.add(bpy.data.hair_curves.new(RAYS))
    cv[TAG] = "rays"
    cv.add_curves([2] * n)
    cv.position_data.foreach_set("vector", pts.astype(np.float32).ravel())
    rad = cv.attributes.get("radius") or cv.attributes.new("radius", "FLOAT", "POINT")
    rad.data.foreach_set("value", np.full(2 * n, radius, np.float32))
    a = cv.attributes.new("outcome", "INT", "CURVE")
    a.data.foreach_set("value", outcome.astype(np.int32))
    table = np.array([OUTCOME_COLORS[k] for k in core.OUTCOMES], np.float32)
    c = cv.attributes.new("outcome_color", "FLOAT_COLOR", "CURVE")
    c.data.foreach_set("color", table[outcome].ravel())
    cv.materials.append(_attribute_material(MAT_RAYS, "outcome_color", made, emission=1.0))
    return cv


def _rays_legacy(n, pts, outcome, radius, made):
    """Legacy Curve with a bevel (renders everywhere): one poly spline per ray, material by outcome."""
    cu = made.add(bpy.data.curves.new(RAYS, "CURVE"))
    cu[TAG] = "rays"
    cu.dimensions = "3D"
    cu.bevel_depth = radius
    for m in _outcome_materials(made):
        cu.materials.append(m)
    p = pts.reshape(n, 2, 3)
    for i in range(n):
        sp = cu.splines.new("POLY")
        sp.points.add(1)
        sp.points.foreach_set("co", np.c_[p[i], np.ones(2)].ravel())
        sp.material_index = int(outcome[i])
    return cu


def build_rays(scene, origins, directions, lengths, outcome, radius, legacy=None):
    """Replace the ray bundle object: a Curves object (renders in EEVEE and Cycles), one
    two-point curve per ray, coloured by outcome (curve attributes ``outcome`` and
    ``outcome_color``); a bevelled legacy Curve where Curves cannot be filled from Python."""
    made = _Made()
    n = len(origins)
    try:
        pts = np.stack([origins, origins + directions * lengths[:, None]], 1).reshape(-1, 3)
        if legacy is None:
            legacy = "add_curves" not in bpy.types.Curves.bl_rna.functions
        data = (_rays_legacy if legacy else _rays_curves)(n, pts, outcome, radius, made)
        root = bpy.data.collections.get(COLLECTION)
        if root is None or not root.get(TAG):
            root = made.add(bpy.data.collections.new(COLLECTION))
            root[TAG] = "collection"
            scene.collection.children.link(root)
        old = bpy.data.objects.get(RAYS)
        ob = made.add(bpy.data.objects.new(RAYS + " (new)", data))
        ob[TAG] = "rays"
        root.objects.link(ob)
    except BaseException:
        made.remove_all()
        raise
    if old is not None and old.get(TAG):
        old_data = old.data
        bpy.data.objects.remove(old)
        if old_data is not None and old_data.users == 0:
            _remove_id(old_data)
    ob.name = RAYS
    data.name = RAYS
    return ob
