"""Make Light Portals' options for the rooms that matter and the world's sampling, in the real bpy
5.0.1 (openportals_addon/light_portals.py, world_sampling.py): what each changes, what the report
says, and that one Undo gives back the scene exactly."""

import numpy as np
import pytest

from core.scenes import daylit as sd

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


def _portal_objects():
    coll = bpy.data.collections.get(LP.COLLECTION)
    return [] if coll is None else list(coll.objects)


def _state():
    """Every object's name, visibility, transform and materials, and the lights and collections."""
    obs = {o.name: (o.visible_shadow, o.visible_camera, o.hide_render, o.hide_viewport, tuple(map(tuple, o.matrix_world)),
                    tuple(s.material.name if s.material else "" for s in o.material_slots))
           for o in bpy.data.objects}
    return obs, {k: sorted(x.name for x in getattr(bpy.data, k)) for k in ("objects", "lights", "collections")}


EAST = (2.0, 3.4, 1.0, 2.2)  # a window in daylit's back room too (its east wall)


def _near(ob, sample, name):
    return np.linalg.norm(np.array(ob.matrix_world)[:3, 3] - sd.passage_rectangle(sample, name)[0]) < 0.05


def test_only_the_cameras_room_skips_the_back_rooms_window_in_one_undo_step(capfd):
    sample = sd.daylit(east=EAST)
    S.build(sample, world="uniform")
    bpy.context.view_layer.update()  # the camera's world matrix as evaluated, as after an undo
    before = _state()
    bpy.ops.ed.undo_push(message="before")
    capfd.readouterr()
    assert bpy.ops.openportals.light_portals(rooms="CAMERA") == {"FINISHED"}
    out = capfd.readouterr().out
    made = _portal_objects()
    assert len(made) == 4 and not any(_near(o, sample, "window_east") for o in made)
    for name in sd.EXTERIOR["daylit"]:
        assert sum(_near(o, sample, name) for o in made) == 1, name
    assert "1 opening to the world skipped, not in the camera's room ('Camera'): at (9.40, 2.70, 1.60)" in out
    bpy.ops.ed.undo_push(message="Make Light Portals")  # the step the interface pushes (see the glass test in test_light_portals_blender.py)
    assert bpy.ops.ed.undo() == {"FINISHED"}
    assert _state() == before
    assert bpy.ops.openportals.light_portals(rooms="CAMERA", rooms_reach=1) == {"FINISHED"}   # through the door
    assert len(_portal_objects()) == 5 and "every opening is in the camera's room" in capfd.readouterr().out
    assert bpy.ops.openportals.light_portals() == {"FINISHED"} and len(_portal_objects()) == 5   # off by default


def test_a_collections_rooms_and_the_refusals(capfd):
    sample = sd.daylit(east=EAST)
    scene = S.build(sample, world="uniform")
    coll = bpy.data.collections.new("Furniture")
    scene.collection.children.link(coll)
    coll.objects.link(bpy.data.objects["table"])                       # in the main room
    assert bpy.ops.openportals.light_portals(rooms="COLLECTION", rooms_collection="Furniture") == {"FINISHED"}
    assert len(_portal_objects()) == 4 and "not in the rooms of collection 'Furniture'" in capfd.readouterr().out
    LP.remove_light_portals()
    bpy.context.view_layer.update()
    before = _state()
    with pytest.raises(RuntimeError, match="No collection 'Nothing'"):    # an ERROR report, from Python
        bpy.ops.openportals.light_portals(rooms="COLLECTION", rooms_collection="Nothing")
    assert _state() == before
    scene.camera = None
    before = _state()
    with pytest.raises(RuntimeError, match="has no camera"):
        bpy.ops.openportals.light_portals(rooms="CAMERA")
    assert _state() == before


def _world_state(scene):
    w = scene.world
    sky = [(n.name, n.sun_disc) for n in w.node_tree.nodes if n.type == "TEX_SKY"]
    return w.name, w.cycles.sampling_method, w.cycles.sample_map_resolution, sky, scene.cycles.use_guiding


@pytest.mark.parametrize("world, words", [
    ("uniform", "world sampling AUTOMATIC -> NONE, path guiding True -> False"),
    ("sky", "world sampling AUTOMATIC -> MANUAL, map resolution 1024 -> 256, sun disc of 'Sky Texture' (no disc "
            "drawn) True -> False, path guiding True -> False"),
])
def test_tuning_the_world_sampling_is_one_undo_step_and_reported(world, words, capfd):
    scene = S.build(sd.daylit(), world=world)
    for n in scene.world.node_tree.nodes:
        if n.type == "TEX_SKY":
            n.sun_disc = True          # the flag a user's Hosek-Wilkie sky may carry, with no disc drawn
    scene.cycles.use_guiding = True
    assert bpy.ops.openportals.light_portals() == {"FINISHED"}              # off by default: nothing tuned
    assert _world_state(scene)[1:3] == ("AUTOMATIC", 1024) and scene.cycles.use_guiding
    LP.remove_light_portals()
    bpy.context.view_layer.update()
    before = _state(), _world_state(scene)
    bpy.ops.ed.undo_push(message="before")
    capfd.readouterr()
    assert bpy.ops.openportals.light_portals(world_sampling=True, sun_lamp=True) == {"FINISHED"}  # its map has a sun
    out = capfd.readouterr().out
    assert f"world '{scene.world.name}' tuned for portals: {words}" in out, out
    assert not scene.cycles.use_guiding and len(_portal_objects()) == 4
    assert {k: v for k, v in _state()[0].items() if not k.startswith(LP.OBJECT)} == before[0][0]   # the user's objects
    bpy.ops.ed.undo_push(message="Make Light Portals")  # the step the interface pushes (see the glass test in test_light_portals_blender.py)
    assert bpy.ops.ed.undo() == {"FINISHED"}
    assert (_state(), _world_state(bpy.context.scene)) == before


def test_an_images_world_is_left_as_it_is(capfd):
    scene = S.build(sd.daylit(), world="hdri")
    capfd.readouterr()
    assert bpy.ops.openportals.light_portals(world_sampling=True, sun_lamp=True) == {"FINISHED"}  # its map has a sun
    assert "sampling left as it is" in capfd.readouterr().out
    assert scene.world.cycles.sampling_method == "AUTOMATIC"
