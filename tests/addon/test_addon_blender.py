"""The extension inside Blender (the bpy module from PyPI, the built zip installed): the
operators with their defaults, objects, attributes, materials, statistics, reruns, failures."""

import glob
import json
import os
import re

import conftest
import numpy as np
import pytest
from conftest import NO_SHARED_SCENES, SHARED_SCENES, snapshot


def _coll(bpy):
    return bpy.data.collections.get("OpenPortals")


def test_extract_defaults_make_portals_and_overlay(ajar):
    bpy = ajar
    n_objects = sum(o.type == "MESH" for o in bpy.context.scene.objects)
    assert bpy.ops.openportals.extract() == {"FINISHED"}
    root = _coll(bpy)
    assert root is not None and root.name in bpy.context.scene.collection.children
    st = bpy.context.scene.openportals.stats
    assert st["regions"] >= 2 and st["portals"] >= 1
    assert set(st["seconds"]) >= {"voxelize", "distance", "opening", "labels", "portals", "total"}
    assert st["memory_mb"] > 0 and len(st["shape"]) == 3
    assert st["objects"] == n_objects  # every box of the sample, nothing of ours

    overlay = bpy.data.objects["OpenPortals Regions"]
    me = overlay.data
    assert me.attributes["region"].domain == "FACE" and me.attributes["region_color"].domain == "FACE"
    assert me.attributes["region_color"].data_type == "FLOAT_COLOR"
    regions = np.empty(len(me.polygons), np.int32)
    me.attributes["region"].data.foreach_get("value", regions)
    assert regions.min() >= 1 and regions.max() <= st["regions"]
    assert len(np.unique(regions)) >= 2  # a region may touch no scene voxel (only other regions)
    mat = me.materials[0]
    attr = [n for n in mat.node_tree.nodes if n.type == "ATTRIBUTE"]
    assert attr and attr[0].attribute_name == "region_color"
    assert attr[0].outputs["Color"].links  # wired into the BSDF: EEVEE and Cycles show it
    # the default Solid viewport shows material colours: one per palette colour, the face's region's
    slots = np.empty(len(me.polygons), np.int32)
    me.polygons.foreach_get("material_index", slots)
    solid = np.array([me.materials[i].diffuse_color[:] for i in slots])
    attr_colours = np.empty(4 * len(me.polygons), np.float32)
    me.attributes["region_color"].data.foreach_get("color", attr_colours)
    np.testing.assert_allclose(solid, attr_colours.reshape(-1, 4), atol=1e-6)
    assert len(np.unique(np.round(solid, 3), axis=0)) == len(np.unique(slots)) >= 2
    pairs = set(zip(regions.tolist(), slots.tolist()))  # one colour per region, distinct ones
    assert len(pairs) == len(np.unique(regions)) == len(np.unique(slots))

    portals = bpy.data.collections["OpenPortals Portals"].objects
    assert len(portals) == st["portals"]
    total_faces = 0
    for ob in portals:
        a, b = ob["regions"]
        assert ob.name == f"Portal {a}-{b}" and a < b
        assert ob["area"] > 0
        m = ob.data
        for name in ("portal_id", "region_a", "region_b", "area"):
            assert m.attributes[name].domain == "FACE"
        ra = np.empty(len(m.polygons), np.int32)
        m.attributes["region_a"].data.foreach_get("value", ra)
        assert (ra == a).all()
        area = sum(p.area for p in m.polygons)
        assert area == pytest.approx(ob["area"], rel=1e-4)
        assert len(m.polygons) <= ob["face_count"]
        total_faces += ob["face_count"]
    assert st["portal_polygons"] < total_faces  # faces were merged


def test_rerun_replaces_never_duplicates(ajar):
    bpy = ajar
    bpy.ops.openportals.extract()
    first = snapshot(bpy)
    bpy.ops.openportals.extract()
    second = snapshot(bpy)
    assert {k: v for k, v in first.items() if k != "stats"} == {k: v for k, v in second.items() if k != "stats"}
    assert not any(n.endswith(".001") for n in second["objects"] + second["meshes"])
    bpy.context.scene.openportals.resolution = 24  # a different run still replaces
    bpy.ops.openportals.extract()
    assert sum(c.name.startswith("OpenPortals") for c in bpy.data.collections) == 2


