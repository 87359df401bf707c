"""Named spaces of the fetched OpenArena maps, from their authors' own names for the places.

    python bench/locations.py [--maps czest1dm mlca1 oasago1 am_underworks2] [--write]

Each map's author named the places of the level for the game's team chat: ``target_location``
entities, a name and a point each, which ``tools/fetch_scenes.py`` keeps beside the map's OBJ.
Here they become annotations (``tests/data/spaces/<map>.json``, written with ``--write``):

- **One space per name**, but where the author names the parts of one volume of air: the two
  levels of a hall with bridges across it, the galleries round a hall, the corners of an open
  court, the stretches of one tunnel. Those are joined into one space (:data:`JOIN`, judged on
  plan views of the grid at 256). Levels that a floor divides (a gallery over a portico, two
  storeys of a room), balconies off a hall and the passages between places stay spaces of their
  own, as the arcades of the Sponza annotation do.
- **A box per point**: the largest cube with no scene voxel in it (on a grid of about 0.25 m),
  at most 4 m wide (half-size 2 m), so that a box stays a core of its space and off its walls;
  centred on the point or, for a point near a floor, on the point raised by up to 1.5 m, where
  the cube is largest. A point with less than 0.4 m of clear space (in a wall, under a low
  ceiling) is left out and reported.

The maps are in Quake units, scaled by 0.03 m (a 56-unit player is 1.7 m) as ``oa_rpg3dm2`` is.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import core  # noqa: E402
from bench import spaces  # noqa: E402
from tests.core.scenes import read_obj, scene_path  # noqa: E402

MAPS = ("czest1dm", "mlca1", "oasago1", "am_underworks2")
METRES_PER_UNIT = 0.03
CELL, MIN_HALF, MAX_HALF, RISE = 0.25, 0.4, 2.0, 1.5  # metres
#: Places of one map that are parts of one volume of air, joined into one space, judged on plan
#: views at 256: {map: [(the author's names, as a pattern), space]}. Levels that a floor divides
#: (a gallery over a portico, the two storeys of a room) and balconies off a hall stay apart.
JOIN = {
    "czest1dm": [(r"Bridges \((Upper|Low)\)", "Bridges")],  # one tall hall, bridges across it
    "mlca1": [(r"(Central|West|East) \(.*\)", r"\1")],  # three halls, each with galleries round it
    "am_underworks2": [(r"Outdoors \(.*\)", "Outdoors"),  # an open court: pillars, entrance, its top's corners
                       (r"Sewers \(.*\)", "Sewers"),  # one tunnel's parts
                       (r"Depot \(.*\)", "Depot")],
}


def space_name(name: str, author_name: str) -> str:
    """The named space of an author's place in map ``name``: the author's name, or the space
    :data:`JOIN` joins it to."""
    for pattern, space in JOIN.get(name, ()):
        if re.fullmatch(pattern, author_name):
            return re.sub(pattern, space, author_name)
    return author_name


def annotation(name: str):
    """(annotation dict, [left-out places]) of one fetched map."""
    path = scene_path(name)
    with open(path.with_name(f"{name}.locations.json")) as fh:
        places = json.load(fh)["locations"]
    v, t = read_obj(path)[:2]
    v = np.asarray(v, float) * METRES_PER_UNIT
    n = int(np.ceil((v.max(0) - v.min(0)).max() / CELL))
    grid = core.voxelize(v, np.asarray(t), resolution=n)
    d = core.chessboard_distance(grid.solid)
    boxes, left = {}, []
    for p in places:
        x = np.asarray(p["origin"], float) * METRES_PER_UNIT
        best = (0.0, x)
        for dz in np.arange(0.0, RISE + 1e-9, grid.voxel_size):  # up from a point near the floor
            i = grid.to_voxel(x + (0, 0, dz))
            half = (int(d[tuple(i)]) - 1) * grid.voxel_size if grid.contains(i[None])[0] else 0.0
            if min(half, MAX_HALF) > best[0] + 1e-9:
                best = (min(half, MAX_HALF), x + (0, 0, dz))
        if best[0] < MIN_HALF:
            left.append(f"{p['name']} at {np.round(x, 1).tolist()}: {best[0]:.2f} m clear")
            continue
        half, o = best[0] / METRES_PER_UNIT, best[1] / METRES_PER_UNIT
        boxes.setdefault(space_name(name, p["name"]), []).append([np.round(o - half).tolist(), np.round(o + half).tolist()])
    note = ("From the map author's target_location entities (tools/fetch_scenes.py); one space per name without its "
            "bracketed part and level words; a cube per point (or up to 1.5 m above it), the largest clear of the "
            f"scene's voxels at {grid.voxel_size:.2f} m, at most {2 * MAX_HALF:g} m wide (bench/locations.py).")
    return {"scene": name, "units": "Quake units (about 1 inch), z up", "metres_per_unit": METRES_PER_UNIT,
            "source": f"Debian openarena-088-data, maps/{name}.bsp (GPLv2)", "note": note,
            "spaces": dict(sorted(boxes.items()))}, left


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=list(MAPS))
    ap.add_argument("--write", action="store_true", help="write tests/data/spaces/<map>.json")
    a = ap.parse_args(argv)
    for name in a.maps:
        if scene_path(name) is None:
            print(f"{name}: not fetched (make setup), skipped")
            continue
        ann, left = annotation(name)
        print(f"{name}: {len(ann['spaces'])} spaces, {sum(len(b) for b in ann['spaces'].values())} boxes; "
              f"left out {len(left)}: {left}")
        for k, b in ann["spaces"].items():
            print(f"  {k}: {len(b)}")
        if a.write:
            with open(spaces.DATA / f"{name}.json", "w") as fh:
                json.dump(ann, fh, indent=1)
                fh.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
