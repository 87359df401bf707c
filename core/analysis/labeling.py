"""Labelings of the empty space: LΩ (Definitions 5-6), region roots (8) and Lf (9)."""

from __future__ import annotations

from dataclasses import dataclass

import cc3d
import numpy as np


def components6(values: np.ndarray) -> np.ndarray:
    """6-connected components of voxels with equal non-zero ``values``, numbered 1..n in C order.

    0 is background. This is the multi-label connected-components labeling of
    connected-components-3d, which numbers components by their first voxel in raster
    (C) order for a C-contiguous input.
    """
    vals = np.ascontiguousarray(values)
    if vals.dtype == np.bool_:
        vals = vals.view(np.uint8)
    out = cc3d.connected_components(vals, connectivity=6, out_dtype=np.uint32)
    return out.view(np.int32)


def opening_labeling(opening: np.ndarray) -> np.ndarray:
    """LΩ, the opening labeling (Definitions 5 and 6).

    Each opening region is a maximal 6-connected set of empty voxels of equal opening.

    Parameters
    ----------
    opening : (nx, ny, nz) unsigned integer array
        Ω∞, 0 on S.

    Returns
    -------
    (nx, ny, nz) int32 array: 0 on S, 1..n on E, numbered by first voxel in C order.

    Examples
    --------
    >>> import numpy as np
    >>> om = np.array([[[2, 2, 1, 0, 1]]], np.uint8)
    >>> opening_labeling(om)
    array([[[1, 1, 2, 0, 3]]], dtype=int32)
    """
    return components6(opening)


