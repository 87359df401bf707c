"""Light portals in Blender (openportals_addon/light_portals.py), the installed extension in
the real bpy 5.0.1: the operator, the lights, reruns, refusals, and a render that they help."""

import numpy as np
import pytest

from core.scenes import daylit as sd
from core.scenes import samples

bpy = LP = S = None


@pytest.fixture(autouse=True)
def _installed(addon, bpy_empty):
    """The extension's light-portal module (installed from the zip) and the benchmark's scenes."""
    global bpy, LP, S
    import importlib

    bpy = bpy_empty
    LP = importlib.import_module(addon.__name__ + ".openportals_addon.light_portals")
    from bench import light_portals_scene
    S = light_portals_scene


def _names():
    return {k: sorted(x.name for x in getattr(bpy.data, k)) for k in ("objects", "lights", "collections")}


def _portal_objects():
    coll = bpy.data.collections.get(LP.COLLECTION)
    return [] if coll is None else list(coll.objects)


@pytest.fixture
def daylit():
    sample = sd.daylit()
    return sample, S.build(sample, world="uniform")


def test_one_portal_light_per_opening_facing_the_room(daylit):
    sample, scene = daylit
    objs, found = LP.make_light_portals(bpy.context, scene)
    assert len(objs) == len(sd.EXTERIOR["daylit"]) == len(_portal_objects())
    assert bpy.data.collections[LP.COLLECTION].name in [c.name for c in scene.collection.children]
    areas = sorted(np.prod([2 * np.linalg.norm(x) for x in sd.passage_rectangle(sample, n)[2:]])
                   for n in sd.EXTERIOR["daylit"])
    made = sorted(o.data.size * o.data.size_y for o in objs)
    for a, m in zip(areas, made):
        assert abs(m - a) / a < 1e-3, (areas, made)   # snapped to the walls: the windows themselves
    for ob in objs:
        assert ob.type == "LIGHT" and ob.data.type == "AREA" and ob.data.shape == "RECTANGLE"
        assert ob.data.cycles.is_portal
        assert ob.get("openportals") and ob.data.get("openportals")
        m = np.array(ob.matrix_world)
        emits = -m[:3, 2]                                   # an area light emits along its local -Z
        probe = m[:3, 3] + 0.3 * emits / np.linalg.norm(emits)
        lo, hi = sample.areas["main_room"]
        assert np.all(probe > lo) and np.all(probe < hi), (ob.name, probe)


def test_rerun_replaces_the_lights(daylit):
    _, scene = daylit
    LP.make_light_portals(bpy.context, scene)
    first = _names()
    LP.make_light_portals(bpy.context, scene)
    assert _names() == first
    assert sum(c.name.startswith(LP.COLLECTION) for c in bpy.data.collections) == 1


def test_a_failure_leaves_the_scene_untouched(daylit, monkeypatch):
    _, scene = daylit
    LP.make_light_portals(bpy.context, scene)
    before = _names()
    calls = []
    real = LP.portal_matrix

    def failing(*a):
        calls.append(1)
        if len(calls) == 3:
            raise RuntimeError("boom")
        return real(*a)

    monkeypatch.setattr(LP, "portal_matrix", failing)
    with pytest.raises(RuntimeError):
        LP.make_light_portals(bpy.context, scene)
    assert _names() == before
    assert len(_portal_objects()) == len(sd.EXTERIOR["daylit"])


@pytest.mark.parametrize("sample, world, words", [
    (samples.ajar_door(), "uniform", "No opening to the world"),
    (sd.daylit(), "black", "gives no light"),
])
def test_refused_where_the_world_cannot_light_the_room(sample, world, words):
    scene = S.build(sample, world=world, lamp=True)
    before = _names()
    with pytest.raises(ValueError, match=words):
        LP.make_light_portals(bpy.context, scene)
    assert _names() == before


