"""What the add-on reads from Blender: the scene's triangles through the evaluated depsgraph
(modifiers applied, instances expanded, world transforms, hidden objects skipped, the faces of
see-through materials left out unless asked), the bounds object, the seeds of the reachable
space, and Blender's BVH tree as a ray engine."""

import hashlib

import bpy  # noqa: F401  (the glue reads Blender data only; mathutils below comes with it)
import numpy as np

GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "FONT", "META"}
TAG = "openportals"  # custom property on every object the add-on makes: never gathered


def _mesh_arrays(obj_eval, skip_see_through=False):
    """``(vertices, triangles, faces left out)`` of an evaluated object, or None without faces.
    With ``skip_see_through`` the triangles of its see-through material slots are left out."""
    me = obj_eval.to_mesh()
    try:
        if me is None or not len(me.polygons):
            return None
        # a buffer of the property's own type (float32): foreach_get copies it in one block
        v = np.empty(len(me.vertices) * 3, np.float32)
        me.vertices.foreach_get("co", v)
        t = _triangles(me).reshape(-1, 3).astype(np.int64)
        clear = [i for i, slot in enumerate(obj_eval.material_slots)
                 if skip_see_through and see_through(slot.material)]
        dropped = 0
        if clear:
            keep = ~np.isin(_triangle_materials(me), clear)
            dropped = int((~keep).sum())
            t = t[keep]
        return v.reshape(-1, 3).astype(np.float64), t, dropped
    finally:
        obj_eval.to_mesh_clear()


def _corner_verts(me):
    """The corner-vertex attribute of a mesh made only of triangles (its own tessellation), or None."""
    corner = me.attributes.get(".corner_vert") if len(me.loops) == 3 * len(me.polygons) else None
    if corner is not None and corner.data_type == "INT" and corner.domain == "CORNER":
        return corner
    return None


def _triangle_materials(me):
    """The material slot of each triangle of :func:`_triangles`, in its order."""
    if _corner_verts(me) is not None:
        m = np.empty(len(me.polygons), np.int32)
        me.polygons.foreach_get("material_index", m)
        return m
    m = np.empty(len(me.loop_triangles), np.int32)
    me.loop_triangles.foreach_get("material_index", m)
    return m


SEE_THROUGH = {"BSDF_GLASS", "BSDF_TRANSPARENT", "BSDF_REFRACTION"}


def see_through(material) -> bool:
    """Whether light passes a material: the shader at its active output is a Glass, Transparent
    or Refraction BSDF, or a Principled BSDF with Transmission or (1 - Alpha) of 0.5 or more."""
    if material is None or material.node_tree is None:
        return False
    if bpy.app.version < (5, 0) and not material.use_nodes:  # 5.0 always uses nodes (the flag goes in 6.0)
        return False
    out = next((n for n in material.node_tree.nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output), None)
    if out is None or not out.inputs["Surface"].links:
        return False
    node = out.inputs["Surface"].links[0].from_node
    if node.type in SEE_THROUGH:
        return True
    if node.type != "BSDF_PRINCIPLED":
        return False
    trans = node.inputs.get("Transmission Weight") or node.inputs.get("Transmission")
    alpha = node.inputs.get("Alpha")
    return bool((trans is not None and not trans.is_linked and trans.default_value >= 0.5)
                or (alpha is not None and not alpha.is_linked and alpha.default_value <= 0.5))


def _triangles(me):
    """The loop triangles' vertex indices, flat int32. A mesh made only of triangles is its own
    tessellation, corner by corner, read in one block from its corner-vertex attribute;
    ``loop_triangles.foreach_get`` reads element by element (0.5 s a million triangles)."""
    corner = _corner_verts(me)
    if corner is not None:
        t = np.empty(len(me.loops), np.int32)
        corner.data.foreach_get("value", t)
        return t
    me.calc_loop_triangles()
    t = np.empty(len(me.loop_triangles) * 3, np.int32)
    me.loop_triangles.foreach_get("vertices", t)
    return t


def _depsgraph(context, scene, view_layer):
    if context is not None and getattr(context, "scene", None) == scene and context.view_layer == view_layer:
        return context.evaluated_depsgraph_get()
    dg = view_layer.depsgraph
    dg.update()
    return dg