def _fails(bpy, match):
    before = snapshot(bpy)
    with pytest.raises(RuntimeError, match=match):
        bpy.ops.openportals.extract()
    assert snapshot(bpy) == before


def test_no_meshes(bpy_empty):
    _fails(bpy_empty, "no mesh object")


def test_nothing_visible(ajar):
    for ob in ajar.context.scene.objects:
        ob.hide_set(True)
    _fails(ajar, "Nothing visible")


def test_over_budget_keeps_previous_run(ajar):
    bpy = ajar
    bpy.ops.openportals.extract()
    p = bpy.context.scene.openportals
    p.resolution, p.memory_budget_mb = 1500, 100
    _fails(bpy, "memory budget")


def test_no_empty_space(bpy_empty, addon):
    bpy = bpy_empty
    smp = addon.openportals_addon.sample_scene
    for i in range(21):  # planes 0.05 apart: every voxel of a 0.25 grid is touched
        me = bpy.data.meshes.new(f"plane{i}")
        z = i * 0.05
        me.from_pydata([(-1, -1, z), (2, -1, z), (2, 2, z), (-1, 2, z)], [], [(0, 1, 2, 3)])
        bpy.context.scene.collection.objects.link(bpy.data.objects.new(f"plane{i}", me))
    b = smp.add_box(bpy.context.scene, "Bounds", np.array([0.0, 0, 0.3]), np.array([1.0, 1, 0.7]))
    b.hide_set(True)
    p = bpy.context.scene.openportals
    p.bounds_object, p.resolution = b, 4
    _fails(bpy, "no empty space")


def test_degenerate_meshes(bpy_empty):
    bpy = bpy_empty
    me = bpy.data.meshes.new("flat")
    me.from_pydata([(0, 0, 0), (1, 1, 1), (2, 2, 2)], [], [(0, 1, 2)])
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("flat", me))
    _fails(bpy, "zero area")


def test_a_nan_vertex_is_skipped_counted_and_reported(ajar):
    """One triangle policy: the add-on skips what the core skips, and says so."""
    bpy = ajar
    me = bpy.data.meshes.new("broken")
    me.from_pydata([(1, 1, 1), (1.5, 1, 1), (1, 1.5, 1), (1, 1, 1.5)], [], [(0, 1, 2), (0, 1, 3), (1, 2, 3)])
    me.vertices[3].co = (float("nan"), 1.0, 1.0)
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("broken", me))
    assert bpy.ops.openportals.extract() == {"FINISHED"}
    st = bpy.context.scene.openportals.stats
    assert st["non_finite_triangles"] == 2 and st["skipped_triangles"] >= 2
    assert "NaN" in st["skipped"]


def test_depsgraph_modifiers_instances_hidden(ajar, addon):
    bpy = ajar
    scene = bpy.context.scene
    smp = addon.openportals_addon.sample_scene
    bpy.ops.openportals.extract()
    base = scene.openportals.stats["triangles"]
    # a hidden object does not count
    hidden = smp.add_box(scene, "Hidden", np.array([1.0, 1, 1]), np.array([1.5, 1.5, 1.5]))
    hidden.hide_set(True)
    bpy.ops.openportals.extract()
    assert scene.openportals.stats["triangles"] == base
    # ... and the user is told: hidden in the viewport but rendered, left out (a hidden ceiling)
    assert "1 mesh hidden in the viewport" in scene.openportals.stats["hidden"]
    assert "Hidden" in scene.openportals.stats["hidden"]
    hidden.hide_render = True  # hidden from the render too: nothing to say
    bpy.ops.openportals.extract()
    assert scene.openportals.stats["hidden"] == ""
    hidden.hide_render = False
    # modifiers are applied: an array of 3 adds 3 boxes
    hidden.hide_set(False)
    mod = hidden.modifiers.new("arr", "ARRAY")
    mod.count = 3
    bpy.ops.openportals.extract()
    assert scene.openportals.stats["triangles"] == base + 3 * 12
    # collection instances are expanded (the instanced collection itself is not in the scene)
    src = bpy.data.collections.new("Props")
    smp.add_box(scene, "Crate", np.zeros(3), np.full(3, 0.3), collection=src)
    for i in range(2):
        inst = bpy.data.objects.new(f"Inst{i}", None)
        inst.instance_type, inst.instance_collection = "COLLECTION", src
        inst.location = (7 + i, 1, 0)
        scene.collection.objects.link(inst)
    bpy.ops.openportals.extract()
    assert scene.openportals.stats["triangles"] == base + 3 * 12 + 2 * 12
    # a chosen collection only
    p = scene.openportals
    p.source, p.collection = "COLLECTION", src
    with pytest.raises(RuntimeError, match="Nothing visible"):
        bpy.ops.openportals.extract()  # the crate's collection is not in the view layer


