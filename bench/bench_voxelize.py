"""Voxelizer benchmark: core.voxelize against trimesh's ``voxelized`` at equal pitch, same run.

One command, prints a table (and writes it as Markdown with --markdown FILE):

    .venv/bin/python bench/bench_voxelize.py [--resolutions 256 512] [--skip-trimesh]

For each shared real scene and a 1.3 M-triangle synthetic sphere (icosphere level 8, randomly
rotated), at each resolution (voxels along the longest side): seconds, triangles/s, voxels/s
(grid voxels per second), and whether a space the geometry closes stays sealed (a probe
point whose 6-connected empty component must not be the outside's). Then the wall thickness
of ours, of an exact plane-box overlap and of trimesh on random planes (``--walls``: only that). trimesh runs in a child
process limited to TRIMESH_SECONDS and TRIMESH_BYTES; a failure is reported, not fatal.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import cc3d  # noqa: E402
import trimesh  # noqa: E402

from core import voxelize  # noqa: E402
from core.scenes.obj import read_obj  # noqa: E402
from tests.core.scenes import scene_path  # noqa: E402

# a point each scene's geometry closes off from the outside (None: nothing is closed)
PROBES = {
    "cornell_box": (-2.6, 4.3, -2.5),  # inside the tall block (six unwelded quads)
    "sponza_crytek_lowpoly": None,  # open to the sky
    "oa_rpg3dm2": (-260.0, 328.0, 485.0),  # an upper hall; the sky shell closes the level
    "sphere_1.3M": (0.0, 0.0, 0.0),
}


def synthetic_sphere():
    mesh = trimesh.creation.icosphere(subdivisions=8)
    rot = trimesh.transformations.random_rotation_matrix(np.random.default_rng(0).random(3))
    mesh.apply_transform(rot)
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def sealed(solid, probe_index):
    """True if the probe voxel is empty and not 6-connected to the grid's outside layer."""
    padded = np.pad(solid, 1)  # an empty shell: the outside
    labels = cc3d.connected_components(~padded, connectivity=6)
    idx = tuple(np.asarray(probe_index) + 1)
    if any(i < 0 or i >= n for i, n in zip(idx, padded.shape)) or padded[idx]:
        return "probe on wall"
    return "yes" if labels[idx] != labels[0, 0, 0] else "LEAKS"


def run_ours(v, t, res, probe):
    t0 = time.perf_counter()
    grid = voxelize(v, t, resolution=res, max_bytes=10**9 * 29)
    sec = time.perf_counter() - t0
    seal = "-" if probe is None else sealed(grid.solid, grid.to_voxel(probe))
    return grid, sec, seal


# trimesh runs in a child process with these limits (it can need many GB and many minutes)
TRIMESH_SECONDS = 150
TRIMESH_BYTES = 6 * 2**30


def run_trimesh_child(name, pitch):
    """Run trimesh in a limited child process; returns (seconds or None, sealed or reason)."""
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (TRIMESH_BYTES, TRIMESH_BYTES))

    cmd = [sys.executable, __file__, "--child", name, repr(pitch)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=TRIMESH_SECONDS, preexec_fn=limit)
    except subprocess.TimeoutExpired:
        return None, f"timeout > {TRIMESH_SECONDS} s"
    if out.returncode != 0:
        last = (out.stderr.strip().splitlines() or ["crashed"])[-1]
        if "MemoryError" in out.stderr or out.returncode < 0:
            last = f"out of memory (> {TRIMESH_BYTES / 2**30:.0f} GB)"
        return None, last[:60]
    res = json.loads(out.stdout.strip().splitlines()[-1])
    return res["seconds"], res["sealed"]


def load_case(name):
    if name == "sphere_1.3M":
        return synthetic_sphere()
    path = scene_path(name)
    if path is None:
        return None
    v, t, _ = read_obj(path)
    return v, t


def run_trimesh(v, t, pitch, probe):
    mesh = trimesh.Trimesh(v, t, process=False)
    t0 = time.perf_counter()
    vg = mesh.voxelized(pitch)
    matrix = vg.matrix
    sec = time.perf_counter() - t0
    seal = "-"
    if probe is not None:
        index = np.round((np.asarray(probe) - vg.transform[:3, 3]) / pitch).astype(int)
        seal = sealed(matrix, index)
    return matrix, sec, seal