@pytest.mark.parametrize("world", ["sky", "hdri"])
def test_made_under_a_sky_texture_and_an_hdri(world):
    """The worlds artists light interiors with: a Sky Texture, an environment image (the benchmark's)."""
    scene = S.build(sd.daylit(), world=world)
    kinds = {n.type for n in scene.world.node_tree.nodes}
    assert {"sky": "TEX_SKY", "hdri": "TEX_ENVIRONMENT"}[world] in kinds
    # no sun is meant to be seen in the Sky Texture: its disc is off, so Cycles aims no samples at it
    assert not any(n.sun_disc for n in scene.world.node_tree.nodes if n.type == "TEX_SKY")
    objs, _ = LP.make_light_portals(bpy.context, scene, allow_sun=True)  # the benchmark's map has a sun
    assert len(objs) == len(sd.EXTERIOR["daylit"]) and all(o.data.cycles.is_portal for o in objs)


def test_the_hdri_world_shows_its_sun_where_the_sky_texture_has_it():
    """Cycles, looking from the origin along ``S.SUN`` through a narrow lens, sees the sun disc."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    S.set_hdri_world(scene)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.lens = 400
    scene.collection.objects.link(cam)
    scene.camera = cam
    cam.rotation_euler = S.sample_scene._look_at_euler((0, 0, 0), tuple(S.SUN))
    seen, *_ = S.render(scene, 1, size=(16, 16))
    away = S.sample_scene._look_at_euler((0, 0, 0), tuple(-S.SUN * [1, 1, -1]))
    cam.rotation_euler = away
    sky, *_ = S.render(scene, 1, size=(16, 16))
    assert seen[8, 8].min() > 100 > 10 > sky.max(), (seen[8, 8], sky.max())


def test_the_operator_makes_lights_and_refuses_a_closed_scene(daylit):
    assert bpy.ops.openportals.light_portals() == {"FINISHED"}
    assert len(_portal_objects()) == len(sd.EXTERIOR["daylit"])
    S.build(samples.ajar_door(), world="uniform")
    before = _names()
    with pytest.raises(RuntimeError, match="No opening to the world"):  # an ERROR report, from Python
        bpy.ops.openportals.light_portals()
    assert _names() == before


def test_the_operator_reuses_the_last_extraction(daylit):
    assert bpy.ops.openportals.extract() == {"FINISHED"}  # the panel's settings, border empty by default
    import importlib
    session = importlib.import_module(LP.__name__.rpartition(".")[0] + ".session")
    calls = []
    real = session.core.extract
    session.core.extract = lambda *a, **k: calls.append(1) or real(*a, **k)
    try:
        assert bpy.ops.openportals.light_portals() == {"FINISHED"}
    finally:
        session.core.extract = real
    assert calls == []


def test_portals_lower_the_error_at_equal_samples(daylit):
    sample, scene = daylit
    kw = dict(size=(64, 48), threads=2)
    LP.build_light_portals(scene, [sd.passage_rectangle(sample, n) for n in sd.EXTERIOR["daylit"]])
    ref, *_ = S.render(scene, 256, seed=99, **kw)
    LP.make_light_portals(bpy.context, scene)
    with_portals, *_ = S.render(scene, 16, seed=0, **kw)
    LP.remove_light_portals()
    assert not _portal_objects()
    without, *_ = S.render(scene, 16, seed=0, **kw)
    assert S.rmse(with_portals, ref) < 0.8 * S.rmse(without, ref)


def test_a_turned_building_gets_its_portals_in_its_own_frame(daylit):
    """The daylit house turned 30 degrees about z: on the world's axes its openings are not
    found; the operator measures them square to its walls and turns the lights with it."""
    sample, scene = daylit
    from mathutils import Matrix

    turn = Matrix.Rotation(np.radians(30.0), 4, "Z")
    for ob in scene.objects:
        if ob.type == "MESH":
            ob.matrix_world = turn @ ob.matrix_world
    bpy.context.view_layer.update()
    objs, found = LP.make_light_portals(bpy.context, scene)
    assert len(objs) == len(sd.EXTERIOR["daylit"])
    assert np.degrees(found.frame) == pytest.approx(30.0) and "turned 30.00 degrees" in LP.frame_note(found)
    areas = sorted(np.prod([2 * np.linalg.norm(x) for x in sd.passage_rectangle(sample, n)[2:]])
                   for n in sd.EXTERIOR["daylit"])
    made = sorted(o.data.size * o.data.size_y for o in objs)
    assert np.allclose(made, areas, rtol=1e-3), (areas, made)
    back = np.array(turn.inverted())[:3, :3]
    lo, hi = sample.areas["main_room"]
    for ob in objs:
        m = np.array(ob.matrix_world)
        emits = -m[:3, 2] / np.linalg.norm(m[:3, 2])
        assert abs(emits[2]) < 1e-6 and min(abs(emits @ d) for d in np.array(turn)[:3, :2].T) < 1e-6
        probe = back @ (m[:3, 3] + 0.3 * emits)          # into the room, in the house's own frame
        assert np.all(probe > lo) and np.all(probe < hi), (ob.name, probe)


def test_snapping_with_blenders_bvh_tree_gives_the_same_rectangles(addon):
    """Where embreex has no wheel the add-on snaps with Blender's BVH tree: the same windows."""
    import importlib

    scene_mod = importlib.import_module(addon.__name__ + ".openportals_addon.scene")
    core = addon.core
    s = sd.daylit()
    v = s.vertices @ core.lights.turn(np.radians(30.0)).T
    st = core.Settings(resolution=96)
    bvh = core.extract_light_portals(v, s.triangles, st, rays=scene_mod.BVHEngine)
    emb = core.extract_light_portals(v, s.triangles, st, rays="embree")
    assert len(bvh.exterior) == len(emb.exterior) == 4
    for a, b in zip(bvh.exterior, emb.exterior):
        assert np.allclose(a.centre, b.centre, atol=1e-4) and np.allclose(a.normal, b.normal)
        assert np.allclose(np.abs(a.u) + np.abs(a.v), np.abs(b.u) + np.abs(b.v), atol=1e-4)


