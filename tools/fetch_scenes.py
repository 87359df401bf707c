"""More real architecture for the tests and benchmarks: OpenArena maps from Debian, as OBJ.

    python tools/fetch_scenes.py --pk3 PAK.pk3 [--out .cache/scenes] [--maps czest1dm mlca1 oasago1 am_underworks2]

``make setup`` downloads Debian's ``openarena-088-data`` (GPLv2: the game's 0.8.8 maps, Quake 3
BSP files in one ``.pk3`` zip), unpacks it and runs this. For each map it reads the BSP with
``bsp-tool`` (PyPI) and writes ``<out>/<map>/<map>.obj``: the world's draw surfaces (the first
model; doors and lifts are other models, left out), polygons and triangle soups as they are,
Bezier patches tessellated 6 x 6 per 3 x 3 control points as the shared OpenArena scene was,
without flares and the faces of fog, water, slime and lava volumes (the sky's faces stay: they
close the level). Beside it ``<map>.locations.json`` holds the map author's own names for the
places of the level (its ``target_location`` entities: a name and a point, in Quake units, z up),
which ``tests/data/spaces`` turns into named spaces. Maps already written are not read again.
Only bsp-tool and NumPy are needed: the product never reads BSP files.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import zipfile

import numpy as np

#: The maps fetched by default, of the 38 in the package: interiors of rooms, halls, passages and
#: arches whose authors named their places by the spaces (21 of the 38 name places; many of those
#: name item spots, "Railgun", "Quad Damage", or team bases).
MAPS = ("czest1dm", "mlca1", "oasago1", "am_underworks2")
#: Content flags of the volumes a player moves through (Quake 3's CONTENTS_LAVA, SLIME, WATER, FOG).
NOT_WALLS = 8 | 16 | 32 | 64
PLANAR, PATCH, SOUP, FLARE = 1, 2, 3, 4
LEVEL = 6  # steps of a tessellated patch along each side


def _bezier(control: np.ndarray, level: int = LEVEL):
    """Vertices ((level+1)^2, 3) and triangles of one biquadratic patch of 3 x 3 control points."""
    t = np.linspace(0.0, 1.0, level + 1)
    b = np.stack([(1 - t) ** 2, 2 * t * (1 - t), t**2], 1)  # (level+1, 3)
    v = np.einsum("ia,jb,abk->ijk", b, b, control).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(level), np.arange(level), indexing="ij")
    a = (i * (level + 1) + j).ravel()
    tri = np.concatenate([np.stack([a, a + level + 1, a + 1], 1), np.stack([a + 1, a + level + 1, a + level + 2], 1)])
    return v, tri


def map_mesh(bsp):
    """(vertices (n, 3), triangles (m, 3)) of a loaded Quake 3 BSP's world, Quake units."""
    pos = np.array([tuple(v.position) for v in bsp.VERTICES], float)
    idx = np.array(list(bsp.INDICES), np.int64)
    model = bsp.MODELS[0]
    vs, ts, base = [pos], [], len(pos)
    for face in bsp.FACES[model.first_face: model.first_face + model.num_faces]:
        flags = bsp.TEXTURES[face.texture].flags
        kind = face.type.value
        if kind == FLARE or int(flags.contents.value) & NOT_WALLS:
            continue
        if kind in (PLANAR, SOUP):
            k = idx[face.first_mesh_vertex: face.first_mesh_vertex + face.num_mesh_vertices]
            ts.append((face.first_vertex + k).reshape(-1, 3))
        elif kind == PATCH:
            w, h = int(face.patch.x), int(face.patch.y)
            grid = pos[face.first_vertex: face.first_vertex + w * h].reshape(h, w, 3)
            for r in range(0, h - 2, 2):
                for c in range(0, w - 2, 2):
                    v, t = _bezier(grid[r: r + 3, c: c + 3])
                    vs.append(v)
                    ts.append(t + base)
                    base += len(v)
    return np.concatenate(vs), np.concatenate(ts).astype(np.int64)


def locations(bsp):
    """The map author's named places: [{"name", "origin"}] from its target_location entities."""
    out = []
    for e in bsp.ENTITIES:
        if e.get("classname") == "target_location" and e.get("message") and e.get("origin"):
            name = re.sub(r"\^.", "", e["message"]).strip()  # without Quake's colour codes (^1 red ...)
            out.append({"name": name, "origin": [float(x) for x in e["origin"].split()]})
    return out


def write_obj(path, vertices, triangles):
    """A plain OBJ: ``v`` lines, then ``f`` lines (1-based)."""
    with open(path, "w") as fh:
        fh.write(f"# {len(vertices)} vertices, {len(triangles)} triangles\n")
        np.savetxt(fh, vertices, fmt="v %.6g %.6g %.6g")
        np.savetxt(fh, triangles + 1, fmt="f %d %d %d")


def fetch(pk3, out, maps=MAPS):
    """Write every map of ``maps`` found in ``pk3`` under ``out``; the names written."""
    import bsp_tool  # the BSP reader: only here, never in core/ or the extension

    written = []
    with zipfile.ZipFile(pk3) as z:
        for name in maps:
            folder = os.path.join(out, name)
            obj = os.path.join(folder, f"{name}.obj")
            if os.path.exists(obj):
                written.append(name)
                continue
            os.makedirs(folder, exist_ok=True)
            bsp = bsp_tool.IdTechBsp.from_bytes(bsp_tool.branches.id_software.quake3, f"{name}.bsp",
                                                z.read(f"maps/{name}.bsp"))
            v, t = map_mesh(bsp)
            with open(os.path.join(folder, f"{name}.locations.json"), "w") as fh:
                json.dump({"map": name, "source": "Debian openarena-088-data, maps/" + name + ".bsp (GPLv2)",
                           "units": "Quake units, z up", "locations": locations(bsp)}, fh, indent=1)
            write_obj(obj + ".part", v, t)
            os.replace(obj + ".part", obj)
            print(f"{name}: {len(t)} triangles, {len(locations(bsp))} named places -> {obj}")
            written.append(name)
    return written


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pk3", required=True, help="openarena-088-data's pak6-patch088.pk3")
    ap.add_argument("--out", default=os.path.join(".cache", "scenes"))
    ap.add_argument("--maps", nargs="+", default=list(MAPS))
    a = ap.parse_args(argv)
    fetch(a.pk3, a.out, a.maps)
    return 0


if __name__ == "__main__":
    sys.exit(main())
