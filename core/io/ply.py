"""The portals as one binary little-endian PLY, with per-face labels (no bpy), and its reader.

The faces are the portals' simple polygons (:func:`core.io.ngons.portal_ngons`, the geometry of
every export and of the Blender objects), each with ``portal_id``, ``region_a``, ``region_b``
and ``area`` (world units squared), so a renderer that loads the PLY knows which regions each
portal polygon joins.
"""

from __future__ import annotations

import numpy as np

_PLY_FACE = [("portal_id", "i4"), ("region_a", "i4"), ("region_b", "i4"), ("area", "f4")]


def portal_face_table(extraction):
    """Per-polygon labels of the portal polygons: portal_id, region_a, region_b, area (world)."""
    pp = extraction.portal_ngons
    pairs = np.array([p.regions for p in extraction.portals], np.int32).reshape(-1, 2)
    return {"portal_id": pp.group.astype(np.int32),
            "region_a": pairs[pp.group, 0] if len(pp) else np.zeros(0, np.int32),
            "region_b": pairs[pp.group, 1] if len(pp) else np.zeros(0, np.int32),
            "area": pp.area.astype(np.float32)}


def write_ply(path, extraction):
    """All portal polygons in one binary little-endian PLY: n-gons with face properties
    ``portal_id``, ``region_a``, ``region_b`` and ``area`` (world units squared)."""
    ng = extraction.portal_ngons
    table = portal_face_table(extraction)
    n = len(ng)
    header = ["ply", "format binary_little_endian 1.0",
              "comment OpenPortals portals (Noel & Biri 2015); world units",
              f"element vertex {len(ng.vertices)}", "property float x", "property float y", "property float z",
              f"element face {n}", "property list uchar int vertex_indices"]
    header += [f"property {'int' if t == 'i4' else 'float'} {name}" for name, t in _PLY_FACE]
    header.append("end_header")
    if n and int(ng.sizes.max()) > 255:
        raise ValueError("a portal polygon has more than 255 corners, more than a PLY face list holds")
    first = np.r_[0, np.cumsum(ng.sizes)[:-1]]
    records = []
    for size in np.unique(ng.sizes):  # one record layout per corner count, written in polygon order
        sel = np.flatnonzero(ng.sizes == size)
        rec = np.zeros(len(sel), [("count", "u1"), ("idx", "<i4", (int(size),))]
                       + [(k, "<" + t) for k, t in _PLY_FACE])
        rec["count"] = size
        rec["idx"] = first[sel, None] + np.arange(size)
        for k, _ in _PLY_FACE:
            rec[k] = table[k][sel]
        records += [(i, r.tobytes()) for i, r in zip(sel.tolist(), rec)]
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(np.ascontiguousarray(ng.vertices, "<f4").tobytes())
        f.write(b"".join(r for _, r in sorted(records)))
    return path


def read_ply(path):
    """Read a PLY written by :func:`write_ply` (or any binary little-endian PLY with one list
    property on its faces and int/float properties). Returns ``{"vertices": (n, 3), "faces":
    [m arrays of vertex indices], <face property>: (m,)}``."""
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
            rec, pos = _list_records(data, pos, count, props, types)
        else:
            rec = np.frombuffer(data, np.dtype([(n, "<" + types[p[0]]) for n, p in props]), count, pos)
            pos += rec.nbytes
        if name == "vertex":
            out["vertices"] = np.stack([rec["x"], rec["y"], rec["z"]], 1).astype(np.float64)
        elif name == "face":
            out["faces"] = rec["idx"]
            for n in rec:
                if n not in ("count", "idx"):
                    out[n] = rec[n]
    return out


def _list_records(data, pos, count, props, types):
    """Records of an element with one list property (faces of any corner count): ``idx`` a list
    of int64 arrays, every other property an array; and the position after them."""
    (_, (_, ct, it)), = [x for x in props if x[1][0] == "list"]
    rest = [(n, "<" + types[p[0]]) for n, p in props if p[0] != "list"]
    tail = np.dtype(rest)
    idx, values = [], []
    for _ in range(count):
        k = int(np.frombuffer(data, "<" + types[ct], 1, pos)[0])
        pos += np.dtype(types[ct]).itemsize
        idx.append(np.frombuffer(data, "<" + types[it], k, pos).astype(np.int64))
        pos += k * np.dtype(types[it]).itemsize
        values.append(np.frombuffer(data, tail, 1, pos))
        pos += tail.itemsize
    table = np.concatenate(values) if values else np.zeros(0, tail)
    return {"idx": idx, **{n: table[n].copy() for n, _ in rest}}, pos