def _pane(scene, lo, hi, shader):
    """A thin box in a window, its material a ``shader`` node at the output."""
    v, t = samples.box(lo, hi)
    me = bpy.data.meshes.new("Pane")
    me.from_pydata(v.tolist(), [], t.tolist())
    me.update()
    ob = bpy.data.objects.new("Pane", me)
    scene.collection.objects.link(ob)
    mat = bpy.data.materials.new("Glass")
    if bpy.app.version < (5, 0) or mat.node_tree is None:
        mat.use_nodes = True
    nt = mat.node_tree
    out = next(n for n in nt.nodes if n.type == "OUTPUT_MATERIAL")
    node = nt.nodes.new(shader)
    if shader == "ShaderNodeBsdfPrincipled":
        node.inputs["Transmission Weight"].default_value = 1.0
    nt.links.new(node.outputs[0], out.inputs["Surface"])
    me.materials.append(mat)
    return ob


@pytest.mark.parametrize("shader", ["ShaderNodeBsdfGlass", "ShaderNodeBsdfPrincipled"])
def test_a_glazed_window_is_an_opening(shader):
    """The issue's room with a pane of glass in its window: Glass Is Open (the default) leaves
    the pane out and finds the window; with it off the pane closes the room and nothing is made."""
    from bench import light_portals_room as room

    sample = room.one_window_room()
    scene = S.build(sample, world="uniform")
    c, n, u, v = sd.passage_rectangle(sample, "window")
    half = np.abs(u) + np.abs(v)
    _pane(scene, c - half - [0, 0.11, 0], c + half - [0, 0.09, 0], shader)   # in the 0.2 m wall
    objs, found = LP.make_light_portals(bpy.context, scene)
    assert len(objs) == 1 and objs[0].data.size * objs[0].data.size_y == pytest.approx(1.0, rel=1e-3)
    # Cycles' shadow rays stop at glass: the user is told to let them through
    assert "Pane" in LP.glass_note(scene) and "Shadow ray visibility" in LP.glass_note(scene)
    bpy.data.objects["Pane"].visible_shadow = False
    assert LP.glass_note(scene) == ""
    bpy.data.objects["Pane"].visible_shadow = True
    bpy.ops.openportals.extract()
    assert "Pane" in scene.openportals.stats["see_through"]
    scene.openportals.skip_see_through = False
    before = _names()
    with pytest.raises(ValueError, match="No opening to the world"):
        LP.make_light_portals(bpy.context, scene)
    assert _names() == before
    bpy.ops.openportals.extract()
    assert scene.openportals.stats["see_through"] == ""


