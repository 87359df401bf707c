"""Scenes as plain arrays: the product's sample scenes (shipped); synthetic grids and an OBJ
reader for tests and benchmarks (:mod:`.synthetic`, :mod:`.obj`, left out of the extension)."""

from .samples import SAMPLE_NAMES, SampleScene, sample_scene

__all__ = ["SAMPLE_NAMES", "SampleScene", "sample_scene"]
