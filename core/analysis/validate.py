"""Checks shared by the analysis stages: the border convention and the distance dtype."""

from __future__ import annotations

import numpy as np

BORDERS = ("empty", "solid")


def check_border(border: str) -> str:
    if border not in BORDERS:
        raise ValueError(f"border must be one of {BORDERS}; got {border!r}")
    return border


def distance_dtype(shape) -> np.dtype:
    """Smallest unsigned dtype that holds any distance on this grid plus headroom for +1."""
    top = max(shape) + 2
    for dt in (np.uint8, np.uint16, np.uint32):
        if top <= np.iinfo(dt).max:
            return np.dtype(dt)
    raise ValueError(f"grid of shape {shape} is too large")
