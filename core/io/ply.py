"""The portals as one binary little-endian PLY, with per-face labels (no bpy), and its reader.

Faces carry ``portal_id``, ``region_a``, ``region_b`` and ``area`` (world units squared), so a
renderer that loads the PLY knows which regions each portal polygon joins.
"""

from __future__ import annotations

import numpy as np

from .polygons import mesh_arrays

_PLY_FACE = [("portal_id", "i4"), ("region_a", "i4"), ("region_b", "i4"), ("area", "f4")]


def portal_face_table(extraction):
    """Per-polygon labels of the portal polygons: portal_id, region_a, region_b, area (world)."""
    pp = extraction.portal_polygons
    pairs = np.array([p.regions for p in extraction.portals], np.int32).reshape(-1, 2)
    return {"portal_id": pp.group.astype(np.int32),
            "region_a": pairs[pp.group, 0] if len(pp) else np.zeros(0, np.int32),
            "region_b": pairs[pp.group, 1] if len(pp) else np.zeros(0, np.int32),
            "area": pp.area.astype(np.float32)}


def write_ply(path, extraction):
    """All portal polygons in one binary little-endian PLY: quads with face properties
    ``portal_id``, ``region_a``, ``region_b`` and ``area`` (world units squared)."""
    verts, faces = mesh_arrays(extraction.portal_polygons)
    table = portal_face_table(extraction)
    n = len(faces)
    header = ["ply", "format binary_little_endian 1.0",
              "comment OpenPortals portals (Noel & Biri 2015); world units",
              f"element vertex {len(verts)}", "property float x", "property float y", "property float z",
              f"element face {n}", "property list uchar int vertex_indices"]
    header += [f"property {'int' if t == 'i4' else 'float'} {name}" for name, t in _PLY_FACE]
    header.append("end_header")
    fdt = np.dtype([("count", "u1"), ("idx", "<i4", (4,))] + [(k, "<" + t) for k, t in _PLY_FACE])
    frec = np.zeros(n, fdt)
    frec["count"] = 4
    frec["idx"] = faces
    for k, _ in _PLY_FACE:
        frec[k] = table[k]
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(np.ascontiguousarray(verts, "<f4").tobytes())
        f.write(frec.tobytes())
    return path


def read_ply(path):
    """Read a PLY written by :func:`write_ply` (or any binary little-endian PLY whose faces are
    all quads or all triangles with int/float properties). Returns
    ``{"vertices": (n, 3), "faces": (m, k), <face property>: (m,)}``."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    lines = data[:end].decode("ascii").splitlines()
    if lines[0] != "ply" or "binary_little_endian" not in lines[1]:
        raise ValueError(f"{path}: not a binary little-endian PLY")
    elements, cur = [], None
    types = {"float": "f4", "float32": "f4", "double": "f8", "int": "i4", "int32": "i4",
             "uint": "u4", "uchar": "u1", "uint8": "u1", "char": "i1", "short": "i2", "ushort": "u2"}
    for ln in lines[2:]:
        w = ln.split()
        if w[0] == "element":
            cur = [w[1], int(w[2]), []]
            elements.append(cur)
        elif w[0] == "property":
            cur[2].append((w[-1], w[1:-1]))
    pos = end
    out = {}
    for name, count, props in elements:
        if any(p[0] == "list" for _, p in props):
            (_, (_, ct, it)), = [x for x in props if x[1][0] == "list"]
            k = int(np.frombuffer(data, "<" + types[ct], 1, pos)[0]) if count else 4
            dt = [("count", "<" + types[ct]), ("idx", "<" + types[it], (k,))]
            dt += [(n, "<" + types[p[0]]) for n, p in props if p[0] != "list"]
        else:
            dt = [(n, "<" + types[p[0]]) for n, p in props]
        rec = np.frombuffer(data, np.dtype(dt), count, pos)
        pos += rec.nbytes
        if name == "vertex":
            out["vertices"] = np.stack([rec["x"], rec["y"], rec["z"]], 1).astype(np.float64)
        elif name == "face":
            out["faces"] = rec["idx"].astype(np.int64)
            for n in rec.dtype.names:
                if n not in ("count", "idx"):
                    out[n] = rec[n].copy()
    return out