def test_opening_labeling_and_voxel_size(ajar):
    bpy = ajar
    p = bpy.context.scene.openportals
    p.labeling, p.size_mode, p.voxel_size, p.border = "OPENING", "VOXEL_SIZE", 0.3, "SOLID"
    bpy.ops.openportals.extract()
    st = p.stats
    assert st["labeling"] == "opening" and st["voxel_size"] == pytest.approx(0.3)
    assert st["regions"] >= 2


def test_ray_bundle(ajar):
    bpy = ajar
    scene = bpy.context.scene
    scene.cursor.location = tuple(conftest.AJAR.points["under_table"])
    p = scene.openportals
    p.ray_count = 200
    assert bpy.ops.openportals.ray_bundle() == {"FINISHED"}  # works without an extraction first
    local = p.ray_stats
    ob = bpy.data.objects["OpenPortals Rays"]
    assert ob.type == "CURVES" and len(ob.data.curves) == 200
    assert ob.data.attributes["outcome"].domain == "CURVE"
    assert ob.data.materials[0].node_tree.nodes.get("Attribute") is not None
    assert local["hit_first"] + local["entered_neighbour"] + local["escaped_grid"] == 200
    assert sum(local["neighbours"].values()) == local["entered_neighbour"]
    p.ray_strategy = "HEMISPHERE"
    bpy.ops.openportals.ray_bundle()
    pts = np.empty(400 * 3, np.float32)
    bpy.data.objects["OpenPortals Rays"].data.position_data.foreach_get("vector", pts)
    d = pts.reshape(-1, 2, 3)[:, 1] - pts.reshape(-1, 2, 3)[:, 0]
    assert (d[:, 2] >= -1e-6).all()  # the cursor's Z axis
    p.ray_strategy = "PORTAL"
    bpy.ops.openportals.ray_bundle()
    portal = p.ray_stats
    assert len(bpy.data.hair_curves) == 1  # the bundle is replaced
    assert portal["origin_region"] == local["origin_region"] > 0
    assert portal["fraction_left"] > local["fraction_left"]
    assert portal["fraction_left"] >= 0.8
    scene.cursor.location = (-5.0, -5.0, -5.0)
    with pytest.raises(RuntimeError, match="not in the empty space"):
        bpy.ops.openportals.ray_bundle()


def _gltf_attributes(path):
    import struct
    d = json.load(open(path))
    buf = open(os.path.join(os.path.dirname(path), d["buffers"][0]["uri"]), "rb").read()
    out = []
    for mesh in d["meshes"]:
        for prim in mesh["primitives"]:
            vals = {}
            for name in ("_PORTAL_ID", "_REGION_A", "_REGION_B"):
                acc = d["accessors"][prim["attributes"][name]]
                bv = d["bufferViews"][acc["bufferView"]]
                fmt = {5126: "f", 5125: "I", 5123: "H", 5121: "B", 5124: "i"}[acc["componentType"]]
                start = bv.get("byteOffset", 0) + acc.get("byteOffset", 0)
                vals[name] = struct.unpack_from(f"<{acc['count']}{fmt}", buf, start)
            out.append((mesh["name"], vals))
    return out


