"""The operator's fuzz tier: a few hundred seeded random scenes built in bpy, each through
``bpy.ops.openportals.extract()``.

Every run must end FINISHED (the user's datablocks untouched, one set of results) or
CANCELLED with an error report (the bpy module raises it as a RuntimeError), every datablock as
before; never another exception, a CANCELLED without a message, or a run over the cap (a hang
ends the session by faulthandler with a traceback). ``OPENPORTALS_FUZZ_SEED`` and
``OPENPORTALS_FUZZ_SCENES`` change the seed and the number of scenes.
"""

import collections
import faulthandler
import math
import os
import time

import numpy as np
from bpy_scenes import BOX_FACES, add_box, add_mesh, box_vertices, snapshot_all

SEED = int(os.environ.get("OPENPORTALS_FUZZ_SEED", "20261216"))
SCENES = int(os.environ.get("OPENPORTALS_FUZZ_SCENES", "300"))
CAP_S = 60.0  # per run; tiny grids take well under a second


def _soup(rng, n):
    v = rng.uniform(-1, 1, (3 * n, 3))
    return v, np.arange(3 * n).reshape(n, 3)


def _object(bpy, scene, rng, i):
    """One random object: boxes, soups, flat and degenerate meshes, NaN corners, loose
    geometry, empty meshes, text, empties, odd transforms, modifiers, hidden."""
    kind = ["box", "open_box", "soup", "flat", "degenerate", "nan", "loose", "empty_mesh", "text",
            "empty", "huge", "tiny"][int(rng.integers(0, 12))]
    name = f"F{i}_{kind}"
    if kind in ("box", "open_box", "huge", "tiny"):
        lo = rng.uniform(-2, 1, 3)
        faces = BOX_FACES if kind != "open_box" else [f for f in BOX_FACES if rng.random() < 0.6] or BOX_FACES[:1]
        ob = add_mesh(bpy, scene, name, box_vertices(lo, lo + rng.uniform(0.05, 2, 3)), faces)
        ob.scale = {"huge": (1e5,) * 3, "tiny": (1e-5,) * 3}.get(kind, (1, 1, 1))
    elif kind in ("soup", "flat", "degenerate", "nan"):
        v, t = _soup(rng, int(rng.integers(1, 8)))
        if kind == "flat":
            v[:, 2] = 0.0
        if kind == "degenerate":
            v[t[:, 2]] = v[t[:, 0]]
        if kind == "nan":
            v[rng.integers(0, len(v))] = (np.nan, 0.0, np.inf)[int(rng.integers(0, 3))]
        ob = add_mesh(bpy, scene, name, v, t)
    elif kind == "loose":
        me = bpy.data.meshes.new(name)
        me.from_pydata([tuple(p) for p in rng.uniform(-1, 1, (4, 3))], [(0, 1), (2, 3)], [])
        ob = bpy.data.objects.new(name, me)
        scene.collection.objects.link(ob)
    elif kind == "empty_mesh":
        ob = add_mesh(bpy, scene, name, [], [])
    elif kind == "text":
        ob = bpy.data.objects.new(name, bpy.data.curves.new(name, "FONT"))
        ob.data.body = "Op"
        scene.collection.objects.link(ob)
    else:
        ob = bpy.data.objects.new(name, None)
        scene.collection.objects.link(ob)
    ob.location = tuple(rng.uniform(-3, 3, 3))
    ob.rotation_euler = tuple(rng.uniform(-math.pi, math.pi, 3)) if rng.random() < 0.3 else (0, 0, 0)
    if ob.type == "MESH" and rng.random() < 0.15:
        ob.modifiers.new("arr", "ARRAY").count = int(rng.integers(0, 4))
    if rng.random() < 0.1:
        ob.scale = (0.0, 1.0, 1.0)  # a flattening scale
    if rng.random() < 0.15:
        ob.hide_set(True)
    return ob