def view_layer_of(context, scene):
    """The view layer a run reads: the context's when it shows ``scene``, else the scene's first."""
    if context is not None and getattr(context, "scene", None) == scene:
        return context.view_layer
    return scene.view_layers[0]


def gather(context, scene=None, view_layer=None, settings=None):
    """Triangles of the objects that count, in world coordinates.

    Returns ``(vertices (n, 3) float64, triangles (m, 3) int64, info dict)``; raises
    ValueError with a message for the info area when there is nothing to use.
    """
    scene = scene or context.scene
    view_layer = view_layer or view_layer_of(context, scene)
    settings = settings or scene.openportals
    chosen = None
    if settings.source == "COLLECTION":
        if settings.collection is None:
            raise ValueError("Objects is set to Collection but no collection is chosen")
        chosen = set(settings.collection.all_objects)
    candidates = [o for o in (chosen if chosen is not None else scene.objects)
                  if o.type in GEOMETRY_TYPES and TAG not in o]
    instancers = [o for o in (chosen if chosen is not None else scene.objects)
                  if o.instance_type != "NONE" and TAG not in o]
    if not candidates and not instancers:
        where = f"collection '{settings.collection.name}'" if chosen is not None else f"scene '{scene.name}'"
        raise ValueError(f"No mesh to analyse: the {where} has no mesh object")

    dg = _depsgraph(context, scene, view_layer)
    skip = bool(getattr(settings, "skip_see_through", False))
    clear, see_through_faces = set(), 0
    vs, ts, names, parts = [], [], set(), []
    offset = 0
    cache = {}
    for inst in dg.object_instances:
        ob = inst.object
        if ob.type not in GEOMETRY_TYPES:
            continue
        owner = inst.parent.original if inst.is_instance else ob.original
        if TAG in owner or TAG in ob.original:
            continue
        if not inst.is_instance and not inst.show_self:
            continue
        if not owner.visible_get(view_layer=view_layer):
            continue
        if chosen is not None and owner not in chosen:
            continue
        key = ob.name
        if key not in cache:
            cache[key] = _mesh_arrays(ob, skip)
            if cache[key] is not None and cache[key][2]:
                clear.add(owner.name)
        arrays = cache[key]
        if arrays is None:
            continue
        v, t, dropped = arrays
        see_through_faces += dropped
        if not len(t):
            continue  # all of it see-through
        m = np.array(inst.matrix_world, np.float64)
        vs.append(v @ m[:3, :3].T + m[:3, 3])
        ts.append(t + offset)
        offset += len(v)
        names.add(owner.name)
        parts.append((owner.name, len(t), base_colour(ob)))
    if not vs:
        n = len(candidates)
        raise ValueError(
            f"Nothing visible to analyse: the {n} mesh object{'s' if n != 1 else ''} "
            f"{'are' if n != 1 else 'is'} hidden, excluded from view layer '{view_layer.name}', or have no faces")
    v = np.concatenate(vs)
    t = np.concatenate(ts)
    # hidden in the viewport (H) but rendered: left out, and the user is told (a hidden ceiling
    # is no ceiling, so the rooms under it open to the sky)
    hidden = sorted(o.name for o in candidates if o.hide_get(view_layer=view_layer) and not o.hide_render)
    info = {"objects": sorted(names), "vertices": int(len(v)), "triangles": int(len(t)), "hidden": hidden,
            "see_through": sorted(clear), "see_through_triangles": see_through_faces,
            "parts": parts}  # (object, its triangles' count, in order, base colour): what a renderer bridge needs
    return v, t, info


def base_colour(obj) -> tuple:
    """Linear RGB of an object's first material: its Principled or Diffuse BSDF's colour, else the
    material's viewport colour; Blender's default grey (0.8) without a material."""
    mat = next((slot.material for slot in getattr(obj, "material_slots", ()) if slot.material), None)
    if mat is None:
        return (0.8, 0.8, 0.8)
    tree = mat.node_tree if getattr(mat, "node_tree", None) is not None else None
    for node in (tree.nodes if tree is not None else ()):
        socket = node.inputs.get("Base Color") or (node.inputs.get("Color") if node.type == "BSDF_DIFFUSE" else None)
        if node.type in ("BSDF_PRINCIPLED", "BSDF_DIFFUSE") and socket is not None:
            return tuple(float(c) for c in socket.default_value[:3])
    return tuple(float(c) for c in mat.diffuse_color[:3])


