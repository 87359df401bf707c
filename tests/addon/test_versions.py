"""The version-matrix subset: what must work on every supported Blender (4.2 LTS, 4.5 LTS, 5.0,
5.2 LTS), the extension installed from the built zip the way Blender installs it.

Run by ``make test-versions`` once per bpy (see docs/versions.md); the full add-on tier runs on
bpy 5.0.1 only. Only public surfaces are used: the operators, ``scene.openportals``, the
object and collection names, the exported files. ``OPENPORTALS_EXPECT_BPY`` (e.g. ``4.2``)
makes the first test check that the matrix really runs the Blender it claims to.
"""

import json
import os
import struct

import numpy as np
import pytest
from bpy_scenes import add_mesh, snapshot_all, two_rooms

TESTED = ("4.2", "4.5", "5.0", "5.2")


@pytest.fixture
def rooms(bpy_empty):
    """Two rooms joined by a door, every OpenPortals setting at its default."""
    two_rooms(bpy_empty, bpy_empty.context.scene)
    return bpy_empty


def test_blender_is_a_tested_version_and_the_extension_is_installed(addon):
    import bpy
    version = ".".join(map(str, bpy.app.version[:2]))
    assert version in TESTED, f"bpy {bpy.app.version_string} is not one of the tested versions {TESTED}"
    expected = os.environ.get("OPENPORTALS_EXPECT_BPY")
    if expected:
        assert version == expected, f"expected bpy {expected}, running {bpy.app.version_string}"
    assert addon.__name__ == "bl_ext.user_default.openportals"
    assert addon.__name__ in bpy.context.preferences.addons
    assert os.path.realpath(addon.__file__).startswith(os.path.realpath(bpy.utils.user_resource("EXTENSIONS")))
    print(f"bpy {bpy.app.version_string}, numpy {np.__version__}")


def test_extract_with_defaults(rooms):
    bpy = rooms
    p = bpy.context.scene.openportals
    rna = type(p).bl_rna.properties
    for name in ("size_mode", "resolution", "memory_budget_mb", "border", "labeling", "fill", "reachable", "source"):
        assert getattr(p, name) == rna[name].default, f"{name} is not at its default"
    assert bpy.ops.openportals.extract() == {"FINISHED"}
    st = p.stats
    assert st["regions"] >= 2 and st["portals"] >= 1, st
    assert max(st["shape"]) == p.resolution + 2  # along the longest side, one voxel of padding each way
    root = bpy.data.collections["OpenPortals"]
    assert root.name in bpy.context.scene.collection.children
    portals = bpy.data.collections["OpenPortals Portals"].objects
    assert len(portals) == st["portals"]
    for ob in portals:
        a, b = ob["regions"]
        assert ob.name == f"Portal {a}-{b}" and 1 <= a < b <= st["regions"]
        assert sum(poly.area for poly in ob.data.polygons) == pytest.approx(ob["area"], rel=1e-4)
    me = bpy.data.objects["OpenPortals Regions"].data
    labels = np.empty(len(me.polygons), np.int32)
    me.attributes["region"].data.foreach_get("value", labels)
    assert labels.min() >= 1 and labels.max() <= st["regions"] and len(np.unique(labels)) >= 2


def test_rerun_replaces(rooms):
    bpy = rooms
    bpy.ops.openportals.extract()
    first = snapshot_all(bpy)
    bpy.ops.openportals.extract()
    second = snapshot_all(bpy)
    assert {k: v for k, v in first.items() if k != "stats"} == {k: v for k, v in second.items() if k != "stats"}
    assert not any(n.endswith(".001") for n in second["objects"] + second["meshes"] + second["collections"])
    bpy.context.scene.openportals.resolution = 24  # a different grid still replaces the run
    bpy.ops.openportals.extract()
    assert sum(c.name.startswith("OpenPortals") for c in bpy.data.collections) == 2
    assert bpy.context.scene.openportals.stats["shape"] != json.loads(first["stats"])["shape"]


def test_ray_bundle(rooms):
    bpy = rooms
    scene = bpy.context.scene
    scene.cursor.location = (2.0, 2.0, 1.5)  # the middle of room A
    p = scene.openportals
    p.ray_count = 150
    assert bpy.ops.openportals.ray_bundle() == {"FINISHED"}
    st = p.ray_stats
    ob = bpy.data.objects["OpenPortals Rays"]
    assert len(ob.data.curves if ob.type == "CURVES" else ob.data.splines) == 150
    assert st["hit_first"] + st["entered_neighbour"] + st["escaped_grid"] == 150
    p.ray_strategy = "PORTAL"
    assert bpy.ops.openportals.ray_bundle() == {"FINISHED"}
    assert p.ray_stats["fraction_left"] > st["fraction_left"]
    assert sum(o.name.startswith("OpenPortals Rays") for o in bpy.data.objects) == 1


