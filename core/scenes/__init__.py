"""Scenes as plain arrays: the product's sample scenes (shipped); synthetic grids, an OBJ
reader, a family of interiors with openings at any angle and one of rooms with a table, for
tests and benchmarks (:mod:`.synthetic`, :mod:`.obj`, :mod:`.interiors`, :mod:`.nooks`, left
out of the extension).

Lamp-lit samples (:mod:`.samples`: the ajar door, the corridor, the church; :mod:`.house`, a
two-storey house of six rooms) and samples lit only by the sky through their openings
(:mod:`.daylit`), one registry: :func:`sample_scene`.
Every module here needs NumPy alone, so ``tools/make_sample_blends.py`` can load this package
by path inside a stock Blender.
"""

from . import daylit, house, samples
from .samples import SampleScene

SAMPLE_NAMES = samples.SAMPLE_NAMES + ("house",) + daylit.DAYLIT_NAMES
_BUILDERS = {**{n: samples.sample_scene for n in samples.SAMPLE_NAMES},
             "house": lambda _name, **params: house.house(**params),
             **{n: daylit.daylit_scene for n in daylit.DAYLIT_NAMES}}


def sample_scene(name: str, **params) -> SampleScene:
    """Build a sample scene by name (one of :data:`SAMPLE_NAMES`), with optional parameters."""
    if name not in _BUILDERS:
        raise ValueError(f"unknown sample scene {name!r}; choose one of {SAMPLE_NAMES}")
    return _BUILDERS[name](name, **params)


__all__ = ["SAMPLE_NAMES", "SampleScene", "sample_scene"]
