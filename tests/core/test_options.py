"""core.options: each setting declared once, and core.Settings holds to the declared ranges."""

import math

import pytest

import core
from core.options import OPTIONS, Option

NUMERIC = {"resolution": "resolution", "voxel_size": "voxel_size", "narrowest_opening": "narrowest_opening",
           "merge": "merge"}


@pytest.mark.parametrize("name", sorted(NUMERIC))
def test_settings_take_the_declared_ends_and_refuse_past_them(name):
    o = OPTIONS[name]
    field = NUMERIC[name]
    kw = {"voxel_size": None} if field == "resolution" else {}
    if not o.exclusive:
        core.Settings(**{field: o.minimum}, **kw)  # an end of the range is in it
    below = o.minimum if o.exclusive else (o.minimum - (1 if isinstance(o.minimum, int) else 1e-9))
    with pytest.raises(ValueError):
        core.Settings(**{field: below}, **kw)
    if o.maximum is not None:
        core.Settings(**{field: o.maximum}, **kw)
        above = o.maximum + (1 if isinstance(o.maximum, int) else 1e-9)
        with pytest.raises(ValueError):
            core.Settings(**{field: above}, **kw)


@pytest.mark.parametrize("name", ["border", "labeling"])
def test_settings_take_every_declared_choice_and_nothing_else(name):
    for value in OPTIONS[name].values():
        assert getattr(core.Settings(**{name: value}), name) == value
    with pytest.raises(ValueError):
        core.Settings(**{name: "something-else"})


def test_the_library_defaults_are_the_declared_ones():
    s = core.Settings()
    assert s.resolution == OPTIONS["resolution"].default
    assert math.isclose(s.merge, OPTIONS["merge"].default) and s.merge == core.DEFAULT_MERGE
    assert s.border == OPTIONS["border"].default and s.labeling == OPTIONS["labeling"].default
    assert s.fill is OPTIONS["fill"].default


def test_range_text_and_cli_help():
    assert Option("x", "X", "A length", minimum=0.0, exclusive=True).range_text() == "> 0"
    assert Option("x", "X", "Cores", minimum=0).range_text() == ">= 0"
    assert OPTIONS["merge"].cli_help().startswith("merge the paper's regions") and "(0 to 1)" in OPTIONS["merge"].cli_help()
    assert OPTIONS["border"].range_text() == "one of empty, solid"