def wall_thickness(planes=40, res=48, seed=0):
    """Voxels per voxel-area of a zero-thickness wall at random orientations: ours, the exact
    plane-box overlap (conservative voxelization) on the same grid, and trimesh; and how many of
    trimesh's walls split space (6-separate) at all."""
    rng = np.random.default_rng(seed)
    ours, overlap, theirs, bound, split = [], [], [], [], 0
    size = 2.0 / res
    for _ in range(planes):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        a = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        a /= np.linalg.norm(a)
        b = np.cross(n, a)
        v, t = 3 * np.array([a + b, -a + b, -a - b, a - b]), [[0, 1, 2], [0, 2, 3]]
        grid = voxelize(v, t, voxel_size=size, bounds=[[-1.0] * 3, [1.0] * 3])
        centre = grid.to_world(np.indices(grid.shape).reshape(3, -1).T)
        inner = (np.abs(centre) < 0.5).all(1)  # count in the middle cube, away from the bounds
        s, r = rng.uniform(-1, 1, (2, 200_000))
        area = 4 * (np.abs(s[:, None] * a + r[:, None] * b) < 0.5).all(1).mean() / size**2
        ours.append((grid.solid.ravel() & inner).sum() / area)
        overlap.append(((np.abs(centre @ n) <= np.abs(n).sum() * size / 2) & inner).sum() / area)
        bound.append(np.abs(n).max())
        vg = trimesh.Trimesh(v, t).voxelized(size)
        theirs.append((np.abs(vg.points) < 0.5).all(1).sum() / area)
        split += cc3d.connected_components(~vg.matrix, connectivity=6, return_N=True)[1] >= 2
    return {"ours": float(np.mean(ours)), "|n|_inf": float(np.mean(bound)),
            "box overlap": float(np.mean(overlap)), "trimesh": float(np.mean(theirs)),
            "trimesh walls that split space": f"{split} of {planes}"}


def print_walls():
    print("\nwall thickness, voxels per voxel-area of a zero-thickness wall (40 random orientations, 48 per side):")
    for key, val in wall_thickness().items():
        print(f"  {key:32s} {val if isinstance(val, str) else f'{val:.3f}'}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolutions", type=int, nargs="+", default=[256, 512])
    parser.add_argument("--skip-trimesh", action="store_true")
    parser.add_argument("--trimesh-max", type=int, default=None,
                        help="run trimesh only up to this resolution (at 512 it runs out of 6 GB after minutes)")
    parser.add_argument("--markdown", type=Path)
    parser.add_argument("--walls", action="store_true", help="only the wall-thickness comparison")
    parser.add_argument("--child", nargs=2, metavar=("MESH", "PITCH"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        v, t = load_case(args.child[0])
        _, sec, seal = run_trimesh(v, t, float(args.child[1]), PROBES[args.child[0]])
        print(json.dumps({"seconds": sec, "sealed": seal}))
        return
    if args.walls:
        print_walls()
        return

    cases = []
    for name in ("cornell_box", "sponza_crytek_lowpoly", "oa_rpg3dm2", "sphere_1.3M"):
        case = load_case(name)
        if case is None:
            print(f"skipping {name}: shared scenes not found", file=sys.stderr)
            continue
        cases.append((name, *case))

    header = ("mesh", "triangles", "res", "grid", "ours s", "ours tri/s", "ours vox/s", "ours sealed",
              "trimesh s", "trimesh tri/s", "trimesh sealed", "speed-up")
    rows = []
    for name, v, t in cases:
        for res in args.resolutions:
            grid, sec, seal = run_ours(v, t, res, PROBES[name])
            voxels = grid.solid.size
            row = [name, f"{len(t):,}", str(res), "x".join(map(str, grid.shape)), f"{sec:.2f}",
                   f"{len(t) / sec:,.0f}", f"{voxels / sec:,.0f}", seal]
            if args.skip_trimesh:
                row += ["-", "-", "-", "-"]
            elif args.trimesh_max is not None and res > args.trimesh_max:
                row += ["-", "-", f"not run (above {args.trimesh_max})", "-"]
            else:
                tsec, tseal = run_trimesh_child(name, grid.voxel_size)
                if tsec is None:
                    row += ["-", "-", f"fails: {tseal}", "-"]
                else:
                    row += [f"{tsec:.2f}", f"{len(t) / tsec:,.0f}", tseal, f"{tsec / sec:.0f}x"]
            rows.append(row)
            print("  ".join(row), flush=True)
            del grid

    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    lines = ["| " + " | ".join(h.ljust(w) for h, w in zip(header, widths)) + " |",
             "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
    lines += ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |" for r in rows]
    print()
    print("\n".join(lines))
    if args.markdown:
        args.markdown.write_text("\n".join(lines) + "\n")
    print_walls()


if __name__ == "__main__":
    main()