def _state():
    """Every object's name, visibility, transform and materials, and the lights and collections."""
    obs = {o.name: (o.visible_shadow, o.visible_camera, o.visible_diffuse, o.visible_glossy, o.visible_transmission,
                    o.visible_volume_scatter, o.hide_render, o.hide_viewport, tuple(map(tuple, o.matrix_world)),
                    tuple(s.material.name if s.material else "" for s in o.material_slots))
           for o in bpy.data.objects}
    return obs, _names()


def test_letting_light_through_glass_is_one_undo_step_and_reported(capfd):
    """The option turns off Shadow ray visibility on the pane the warning names and nothing else;
    the report says so; one Undo gives back the scene exactly (no portal, the pane as it was)."""
    from bench import light_portals_room as room

    sample = room.one_window_room()
    scene = S.build(sample, world="uniform")
    c, n, u, v = sd.passage_rectangle(sample, "window")
    half = np.abs(u) + np.abs(v)
    _pane(scene, c - half - [0, 0.11, 0], c + half - [0, 0.09, 0], "ShaderNodeBsdfGlass")
    assert bpy.ops.openportals.light_portals() == {"FINISHED"}            # off by default: the pane stays
    assert bpy.data.objects["Pane"].visible_shadow and "Pane" in LP.glass_note(scene)
    LP.remove_light_portals()
    before = _state()
    bpy.ops.ed.undo_push(message="before")
    capfd.readouterr()
    assert bpy.ops.openportals.light_portals(through_glass=True) == {"FINISHED"}
    out = capfd.readouterr().out
    after = _state()
    assert len(_portal_objects()) == 1 and not bpy.data.objects["Pane"].visible_shadow
    changed = {k for k in before[0] if before[0][k] != after[0][k]}
    assert changed == {"Pane"} and after[0]["Pane"][1:] == before[0]["Pane"][1:]   # the shadow flag alone
    assert LP.glass_note(scene) == ""
    assert "Shadow ray visibility turned off on 1 see-through object (Pane)" in out
    # Blender pushes an undo-flagged operator's step when it is run from the interface; run
    # from Python in the background it is not, so the step the interface would make is pushed here
    # (after the operator, before anything else: all its changes are in that one step).
    bpy.ops.ed.undo_push(message="Make Light Portals")
    assert bpy.ops.ed.undo() == {"FINISHED"}
    assert _state() == before


def test_one_thread_renders_run_on_one_core():
    """Every thread of the process on one core while a one-thread render runs, as before after."""
    import os

    before = os.sched_getaffinity(0)
    with S.one_core(1):
        masks = {frozenset(os.sched_getaffinity(int(t))) for t in os.listdir("/proc/self/task")}
        assert masks == {frozenset({min(before)})}
    with S.one_core(2):
        assert os.sched_getaffinity(0) == before
    assert os.sched_getaffinity(0) == before


def _sun_module():
    import importlib

    return importlib.import_module(LP.__name__.rpartition(".")[0] + ".sun")