def forest_roots(opening: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """Boolean mask of the roots of the opening forest in E: ``Ωf(x) = x`` exactly where
    ``Ω(x) = D(x)`` (Definition 7), leaving out S (where both are 0)."""
    return (opening == distance) & (distance > 0)


def region_roots(opening: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """Region roots (Definition 8): 6-connected sets of forest roots of equal opening.

    Returns an int32 array holding the region-root label (1..m, C order) on root voxels
    and 0 elsewhere.
    """
    return components6(np.where(roots, opening, 0))


def forest_region_roots(opening: np.ndarray, distance: np.ndarray):
    """``region_roots(opening, forest_roots(opening, distance))`` and its :func:`root_voxels`,
    without the two boolean grids and without a second scan of the roots.

    On S both maps are 0, so keeping Ω where ``Ω = D`` leaves S at 0 as the mask would.

    Returns
    -------
    (rr, roots_at) : the region roots (int32 grid) and one voxel of each, as
    :func:`root_voxels` gives them.
    """
    om, dm = opening.reshape(-1), distance.reshape(-1)
    # (one byte a value where the openings fit: half the grid, and cc3d is 20 % faster)
    small = om.dtype.itemsize > 1 and om.size and int(om.max()) <= np.iinfo(np.uint8).max
    vals = np.empty(om.size, np.uint8 if small else om.dtype)
    keep = np.empty(min(om.size, _TAKE), bool)
    at = []
    for lo in range(0, om.size, _TAKE):
        k, v = keep[:min(_TAKE, om.size - lo)], vals[lo:lo + _TAKE]
        np.equal(om[lo:lo + _TAKE], dm[lo:lo + _TAKE], out=k)
        np.multiply(om[lo:lo + _TAKE], k, out=v, casting="unsafe")
        np.not_equal(v, 0, out=k)
        if k.any():
            at.append(np.flatnonzero(k) + lo)
    rr = components6(vals.reshape(opening.shape))
    del vals
    at = np.concatenate(at) if at else np.empty(0, np.int64)
    return rr, _first_of_runs(rr.reshape(-1)[at], at)


def _first_of_runs(labs: np.ndarray, at: np.ndarray) -> np.ndarray:
    """:func:`root_voxels` from the labels ``labs`` of the root voxels ``at`` (C order)."""
    first = np.flatnonzero(np.diff(labs, prepend=0))  # one voxel of each run along a row
    labs, at = labs[first], at[first]
    out = np.full(int(labs.max()) + 1 if labs.size else 1, -1, np.int64)
    out[labs] = at
    return out


def root_voxels(roots_labels: np.ndarray) -> np.ndarray:
    """One voxel of each region root: ``(m + 1,)`` int64 flat C-order indices, ``m`` the
    largest label, -1 for a label that no voxel holds (always for 0).

    Every voxel of a region root has the same opening (Definition 8) and, in Lf, the same
    label, so one stands for all of them where a stage reads a root's opening or label. The
    voxel named is the first of one of the root's runs along rows.

    Examples
    --------
    >>> import numpy as np
    >>> root_voxels(np.array([[[0, 2, 2, 0, 1]]], np.int32)).tolist()
    [-1, 4, 1]
    """
    flat = roots_labels.reshape(-1)
    at = []
    for lo in range(0, flat.size, _CHUNK):
        part = flat[lo:lo + _CHUNK]
        if np.count_nonzero(part):  # a chunk without roots costs one fast scan
            at.append(np.flatnonzero(part != 0) + lo)
    at = np.concatenate(at) if at else np.empty(0, np.int64)
    return _first_of_runs(flat[at], at)


@dataclass(frozen=True)
class ForestLabeling:
    """The opening-forest labeling and what the connectivity rule changed.

    Attributes
    ----------
    labels : int32 array, 0 on S, 1..m on E; every region 6-connected.
    definition_labels : int32 array, Lf exactly as Definition 9 gives it (regions may be
        disconnected); None when made with ``keep_definition=False``.
    reassigned_voxels : int, voxels whose label the connectivity rule changed.
    detached_parts : int, 6-connected parts of Definition 9 regions that do not hold
        their region root.
    """

    labels: np.ndarray
    definition_labels: np.ndarray
    reassigned_voxels: int
    detached_parts: int


def forest_labeling(forest: np.ndarray, roots_labels: np.ndarray, solid: np.ndarray,
                    opening: np.ndarray, *, keep_definition: bool = True, roots_at=None) -> ForestLabeling:
    """Lf, the opening-forest labeling (Definition 9), made 6-connected.

    Every voxel takes the label of the region root that its forest tree hangs from.

    Parameters
    ----------
    forest, roots_labels, solid, opening : Ωf (flat parent indices), the region roots
        (:func:`region_roots`), S and Ω∞, all of one shape.
    keep_definition : bool
        False repairs Definition 9's labels in place and returns ``definition_labels=None``:
        one grid of int32 fewer (what :func:`core.analyze` does).
    roots_at : None or the :func:`root_voxels` of ``roots_labels``, if already known.

    Notes
    -----
    The paper states that each opening-forest region is connected. It is not always: a
    tree of a valid opening forest (Definition 7) can reach a voxel through a ball whose
    straight path back to the centre crosses voxels of other trees, and the tests find
    such cases on random grids and on the paper's own line scans. The product keeps the
    forest valid and repairs the labels with one rule: a 6-connected part of a region
    that does not contain the region's root ("detached part") joins the neighbouring
    region with which it shares the most 2-faces (ties: the region whose root has the
    larger opening, then the smaller label). A part whose neighbours are all detached
    parts waits until one of them has joined a region; then only the faces to settled
    neighbours count. The number of voxels relabelled is reported.
    """
    flat_roots = roots_labels.reshape(-1)
    parent = forest.reshape(-1)
    # One step settles roots, scene voxels (their own parents) and children of roots; by
    # chunks, so that the int32 parents are not cast to one int64 grid of indices.
    # (mode="clip": a forest's parents are indices of the grid, and "raise" buffers ``out``)
    definition = np.empty(parent.size, flat_roots.dtype)
    for lo in range(0, parent.size, _TAKE):
        np.take(flat_roots, parent[lo:lo + _TAKE], out=definition[lo:lo + _TAKE], mode="clip")
    # The rest follow their chains, in chunks of voxels so that the bookkeeping stays
    # small whatever share of the space is deep (over a third on real scenes).
    top = int(opening.max()) + 1  # a chain is at most that long
    solid_flat = solid.reshape(-1)
    # (One thread: temporaries freed in a worker thread's heap stay resident, and this
    # part takes a few percent of the analysis.)
    for lo in range(0, definition.size, _CHUNK):
        _follow_chains(definition, parent, solid_flat, slice(lo, lo + _CHUNK), top)
    definition = definition.reshape(forest.shape)
    if roots_at is None:
        roots_at = root_voxels(roots_labels)
    labels, moved, parts = _connect(definition, roots_at, opening, keep_definition)
    return ForestLabeling(labels=labels, definition_labels=definition if keep_definition else None,
                          reassigned_voxels=moved, detached_parts=parts)


_CHUNK = 1 << 18  # voxels whose chains are followed at once: temporaries of a few MB
_TAKE = 1 << 16  # voxels of one lookup: its int64 cast of the indices stays in the cache


def _follow_chains(definition, parent, solid_flat, s: slice, top: int) -> None:
    """Definition 9 on the voxels ``s`` not settled in one step: follow each parent chain
    to a settled voxel (a root, a child of a root, or a voxel whose chain was followed
    before) and write its label into ``definition`` (labels > 0)."""
    mine, scene = definition[s], solid_flat[s]
    deep = np.greater(mine == 0, scene)  # unsettled and empty
    if np.count_nonzero(deep) > mine.size >> 3:
        # Many deep voxels (a third of E on real scenes): a second step for the whole chunk
        # at once, faster than by their indices. It reads the parents' labels, settled in one
        # step or in an earlier chunk, or 0; where both are set they are one tree's label.
        np.maximum(mine, np.take(definition, parent[s], mode="clip"), out=mine)
        deep = np.greater(mine == 0, scene)
    deep = np.flatnonzero(deep)
    if not deep.size:
        return
    deep = (deep + s.start).astype(parent.dtype)
    cur = parent[deep]
    for _ in range(top):
        lab = definition[cur]
        settled = lab != 0
        definition[deep[settled]] = lab[settled]
        if settled.all():
            return
        keep = ~settled
        deep, cur = deep[keep], parent[cur[keep]]
    raise ValueError("forest is not an opening forest: some parent chains do not reach a root")


def _connect(labels: np.ndarray, roots_at: np.ndarray, opening: np.ndarray, copy: bool):
    """Merge detached parts of regions into neighbours; see :func:`forest_labeling`.

    ``roots_at`` (:func:`root_voxels`): each region root lies, whole, in the 6-connected
    part of its region that holds it, and all its voxels share one opening.
    """
    comp, ncomp = cc3d.connected_components(np.ascontiguousarray(labels), connectivity=6,
                                            out_dtype=np.uint32, return_N=True)
    comp = comp.view(np.int32)
    nlab = len(roots_at) - 1  # the largest root label is the largest label of Lf
    if ncomp == nlab:
        return labels, 0, 0
    held = np.flatnonzero(roots_at >= 0)
    # The label of each anchored component (the one holding a region root), from its root.
    comp_label = np.zeros(ncomp + 1, np.int64)
    cf = comp.reshape(-1)
    comp_label[cf[roots_at[held]]] = held
    detached = comp_label == 0
    detached[0] = False
    moved_at = _voxels_of(detached, cf)  # the voxels of detached parts (few)
    parts = int(detached.sum())
    moved = int(moved_at.size)
    # Root opening of each label, for tie-breaking.
    root_open = np.zeros(nlab + 1, np.int64)
    root_open[held] = opening.reshape(-1)[roots_at[held]]
    src, dst = _faces_of(cf, comp.shape, moved_at)  # (detached part, neighbour component) per face
    target = np.arange(ncomp + 1)
    settled = ~detached
    while True:
        pending = detached & ~settled
        if not pending.any():
            break
        ok = pending[src] & settled[dst]
        if not ok.any():  # cannot happen: every empty component holds a region root
            raise RuntimeError("detached region parts with no settled neighbour")
        s = src[ok]
        home = _resolve(target, dst[ok])  # the anchored component each face leads to
        key, faces = np.unique(s * (ncomp + 1) + home, return_counts=True)
        s, home = key // (ncomp + 1), key % (ncomp + 1)
        lab = comp_label[home]
        # most shared faces, then the larger root opening, then the smaller label
        order = np.lexsort((lab, -root_open[lab], -faces, s))
        s, home = s[order], home[order]
        first = np.ones(s.size, bool)
        first[1:] = s[1:] != s[:-1]
        target[s[first]] = home[first]
        settled[s[first]] = True
    final = comp_label[_resolve(target, np.arange(ncomp + 1))]
    moved_to = final[cf[moved_at]]
    del comp, cf  # before the copy: the peak of the whole analysis can be here
    out = labels.copy() if copy else labels
    out.reshape(-1)[moved_at] = moved_to
    return out, moved, parts


def _voxels_of(mask: np.ndarray, comp_flat: np.ndarray) -> np.ndarray:
    """Flat indices, ascending, of the voxels whose component ``c`` has ``mask[c]``; by chunks
    (no int64 copy of the grid)."""
    out = []
    for lo in range(0, comp_flat.size, _TAKE):
        hit = np.flatnonzero(np.take(mask, comp_flat[lo:lo + _TAKE], mode="clip"))
        if hit.size:
            out.append(hit + lo)
    return np.concatenate(out) if out else np.empty(0, np.int64)


def _faces_of(cf: np.ndarray, shape, at: np.ndarray):
    """Component pairs ``(cf[v], cf[u])`` over the 2-faces between each voxel ``v`` of ``at``
    and its 6-neighbours ``u`` in another component of E (cf = 0 on S); int64 arrays.

    A face between two voxels of ``at`` gives a pair in each direction.
    """
    coords = np.unravel_index(at, shape)
    strides = (shape[1] * shape[2], shape[2], 1)
    src, dst = [], []
    for axis in range(3):
        for step in (-1, 1):
            c = coords[axis] + step
            ok = (c >= 0) & (c < shape[axis])
            v = at[ok]
            u = v + step * strides[axis]
            a, b = cf[v], cf[u]
            keep = (a != b) & (b > 0)
            src.append(a[keep])
            dst.append(b[keep])
    return np.concatenate(src).astype(np.int64), np.concatenate(dst).astype(np.int64)


def _resolve(target: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Follow merge targets to an anchored component."""
    c = np.asarray(c)
    while True:
        nxt = target[c]
        if np.array_equal(nxt, c):
            return c
        c = nxt