def test_cli_and_exports_round_trip(ajar, addon, tmp_path):
    bpy = ajar
    cli = addon.openportals_addon.cli
    exchange = addon.core.io
    assert cli.main(["--help"]) == 0
    assert cli.main(["extract"]) == 2  # --out is required
    out = tmp_path / "out"
    assert cli.main(["extract", "--resolution", "32", "--out", str(out), "--formats", "ply,json,gltf,usd"]) == 0
    portals = {o["portal_id"]: tuple(o["regions"]) for o in bpy.data.collections["OpenPortals Portals"].objects}
    ply = exchange.read_ply(out / "portals.ply")
    assert {int(i): (int(a), int(b)) for i, a, b in zip(ply["portal_id"], ply["region_a"], ply["region_b"])} == portals
    g = exchange.read_json(out / "portals.json")
    assert {p["id"]: tuple(p["regions"]) for p in g["portals"]} == portals
    assert g["grid"]["shape"] == bpy.context.scene.openportals.stats["shape"]
    seen = {}
    for name, vals in _gltf_attributes(str(out / "portals.gltf")):
        ids = set(vals["_PORTAL_ID"])
        assert len(ids) == 1
        pid = int(ids.pop())
        seen[pid] = (int(vals["_REGION_A"][0]), int(vals["_REGION_B"][0]))
        assert name.startswith(f"Portal {seen[pid][0]}-{seen[pid][1]}")
    assert seen == portals
    usd = {}
    for chunk in (out / "portals.usda").read_text().split('def Mesh "')[1:]:
        name = chunk.split('"', 1)[0]
        pid = int(re.search(r"int\[\] primvars:portal_id = \[(\d+)", chunk).group(1))
        a = int(re.search(r"int\[\] primvars:region_a = \[(\d+)", chunk).group(1))
        b = int(re.search(r"int\[\] primvars:region_b = \[(\d+)", chunk).group(1))
        assert name.startswith(f"Portal_{a}_{b}")
        usd[pid] = (a, b)
    assert usd == portals
    # failure: non-zero exit, scene untouched
    bpy.ops.wm.read_homefile(use_empty=True)
    assert cli.main(["extract", "--out", str(tmp_path / "x")]) == 1


@pytest.mark.parametrize("engine", ["CYCLES", "BLENDER_EEVEE"])
def test_render_overlays_shows_region_colours(ajar, addon, tmp_path, engine):
    bpy = ajar
    cli = addon.openportals_addon.cli
    # every empty voxel modelled (Empty Space: All): the outside's region colours the walls' tops too
    bpy.context.scene.openportals.reachable = "ALL"
    ex, _ = cli.extract(str(tmp_path), formats=("json",), resolution=24)
    before = snapshot(bpy)
    png = addon.openportals_addon.render.render_overlays(bpy.context.scene, ex, str(tmp_path / "o.png"), engine=engine, samples=2,
                              size=(64, 40))
    assert snapshot(bpy) == before and bpy.context.scene.render.engine != "OpenPortals"
    img = bpy.data.images.load(png)
    px = np.array(img.pixels[:]).reshape(-1, 4)[:, :3]
    bpy.data.images.remove(img)
    # several saturated region colours, not a grey material
    sat = px.max(1) - px.min(1)
    hues = {tuple(c) for c in np.round(px[sat > 0.15] * 4)}
    assert (sat > 0.15).mean() > 0.3 and len(hues) >= 3


@pytest.mark.skipif(SHARED_SCENES is None, reason=NO_SHARED_SCENES)
@pytest.mark.parametrize("name,res", [("cornell_box", 32), ("sponza_crytek_lowpoly", 48)])
def test_shared_scenes(bpy_empty, name, res):
    bpy = bpy_empty
    bpy.ops.wm.obj_import(filepath=os.path.join(SHARED_SCENES, name, name + ".obj"))
    p = bpy.context.scene.openportals
    p.resolution = res
    assert bpy.ops.openportals.extract() == {"FINISHED"}
    st = p.stats
    assert st["regions"] >= 2 and st["portals"] >= 1
    assert max(st["shape"]) == res + 2


def test_invoke_in_background_runs_synchronously(ajar):
    bpy = ajar
    assert bpy.ops.openportals.extract("INVOKE_DEFAULT") == {"FINISHED"}
    assert bpy.data.collections.get("OpenPortals") is not None