def _read_ply(path):
    """A binary little-endian PLY read from its own header: vertices and the face properties."""
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert header[:2] == ["ply", "format binary_little_endian 1.0"], header[:2]
    counts, props, element = {}, {"vertex": [], "face": []}, None
    for line in header:
        w = line.split()
        if w[0] == "element":
            element, counts[w[1]] = w[1], int(w[2])
        elif w[0] == "property" and w[1] != "list":
            props[element].append((w[2], {"float": "<f4", "int": "<i4", "uchar": "u1"}[w[1]]))
        elif w[0] == "property":
            assert w[2:4] == ["uchar", "int"], line
            props[element].append(("idx", None))
    v = np.frombuffer(data, np.dtype(props["vertex"]), counts["vertex"], end)
    pos, faces = end + v.nbytes, []
    tail = np.dtype([p for p in props["face"] if p[1] is not None])
    for _ in range(counts["face"]):  # each face: its corner count, its corners, its properties
        n = data[pos]
        idx = np.frombuffer(data, "<i4", n, pos + 1)
        faces.append((n, idx, np.frombuffer(data, tail, 1, pos + 1 + 4 * n)[0]))
        pos += 1 + 4 * n + tail.itemsize
    assert pos == len(data), "trailing bytes after the faces"
    f = {"n": np.array([x[0] for x in faces]), "idx": [x[1] for x in faces]}
    f.update({k: np.array([x[2][k] for x in faces]) for k in tail.names})
    return v, f


def test_export_reads_back(rooms, tmp_path):
    bpy = rooms
    assert bpy.ops.openportals.extract() == {"FINISHED"}
    assert bpy.ops.openportals.export(directory=str(tmp_path)) == {"FINISHED"}
    portals = {int(o["portal_id"]): tuple(int(r) for r in o["regions"])
               for o in bpy.data.collections["OpenPortals Portals"].objects}
    graph = json.loads((tmp_path / "portals.json").read_text())
    assert {int(p["id"]): tuple(p["regions"]) for p in graph["portals"]} == portals
    assert graph["grid"]["shape"] == bpy.context.scene.openportals.stats["shape"]
    v, f = _read_ply(tmp_path / "portals.ply")
    assert (f["n"] >= 4).all() and all(i.min() >= 0 and i.max() < len(v) for i in f["idx"])
    assert {int(i): (int(a), int(b)) for i, a, b in zip(f["portal_id"], f["region_a"], f["region_b"])} == portals
    gltf = json.loads((tmp_path / "portals.gltf").read_text())
    assert len(gltf["meshes"]) == len(portals)
    buf = (tmp_path / gltf["buffers"][0]["uri"]).read_bytes()
    assert len(buf) == gltf["buffers"][0]["byteLength"]
    ids = set()
    for mesh in gltf["meshes"]:
        acc = gltf["accessors"][mesh["primitives"][0]["attributes"]["_PORTAL_ID"]]
        view = gltf["bufferViews"][acc["bufferView"]]
        fmt = {5126: "f", 5125: "I", 5123: "H", 5121: "B"}[acc["componentType"]]
        ids |= set(struct.unpack_from(f"<{acc['count']}{fmt}", buf, view.get("byteOffset", 0) + acc.get("byteOffset", 0)))
    assert {int(i) for i in ids} == set(portals)


def test_bad_input_leaves_the_scene_unchanged(rooms):
    bpy = rooms
    assert bpy.ops.openportals.extract() == {"FINISHED"}
    p = bpy.context.scene.openportals
    p.resolution, p.memory_budget_mb = 1500, 100  # over the budget: the last run stays
    before = snapshot_all(bpy)
    with pytest.raises(RuntimeError, match="memory budget"):
        bpy.ops.openportals.extract()
    assert snapshot_all(bpy) == before
    bpy.ops.wm.read_homefile(use_empty=True)  # an empty scene: nothing to extract
    before = snapshot_all(bpy)
    with pytest.raises(RuntimeError, match="no mesh object"):
        bpy.ops.openportals.extract()
    assert snapshot_all(bpy) == before
    add_mesh(bpy, bpy.context.scene, "flat", [(0, 0, 0), (1, 1, 1), (2, 2, 2)], [(0, 1, 2)])
    before = snapshot_all(bpy)
    with pytest.raises(RuntimeError, match="degenerate|zero area"):
        bpy.ops.openportals.extract()
    assert snapshot_all(bpy) == before