def see_through_message(info) -> str:
    """'' or a sentence: the triangles of see-through materials left out, and whose."""
    names = info.get("see_through", [])
    if not names:
        return ""
    shown = first_names(names)
    return (f"{info.get('see_through_triangles', 0)} triangles of see-through materials left out ({shown}): "
            "glass is an opening (Glass Is Open)")


def first_names(names, n=3) -> str:
    """``names`` for a message: the first ``n``, and how many more."""
    return ", ".join(names[:n]) + (f" and {len(names) - n} more" if len(names) > n else "")


def hidden_message(names):
    """'' or a sentence for the info area: the rendered meshes hidden in the viewport, left out."""
    if not names:
        return ""
    shown = first_names(names)
    return (f"{len(names)} mesh{'es' if len(names) != 1 else ''} hidden in the viewport but rendered "
            f"left out ({shown}): a hidden wall or ceiling is an opening here; unhide (Alt+H) to include")


def bounds_of(settings):
    """World (lo, hi) of the bounds object's box, or None."""
    ob = settings.bounds_object
    if ob is None:
        return None
    m = np.array(ob.matrix_world, np.float64)
    c = np.array([tuple(p) for p in ob.bound_box], np.float64)
    if ob.type == "EMPTY":
        s = ob.empty_display_size
        c = np.array([[x, y, z] for x in (-s, s) for y in (-s, s) for z in (-s, s)], np.float64)
    w = c @ m[:3, :3].T + m[:3, 3]
    return tuple(map(tuple, np.stack([w.min(0), w.max(0)]).tolist()))


def fingerprint(vertices, triangles, settings):
    """What an extraction depends on, as one string: the triangles and the settings."""
    h = hashlib.sha1()
    h.update(np.ascontiguousarray(vertices, np.float64).tobytes())
    h.update(np.ascontiguousarray(triangles, np.int64).tobytes())
    h.update(repr(settings).encode())
    return h.hexdigest()


def seeds_of(scene, settings, view_layer=None):
    """World points the empty space must be reachable from (None: all of it, or with
    ``COUNTED`` and no camera or light, the largest connected space)."""
    if settings.reachable == "ALL":
        return None
    if settings.reachable == "CURSOR":
        return (tuple(scene.cursor.location),)
    pts = [tuple(o.matrix_world.translation) for o in scene.objects
           if o.type == "LIGHT" and o.visible_get(view_layer=view_layer)]
    if scene.camera is not None:
        pts.append(tuple(scene.camera.matrix_world.translation))
    if not pts and settings.reachable == "COUNTED":
        return None
    if not pts:
        raise ValueError("Empty Space is 'Reachable from Camera/Lights' but the scene has no camera "
                         "and no visible light")
    return tuple(pts)


class BVHEngine:
    """Blender's own BVH tree behind :class:`core.RayScene` (``backend=BVHEngine``): the ray
    engine where no embreex wheel exists (linux-arm64)."""

    name = "mathutils BVHTree"

    def __init__(self, corners):
        from mathutils.bvhtree import BVHTree

        verts = corners.reshape(-1, 3)
        self.tree = BVHTree.FromPolygons([tuple(p) for p in verts],
                                         [(3 * i, 3 * i + 1, 3 * i + 2) for i in range(len(corners))])

    def first_hit(self, origins, directions, tmax):
        from mathutils import Vector

        dist = np.full(len(origins), np.inf)
        tri = np.full(len(origins), -1, np.int64)
        for i, (o, d, far) in enumerate(zip(origins, directions, tmax)):
            hit = self.tree.ray_cast(Vector(o), Vector(d), float(min(far, 1e30)))
            if hit[0] is not None:
                dist[i], tri[i] = hit[3], hit[2]
        return dist, tri
