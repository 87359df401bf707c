"""Routes through the region graph: which portals lead from a region towards a target.

Two measures of "shortest": the fewest portals crossed (:func:`route`, :func:`route_portals`),
or the shortest world path origin -> portal centroids -> target
(:func:`geometric_route_portals`), which is what a ray that must reach a room needs.
"""

from __future__ import annotations

import heapq
from collections import deque

import numpy as np


def _unreachable(start, goal):
    return ValueError(f"the target's region {goal} cannot be reached from the origin's region {start} "
                      "through portals: the passage between them may have closed at this voxel size (a gap "
                      "needs at least 2 voxels); try a finer grid (core.check_passage suggests a resolution)")


def portal_faces_world(portal, grid):
    """World geometry of a portal's faces on ``grid`` (a :class:`core.VoxelGrid`): centres
    (k, 3), axis (k,) and each face's area (k,)."""
    f = np.asarray(portal.faces, np.int64)
    axis = f[:, 3]
    centres = grid.origin + (f[:, :3] + 0.5) * grid.voxel_size
    centres[np.arange(len(f)), axis] += 0.5 * grid.voxel_size
    return centres, axis, np.full(len(f), grid.voxel_size ** 2)


def portal_centroid(portal, grid) -> np.ndarray:
    """Area-weighted world centroid of a portal."""
    c, _, a = portal_faces_world(portal, grid)
    return (c * a[:, None]).sum(0) / a.sum()


def portals_of(result, label: int) -> np.ndarray:
    """Indices in ``result.portals`` of the portals bounding region ``label``."""
    return np.array([i for i, p in enumerate(result.portals) if label in p.regions], np.int64)


def route(result, start: int, goal: int) -> list:
    """Shortest route (fewest portals) from region ``start`` to ``goal`` in the region graph."""
    prev = {start: None}
    q = deque([start])
    while q:
        r = q.popleft()
        if r == goal:
            break
        for nb in result.regions[r - 1].neighbours:
            if nb not in prev:
                prev[nb] = r
                q.append(nb)
    if goal not in prev:
        raise ValueError(f"region {goal} cannot be reached from region {start} through portals")
    out, r = [], goal
    while r is not None:
        out.append(r)
        r = prev[r]
    return out[::-1]


def _first_hops(result, start: int, goal: int) -> list:
    """All neighbours of ``start`` that begin a shortest route to ``goal``."""
    dist = {goal: 0}
    q = deque([goal])
    while q:
        r = q.popleft()
        for nb in result.regions[r - 1].neighbours:
            if nb not in dist:
                dist[nb] = dist[r] + 1
                q.append(nb)
    if start not in dist:
        raise _unreachable(start, goal)
    return [nb for nb in result.regions[start - 1].neighbours if dist.get(nb) == dist[start] - 1]


def route_portals(result, start, goal, hop):
    """Portals of the ``hop``-th step of every shortest route from ``start`` to ``goal``."""
    if hop < 1:
        raise ValueError(f"hop must be 1 or more; got {hop}")
    frontier = {start}
    for _ in range(hop):
        nxt = {}
        for r in frontier:
            if r == goal:
                continue
            for h in _first_hops(result, r, goal):
                nxt.setdefault(r, set()).add(h)
        if not nxt:
            break
        pairs = {(min(a, b), max(a, b)) for a, hs in nxt.items() for b in hs}
        frontier = {b for hs in nxt.values() for b in hs}
    index = {p.regions: i for i, p in enumerate(result.portals)}
    return np.array(sorted(index[p] for p in pairs), np.int64)


def geometric_route_portals(result, origin, target, start, goal, hop, slack=0.15):
    """Portals of the ``hop``-th step of the geometrically shortest routes origin -> target.

    A route is a chain of portals, each entered from the region the previous one led into; its
    length is origin -> first portal centroid -> ... -> last portal centroid -> target, in world
    units. Every first portal whose best route is within ``(1 + slack)`` of the shortest is kept
    (so two column gaps of the same length both count), and the ``hop``-th portal of each.
    """
    cent = np.array([portal_centroid(p, result.grid) for p in result.portals])
    by_region = {}
    for i, p in enumerate(result.portals):
        for r in p.regions:
            by_region.setdefault(r, []).append(i)
    o, t = np.asarray(origin, float), np.asarray(target, float)
    heap = []
    for i in by_region.get(start, []):
        nxt = result.portals[i].regions[0] + result.portals[i].regions[1] - start
        heapq.heappush(heap, (float(np.linalg.norm(cent[i] - o)), (i,), nxt))
    best_state, best_first = {}, {}
    while heap:
        d, path, region = heapq.heappop(heap)
        key = (path[-1], region)
        if key in best_state:
            continue
        best_state[key] = d
        if region == goal:
            total = d + float(np.linalg.norm(cent[path[-1]] - t))
            if path[0] not in best_first or total < best_first[path[0]][0]:
                best_first[path[0]] = (total, path)
            continue
        for j in by_region.get(region, []):
            if j == path[-1]:
                continue
            nr = result.portals[j].regions[0] + result.portals[j].regions[1] - region
            if (j, nr) not in best_state:
                heapq.heappush(heap, (d + float(np.linalg.norm(cent[j] - cent[path[-1]])), path + (j,), nr))
    if not best_first:
        raise _unreachable(start, goal)
    shortest = min(v[0] for v in best_first.values())
    paths = [v[1] for v in best_first.values() if v[0] <= (1 + slack) * shortest]
    return np.array(sorted({p[min(hop, len(p)) - 1] for p in paths}), np.int64)
