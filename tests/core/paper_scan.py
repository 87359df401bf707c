"""The paper's Algorithms 1 and 2, translated line for line (tiny grids only).

Clarity over speed: this is the reference that tests/core/test_paper_claims.py holds
the paper's claims against. Grid axes (i, j, k) are the array axes (0, 1, 2), i.e. the
paper's (w, h, d); the forest holds flat C-order indices of the parent (centre) voxel.
"""

from __future__ import annotations

from collections import deque

import numpy as np


def dilate_line(R: list, C: list) -> None:
    """Algorithm 2: dilate a line of N maximal balls given by radius R and centre C, in place."""
    N = len(R)
    maxball_queue = deque()
    for i in range(N):
        current_ball = {"index": i, "radius": R[i], "center": C[i], "end": i + R[i]}
        if current_ball["radius"] == 0:
            maxball_queue = deque()
        elif maxball_queue and i == maxball_queue[0]["end"]:
            maxball_queue.popleft()
        if not maxball_queue:
            maxball_queue.append(current_ball)
        else:
            if current_ball["radius"] >= maxball_queue[0]["radius"]:
                maxball_queue = deque()
                maxball_queue.append(current_ball)
            else:
                while current_ball["radius"] >= maxball_queue[-1]["radius"]:
                    maxball_queue.pop()
                if maxball_queue[-1]["end"] < current_ball["end"]:
                    maxball_queue.append(current_ball)
        R[i] = maxball_queue[0]["radius"]
        C[i] = maxball_queue[0]["center"]


def _scan(omega: np.ndarray, forest: np.ndarray, line: tuple) -> None:
    """dilateLine on one line of the grid, forward then backward (the paper's two calls)."""
    for idx in (line, line[::-1]):
        R = [int(omega[v]) for v in idx]
        C = [int(forest[v]) for v in idx]
        dilate_line(R, C)
        for v, r, c in zip(idx, R, C):
            omega[v] = r
            forest[v] = c


def paper_opening_forest(distance: np.ndarray):
    """Algorithm 1: the opening map and the opening forest from the distance map D∞.

    Returns ``(opening, forest)``: int64 arrays of ``distance.shape``; ``forest`` holds
    the flat C-order index of each voxel's parent (its own index on roots).
    """
    w, h, d = distance.shape
    omega = np.array(distance, dtype=np.int64)
    forest = np.arange(omega.size, dtype=np.int64).reshape(omega.shape)  # Ωf(i, j, k) <- (i, j, k)
    for j in range(h):
        for k in range(d):
            _scan(omega, forest, tuple((i, j, k) for i in range(w)))
    for i in range(w):
        for k in range(d):
            _scan(omega, forest, tuple((i, j, k) for j in range(h)))
    for i in range(w):
        for j in range(h):
            _scan(omega, forest, tuple((i, j, k) for k in range(d)))
    return omega, forest
