"""Named spaces of the shared real scenes, and the paired score of a labeling against them.

The annotations are ``tests/data/spaces/<scene>.json`` (see tests/data/spaces/README.md):
boxes inside the spaces a person would name, in the scene's own units. A voxel in two boxes
belongs to the smaller one, as in the sample scenes' ``areas``.

The *paired* score pairs named spaces and regions one to one (greedily, the largest
intersection over union first) and averages the IoU of each space with its region over the
spaces (0 for a space left without a region). It is measured inside the annotated volume
(the union of the boxes), since the boxes are cores of the spaces, not their whole extent:
a region reaching past a box into space nobody named is not penalized, a region holding two
boxes or a box cut in two is. Completeness and purity alone reward merging everything or
splitting everything; the paired score falls in both cases.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "spaces"


def annotated_scenes() -> list:
    """Names of the scenes with an annotation file."""
    return sorted(p.stem for p in DATA.glob("*.json"))


def load_boxes(name: str) -> dict:
    """``{space name: [(lo, hi), ...]}``: the world boxes of each named space of a scene (a space
    is one box ``[lo, hi]`` in the file, or a list of them)."""
    with open(DATA / f"{name}.json") as fh:
        spaces = json.load(fh)["spaces"]
    out = {}
    for k, value in spaces.items():
        a = np.asarray(value, float)
        out[k] = [(b[0], b[1]) for b in (a[None] if a.ndim == 2 else a)]
    return out


def load_spaces(name: str) -> dict:
    """``{space name: (lo, hi)}``: the box around each named space's boxes."""
    return {k: (np.min([lo for lo, _ in b], 0), np.max([hi for _, hi in b], 0)) for k, b in load_boxes(name).items()}


def metres_per_unit(name: str) -> float:
    """The annotation's ``metres_per_unit`` (1 where it has none)."""
    with open(DATA / f"{name}.json") as fh:
        return float(json.load(fh).get("metres_per_unit", 1.0))


def real_scene(name: str, vertices, triangles) -> SimpleNamespace:
    """A shared scene shaped like a sample scene (``vertices``, ``triangles``, ``bounds``,
    ``areas``: the box around each space, ``boxes``: each space's boxes, ``points``: the centre
    of each space's largest box), for ``bench/regions.py``'s grid and space maps; scaled to
    metres (:func:`metres_per_unit`), boxes and all."""
    m = metres_per_unit(name)
    v = np.asarray(vertices, float) * m
    boxes = {k: [(lo * m, hi * m) for lo, hi in b] for k, b in load_boxes(name).items()}
    areas = {k: (np.min([lo for lo, _ in b], 0), np.max([hi for _, hi in b], 0)) for k, b in boxes.items()}
    largest = {k: max(b, key=lambda box: np.prod(box[1] - box[0])) for k, b in boxes.items()}
    return SimpleNamespace(name=name, vertices=v, triangles=np.asarray(triangles), areas=areas, boxes=boxes,
                           bounds=(v.min(axis=0), v.max(axis=0)),
                           points={k: (lo + hi) / 2 for k, (lo, hi) in largest.items()})


def paired_iou(labels: np.ndarray, space: np.ndarray, nspaces: int) -> float:
    """Mean IoU of the named spaces 1..nspaces against their regions, matched one to one.

    Parameters
    ----------
    labels : int array, the regions (0: scene or not modelled).
    space : int array of the same shape, the named space of each voxel (0: none).
    nspaces : int, the number of named spaces.

    Returns
    -------
    float in [0, 1]: 1 when every named space is one region that holds no other named space.

    Examples
    --------
    >>> import numpy as np
    >>> space = np.array([1, 1, 2, 2])
    >>> paired_iou(np.array([1, 1, 2, 2]), space, 2), paired_iou(np.array([1, 1, 1, 1]), space, 2)
    (1.0, 0.25)
    """
    lab = np.asarray(labels).reshape(-1).astype(np.int64)
    sp = np.asarray(space).reshape(-1).astype(np.int64)
    keep = (lab > 0) & (sp > 0)
    lab, sp = lab[keep], sp[keep]
    if nspaces == 0:
        return float("nan")
    regs, lab = np.unique(lab, return_inverse=True)
    joint = np.zeros((nspaces + 1, len(regs)), np.int64)
    np.add.at(joint, (sp, lab), 1)
    size_s, size_r = joint.sum(axis=1), joint.sum(axis=0)
    iou = joint / np.maximum(size_s[:, None] + size_r[None, :] - joint, 1)
    iou[0] = 0
    total, used_s, used_r = 0.0, set(), set()
    for flat in np.argsort(-iou, axis=None, kind="stable"):
        s, r = divmod(int(flat), len(regs))
        if iou[s, r] <= 0:
            break
        if s in used_s or r in used_r:
            continue
        used_s.add(s)
        used_r.add(r)
        total += iou[s, r]
    present = int((size_s[1:] > 0).sum())
    return float(total / present) if present else float("nan")