def test_bvhtree_fallback_matches_embree(ajar, addon):
    """Where no embreex wheel exists, Blender's BVHTree traces the same first hits, behind the
    core's one RayScene interface."""
    import importlib
    scene_mod = importlib.import_module(addon.__name__ + ".openportals_addon.scene")
    session = importlib.import_module(addon.__name__ + ".openportals_addon.session")
    bpy = ajar
    v, t, _ = scene_mod.gather(bpy.context, bpy.context.scene)
    rng = np.random.default_rng(1)
    o = np.repeat([conftest.AJAR.points["main_room"]], 300, 0)
    d = rng.normal(size=(300, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    bvh = addon.core.RayScene(v, t, backend=scene_mod.BVHEngine).first_hit(o, d)
    ref = session.ray_scene(v, t)
    assert ref.backend == "embree"
    ref = ref.first_hit(o, d)
    assert np.allclose(bvh.distance, ref.distance, atol=1e-4)
    assert np.array_equal(bvh.triangle, ref.triangle) or np.allclose(bvh.point, ref.point, atol=1e-4)


def test_ray_bundle_counts_are_the_cores_on_the_same_rays(ajar, addon):
    """The bundle uses the core's exact sampler and tracer: same rays, same outcome counts."""
    import importlib
    bpy = ajar
    scene = bpy.context.scene
    session = importlib.import_module(addon.__name__ + ".openportals_addon.session")
    scene.cursor.location = tuple(conftest.AJAR.points["back_room"])
    p = scene.openportals
    p.ray_count, p.ray_strategy, p.ray_seed = 150, "PORTAL", 3
    p.size_mode, p.narrowest_opening = "OPENING", conftest.AJAR.narrowest_passage  # the door gap stays open
    assert bpy.ops.openportals.ray_bundle() == {"FINISHED"}
    got = p.ray_stats
    ex, v, t = session.current(bpy.context, scene)
    core = addon.core
    rs = core.RayScene(v, t)
    rays = core.sample_portal_rays(ex.analysis, conftest.AJAR.points["back_room"], 150, scene=rs,
                                   seed=3)  # what the origin sees through (the default), as the bundle aims
    out = core.trace_outcomes(ex.analysis, rs, rays)
    want = out.summary("portal", got["backend"])
    assert got == want
    assert core.ray_bundle(ex.analysis, rs, conftest.AJAR.points["back_room"], 150, seed=3).stats == want
    curves = bpy.data.objects["OpenPortals Rays"].data
    oc = np.empty(150, np.int32)
    curves.attributes["outcome"].data.foreach_get("value", oc)
    assert np.array_equal(oc, out.outcome)


def test_cli_handler_is_the_registered_command(addon):
    import importlib
    cli = importlib.import_module(addon.__name__ + ".openportals_addon.cli")
    assert cli.cli_handler(["extract", "--help"]) == 0
    assert cli.cli_handler(["nonsense"]) == 2


SAMPLE_BLENDS = sorted(glob.glob(os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "sample_blends", "*.blend")))


@pytest.mark.skipif(not SAMPLE_BLENDS, reason="no sample_blends/ yet")
@pytest.mark.parametrize("path", SAMPLE_BLENDS, ids=os.path.basename)
def test_sample_blends(addon, path):
    import bpy
    bpy.ops.wm.open_mainfile(filepath=path)
    bpy.context.scene.openportals.resolution = 32
    assert bpy.ops.openportals.extract() == {"FINISHED"}
    assert bpy.context.scene.openportals.stats["portals"] >= 1


def test_reachable_from_cursor(ajar):
    bpy = ajar
    p = bpy.context.scene.openportals
    p.border = "SOLID"
    p.reachable = "ALL"
    bpy.ops.openportals.extract()
    everything = p.stats
    bpy.context.scene.cursor.location = tuple(conftest.AJAR.points["back_room"])  # the main room is reached via the door
    p.reachable = "CURSOR"
    bpy.ops.openportals.extract()
    reach = p.stats
    assert reach["scene_voxels"] > everything["scene_voxels"]  # space the cursor cannot reach (outside the walls) became scene
    assert reach["regions"] <= everything["regions"]
    p.reachable = "CAMERA_LIGHTS"
    bpy.ops.openportals.extract()
    assert p.stats["reachable_from"] == 2  # the sample's camera and light
    for ob in [o for o in bpy.context.scene.objects if o.type in {"CAMERA", "LIGHT"}]:
        bpy.data.objects.remove(ob)
    _fails(bpy, "no camera")


def test_the_merge_slider_recuts_the_shown_extraction(ajar):
    bpy = ajar
    p = bpy.context.scene.openportals
    assert bpy.ops.openportals.extract() == {"FINISHED"}
    before = p.stats
    p.merge = 0.0  # the update re-cuts the remembered extraction: no new extraction
    st = p.stats
    assert "recut" in st["seconds"] and st["regions"] == before["paper_regions"] > before["regions"]
    assert st["objects"] == before["objects"]  # what the extraction read is kept
    assert len(bpy.data.collections["OpenPortals Portals"].objects) == st["portals"]
    me = bpy.data.objects["OpenPortals Regions"].data
    regions = np.empty(len(me.polygons), np.int32)
    me.attributes["region"].data.foreach_get("value", regions)
    assert regions.max() <= st["regions"] and (regions > before["regions"]).any()  # the paper's regions shown
    p.merge = before["merge"]
    assert p.stats["regions"] == before["regions"] and p.stats["portals"] == before["portals"]
    assert len(bpy.data.collections["OpenPortals Portals"].objects) == before["portals"]


def test_in_menus_for_f3_search_and_unregister_cleanly(addon):
    import bpy
    fns = [f.__name__ for f in bpy.types.VIEW3D_MT_object._dyn_ui_initialize()]
    assert "_menu_object" in fns
    addon.unregister()
    assert not hasattr(bpy.types.Scene, "openportals") and not hasattr(bpy.types, "OPENPORTALS_OT_extract")
    assert "_menu_object" not in [f.__name__ for f in bpy.types.VIEW3D_MT_object._dyn_ui_initialize()]
    addon.unregister()  # twice is harmless
    addon.register()
    assert hasattr(bpy.types.Scene, "openportals") and hasattr(bpy.types, "OPENPORTALS_OT_extract")


def test_legacy_curve_rays_fallback(ajar, addon):
    import importlib
    objects = importlib.import_module(addon.__name__ + ".openportals_addon.objects")
    bpy = ajar
    o = np.zeros((5, 3))
    d = np.tile([1.0, 0, 0], (5, 1))
    ob = objects.build_rays(bpy.context.scene, o, d, np.ones(5), np.array([0, 1, 2, 1, 0]), 0.01, legacy=True)
    assert ob.type == "CURVE" and len(ob.data.splines) == 5 and ob.data.bevel_depth > 0
    assert [s.material_index for s in ob.data.splines] == [0, 1, 2, 1, 0]
    ob2 = objects.build_rays(bpy.context.scene, o, d, np.ones(5), np.zeros(5, int), 0.01)
    assert ob2.type == "CURVES" and ob2.name == "OpenPortals Rays" and len(bpy.data.curves) == 0


def test_thread_preference_reaches_the_core(ajar, addon):
    bpy = ajar
    prefs = bpy.context.preferences.addons[addon.__name__].preferences
    try:
        prefs.threads = 1
        bpy.ops.openportals.extract()
        assert bpy.context.scene.openportals.stats["threads"] == 1
        prefs.threads = 0  # every core
        bpy.ops.openportals.extract()
        assert bpy.context.scene.openportals.stats["threads"] == addon.core._runtime.threads.cpu_count()
    finally:
        prefs.threads = 0


def test_two_threads_sweep_in_a_worker_process_with_the_same_result(ajar, addon, monkeypatch):
    """In Blender the worker processes start from its Python (sys.executable), import the
    installed extension's core from its folder, and give the one-thread extraction exactly."""
    bpy = ajar
    workers = addon.core._runtime.workers
    monkeypatch.setattr(workers, "MIN_VOXELS", 1)
    monkeypatch.setattr(workers, "MAX_WORKERS", 2)
    prefs = bpy.context.preferences.addons[addon.__name__].preferences
    props = bpy.context.scene.openportals
    try:
        prefs.threads = 1
        bpy.ops.openportals.extract()
        one = (dict(props.stats), len(bpy.data.objects))
        prefs.threads = 2
        bpy.ops.openportals.extract()
        two = (dict(props.stats), len(bpy.data.objects))
    finally:
        prefs.threads = 0
        workers.shutdown()
    assert one[0]["processes"] == 0 and two[0]["processes"] == 1
    for key in ("regions", "portals", "paper_regions", "reassigned_voxels"):
        assert one[0][key] == two[0][key], key
    assert one[1] == two[1]


def test_gather_reads_the_loop_triangles_of_every_kind_of_mesh(bpy_empty, addon):
    """All-triangle meshes are read from their corner-vertex attribute in one block; the result
    is Blender's own tessellation, the same as ``loop_triangles``, for those and for meshes of
    quads and n-gons (read the slow way)."""
    import importlib
    scene_mod = importlib.import_module(addon.__name__ + ".openportals_addon.scene")
    bpy = bpy_empty
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, location=(0, 0, 0))
    bpy.ops.mesh.primitive_monkey_add(location=(3, 0, 0))
    bpy.ops.mesh.primitive_cylinder_add(location=(6, 0, 0))  # quads and two n-gons
    bpy.ops.mesh.primitive_cube_add(location=(9, 0, 0))
    bpy.context.active_object.modifiers.new("Triangulate", "TRIANGULATE")
    dg = bpy.context.evaluated_depsgraph_get()
    kinds = set()
    for inst in dg.object_instances:
        me = inst.object.to_mesh()
        try:
            me.calc_loop_triangles()
            want = np.empty(len(me.loop_triangles) * 3, np.int32)
            me.loop_triangles.foreach_get("vertices", want)
            np.testing.assert_array_equal(scene_mod._triangles(me), want)
            kinds.add(len(me.loops) == 3 * len(me.polygons))
        finally:
            inst.object.to_mesh_clear()
    assert kinds == {True, False}  # both paths ran