def _settings(bpy, scene, rng, objects):
    p = scene.openportals
    if rng.random() < 0.8:
        p.size_mode, p.resolution = "RESOLUTION", int(rng.integers(2, 33))
    else:
        p.size_mode, p.voxel_size = "VOXEL_SIZE", float(10 ** rng.uniform(-3, 0.5))
    p.border = ("EMPTY", "SOLID")[int(rng.integers(0, 2))]
    p.labeling = ("FOREST", "OPENING")[int(rng.integers(0, 2))]
    p.fill = bool(rng.random() < 0.2)
    p.reachable = ("ALL", "ALL", "CURSOR", "CAMERA_LIGHTS")[int(rng.integers(0, 4))]
    scene.cursor.location = tuple(rng.uniform(-3, 3, 3))
    # a small budget keeps every grid small (what the tier is about); the tiniest ones test the refusal
    p.memory_budget_mb = float(rng.choice([1.0, 5.0])) if rng.random() < 0.1 else 64.0
    if objects and rng.random() < 0.15:
        p.bounds_object = objects[int(rng.integers(0, len(objects)))]


def _scene(bpy, rng):
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    objects = [_object(bpy, scene, rng, i) for i in range(int(rng.integers(0, 7)))]
    if rng.random() < 0.3:
        add_box(bpy, scene, "Room", (-4, -4, -4), (4, 4, 4))
    if rng.random() < 0.3:  # a light, for "Reachable from Camera/Lights"
        light = bpy.data.objects.new("Lamp", bpy.data.lights.new("Lamp", "POINT"))
        light.location = tuple(rng.uniform(-3, 3, 3))
        scene.collection.objects.link(light)
    _settings(bpy, scene, rng, objects)


def _ours(snap):
    return {k: [n for n in v if not n.startswith("OpenPortals") and not n.startswith("Portal ")]
            for k, v in snap.items() if k not in ("stats", "ray_stats")}


def _one_run(bpy, i):
    """Build scene ``i``, run the operator; ``(outcome, message, seconds)``."""
    _scene(bpy, np.random.default_rng([SEED, i]))
    before = snapshot_all(bpy)
    if os.environ.get("OPENPORTALS_FUZZ_VERBOSE"):
        print(f"scene {i}: {len(bpy.data.objects)} objects", flush=True)
    t0 = time.perf_counter()
    faulthandler.dump_traceback_later(CAP_S, exit=True)
    try:
        result = bpy.ops.openportals.extract()
    except RuntimeError as exc:
        outcome, message = "cancelled", str(exc)
    else:
        outcome, message = ("finished" if result == {"FINISHED"} else f"returned {sorted(result)}"), ""
    finally:
        faulthandler.cancel_dump_traceback_later()
    seconds = time.perf_counter() - t0
    after = snapshot_all(bpy)
    if outcome == "cancelled":
        assert after == before, f"scene {i}: a cancelled run changed the scene ({message})"
        text = message.split(":", 1)[-1].strip()
        assert len(text) >= 15 and "Traceback" not in message, f"scene {i}: unclear report {message!r}"
    elif outcome == "finished":
        assert _ours(after) == _ours(before), f"scene {i}: the run changed the user's datablocks"
        st = bpy.context.scene.openportals.stats
        assert st["regions"] >= 1 and len(bpy.data.collections["OpenPortals Portals"].objects) == st["portals"]
        assert not any(n.endswith(".001") for n in after["objects"] + after["meshes"])
    return outcome, message, seconds


def test_random_scenes_finish_or_cancel_with_a_report(bpy_empty):
    bpy = bpy_empty
    t0 = time.monotonic()
    runs = [_one_run(bpy, i) for i in range(SCENES)]
    by = collections.Counter(o for o, _, _ in runs)
    assert set(by) <= {"finished", "cancelled"}, f"{by} (seed {SEED})"
    slowest = max(s for _, _, s in runs)
    assert slowest < CAP_S
    reasons = collections.Counter(m.split(":", 1)[-1].strip()[:50] for o, m, _ in runs if o == "cancelled")
    print(f"\noperator fuzz: {SCENES} scenes (seed {SEED}) in {time.monotonic() - t0:.1f} s: {dict(by)}, "
          f"slowest run {slowest:.2f} s; most common refusals {reasons.most_common(6)}")
    # both ends are exercised, or the tier tests little
    assert by["finished"] > 0.2 * SCENES and by["cancelled"] > 0.1 * SCENES