def test_a_sun_in_the_image_is_reported_and_made_a_lamp_in_one_undo_step(capfd):
    """Under the benchmark's HDRI no portal is made, and the report names its sun and the fix; Sun as a
    Lamp makes the portals and a Sun lamp aimed at the sun, and points the world at a copy of the
    image without it; one Undo gives back the scene."""
    sun_mod = _sun_module()
    scene = S.build(sd.daylit(), world="hdri")
    found = sun_mod.world_sun(scene)
    assert found.kind == "image" and np.degrees(np.arccos(found.found.direction @ S.SUN)) < 0.5
    env = next(n for n in scene.world.node_tree.nodes if n.type == "TEX_ENVIRONMENT")
    image = env.image.name
    bpy.context.view_layer.update()  # the camera's world matrix as evaluated, as the operator sees it
    before = _state(), image, sorted(i.name for i in bpy.data.images)
    with pytest.raises(RuntimeError, match="has a sun") as refused:  # an ERROR report, from Python
        bpy.ops.openportals.light_portals()                                      # portals would make it noisier
    assert "none made" in str(refused.value) and "Sun as a Lamp" in str(refused.value)
    assert (_state(), env.image.name, sorted(i.name for i in bpy.data.images)) == before  # nothing changed
    bpy.ops.ed.undo_push(message="before")
    assert bpy.ops.openportals.light_portals(sun_lamp=True) == {"FINISHED"}
    out = capfd.readouterr().out
    lamp = bpy.data.objects[sun_mod.LAMP]
    up = np.array(lamp.matrix_world)[:3, 2]
    assert lamp.data.type == "SUN" and np.degrees(np.arccos(up @ S.SUN / np.linalg.norm(up))) < 0.5
    assert lamp.data.energy * max(lamp.data.color) == pytest.approx(10.0, rel=0.1)   # the disc's irradiance
    assert env.image.name != image and sun_mod.world_sun(scene) is None
    assert sun_mod.core_sun.find_sun(sun_mod.image_pixels(bpy.data.images[image])) is not None  # the user's image
    assert f"Sun lamp '{sun_mod.LAMP}'" in out and f"'{env.image.name}'" in out
    bpy.ops.ed.undo_push(message="Make Light Portals")  # the step the interface pushes (see the glass test)
    assert bpy.ops.ed.undo() == {"FINISHED"}
    env = next(n for n in bpy.context.scene.world.node_tree.nodes if n.type == "TEX_ENVIRONMENT")
    assert (_state(), env.image.name, sorted(i.name for i in bpy.data.images)) == before


def test_a_photographed_hdris_sun_is_found_and_an_overcast_one_has_none():
    """Blender's own CC0 studio lights (Poly Haven, 1K): the low sun of 'sunrise' is found where the
    map is brightest, bringing most of its light; the overcast 'courtyard' has no sun."""
    sun_mod = _sun_module()
    scene = S.build(sd.daylit(), world="hdri", hdri=S.studio_light("sunrise"))
    found = sun_mod.world_sun(scene)
    px = sun_mod.image_pixels(found.node.image)
    y = px[..., :3] @ sun_mod.core_sun.LUMA
    d, _ = sun_mod.core_sun.directions(*y.shape)
    brightest = d.reshape(-1, 3)[int(np.argmax(y))]
    assert found.kind == "image" and np.degrees(np.arccos(min(1.0, found.found.direction @ brightest))) < 1.0
    assert found.found.share > 0.4 and np.degrees(found.found.radius) < 1.0
    scene = S.build(sd.daylit(), world="hdri", hdri=S.studio_light("courtyard"))
    assert sun_mod.world_sun(scene) is None


def test_a_sky_textures_sun_disc_is_reported():
    sun_mod = _sun_module()
    scene = S.build(sd.daylit(), world="sky")
    assert sun_mod.world_sun(scene) is None                                   # the sample sky: no disc
    sky = next(n for n in scene.world.node_tree.nodes if n.type == "TEX_SKY")
    sky.sky_type, sky.sun_disc = "MULTIPLE_SCATTERING", True
    found = sun_mod.world_sun(scene)
    assert found.kind == "sky" and "draws a sun disc" in sun_mod.sun_note(found)


def test_one_portal_per_wall_is_one_undo_step_and_reported(daylit, capfd):
    bpy.context.view_layer.update()  # the camera's world matrix as evaluated, as after an undo
    before = _state()
    bpy.ops.ed.undo_push(message="before")
    capfd.readouterr()
    assert bpy.ops.openportals.light_portals(merge_walls=True) == {"FINISHED"}
    assert "3 light portals (one per wall)" in capfd.readouterr().out
    assert len(_portal_objects()) == len(sd.EXTERIOR["daylit"]) - 1         # the south wall's two windows: one
    bpy.ops.ed.undo_push(message="Make Light Portals")  # the step the interface pushes (see the glass test)
    assert bpy.ops.ed.undo() == {"FINISHED"}
    assert _state() == before