def test_overlay_colours_go_to_the_largest_regions_first(addon):
    """The palette's consecutive colours are far apart in hue: the largest regions take them in
    order (ties by label), and the palette cycles after its last colour."""
    import importlib
    from types import SimpleNamespace as R
    objects = importlib.import_module(addon.__name__ + ".openportals_addon.objects")
    regions = [R(label=1, voxel_count=5), R(label=2, voxel_count=900), R(label=3, voxel_count=40),
               R(label=4, voxel_count=900)]
    assert objects.region_slots(regions).tolist() == [0, 4, 1, 3, 2]
    many = [R(label=i, voxel_count=1000 - i) for i in range(1, objects.OVERLAY_COLOURS + 3)]
    slots = objects.region_slots(many)
    assert slots[1:].tolist() == [i % objects.OVERLAY_COLOURS + 1 for i in range(len(many))]
    got_slots, colours = objects.region_palette(regions)
    assert np.array_equal(got_slots, objects.region_slots(regions)) and colours.shape == (5, 4)


def test_panel_properties_and_command_line_are_made_from_the_declared_settings(addon):
    """One declaration (core.options) gives the panel's label, tooltip, range and choices, and the
    command line's help."""
    import bpy
    options = addon.core.options.OPTIONS
    props = bpy.types.Scene.bl_rna.properties["openportals"].fixed_type.properties
    for name, prop in (("resolution", "resolution"), ("merge", "merge"), ("budget_mb", "memory_budget_mb"),
                       ("voxel_size", "voxel_size"), ("labeling", "labeling"), ("border", "border"),
                       ("fill", "fill")):
        o, p = options[name], props[prop]
        assert (p.name, p.description) == (o.label, o.help), name
        if o.choices:
            assert [i.identifier for i in p.enum_items] == [v.upper() for v in o.values()], name
            assert p.default == o.default.upper()
        elif o.maximum is not None:
            assert (p.hard_min, p.hard_max) == pytest.approx((o.minimum, o.maximum)), name
    prefs = bpy.context.preferences.addons[addon.__name__].preferences.bl_rna.properties["threads"]
    assert (prefs.hard_min, prefs.hard_max, prefs.description) == (0, 256, options["threads"].help)
    from contextlib import redirect_stdout
    from io import StringIO
    text = StringIO()
    with redirect_stdout(text):
        assert addon.openportals_addon.cli.main(["extract", "--help"]) == 0
    flat = " ".join(text.getvalue().split())
    for name in ("resolution", "voxel_size", "budget_mb", "merge"):
        assert " ".join(options[name].cli_help().split()) in flat, name
