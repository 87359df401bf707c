"""Every setting a user sets, declared once: its label, its help, its range and its choices.

:class:`core.Settings` checks its values against these ranges; the add-on's panel properties
(``openportals_addon.properties``) and the command line's arguments (``openportals_addon.cli``)
are made from the same declarations, so that the tooltip, ``--help`` and the error a bad value
gets say the same thing.

Examples
--------
>>> OPTIONS["resolution"].range_text()
'1 to 32767'
>>> OPTIONS["labeling"].values()
('forest', 'opening', 'watershed')
"""

from __future__ import annotations

from dataclasses import dataclass

from .analysis.hierarchy import DEFAULT_MERGE
from .voxels.voxelize import MAX_RESOLUTION


@dataclass(frozen=True)
class Option:
    """One setting.

    Attributes
    ----------
    name : the :class:`core.Settings` field (or the panel's property) it sets.
    label : its name on the panel.
    help : one sentence, for the tooltip and ``--help``.
    default : the panel's default (the library's is :class:`core.Settings`' own).
    minimum, maximum : the range (None: unbounded); ``exclusive`` makes the minimum a bound that
        the value must exceed (a length > 0).
    soft_maximum : the panel slider's end.
    choices : ``(value, label, help)`` of each choice, for an enumeration.
    """

    name: str
    label: str
    help: str
    default: object = None
    minimum: float | None = None
    maximum: float | None = None
    exclusive: bool = False
    soft_maximum: float | None = None
    choices: tuple = ()

    def values(self) -> tuple:
        """The choices' values (lower case, as :class:`core.Settings` takes them)."""
        return tuple(c[0] for c in self.choices)

    def range_text(self) -> str:
        """The range in words, as the messages and ``--help`` give it."""
        if self.choices:
            return "one of " + ", ".join(self.values())
        if self.exclusive:
            return f"> {self.minimum:g}"
        if self.maximum is None:
            return f">= {self.minimum:g}"
        return f"{self.minimum:g} to {self.maximum:g}"

    def cli_help(self) -> str:
        """The help of the command line's argument: the sentence and the range."""
        return f"{self.help[0].lower()}{self.help[1:]} ({self.range_text()})"


_DECLARED = (
    Option("resolution", "Resolution", "Voxels along the longest side of the bounds", default=128, minimum=1,
           maximum=MAX_RESOLUTION, soft_maximum=512),
    Option("voxel_size", "Voxel Size", "Side of one voxel, in scene units", default=0.1, minimum=0.0,
           exclusive=True),
    Option("narrowest_opening", "Narrowest Opening",
           "Width of the narrowest door, gap or window that must stay open: the resolution is the one that puts "
           "three voxels across it, within the memory budget", default=0.3, minimum=0.0, exclusive=True),
    Option("budget_mb", "Memory Budget (MB)", "Refuse grids whose estimated peak memory exceeds this many MB",
           default=2048.0, minimum=0.0, exclusive=True),
    Option("threads", "Threads", "Cores for the analysis (0: every core); large grids then sweep in worker "
           "processes. The result is the same for any count", default=0, minimum=0, maximum=256),
    Option("border", "Border", "What lies outside the grid", default="empty",
           choices=(("empty", "Empty", "Outside the grid is empty space (the paper's convention)"),
                    ("solid", "Solid", "Outside the grid is scene: closes open scenes"))),
    Option("labeling", "Labeling", "How the paper's regions are grown", default="forest",
           choices=(("forest", "Opening Forest", "Regions grown from the opening forest (Definition 9)"),
                    ("opening", "Opening", "Regions of constant opening (Definition 6)"),
                    ("watershed", "Watershed", "The opening map flooded from the region roots (the paper's "
                     "future work)"))),
    Option("merge", "Merge", "Merge the paper's regions into the spaces a person would name: two regions join "
           "when the widest ball passing between them is more than (1 - Merge) times the larger one's and the "
           "opening covers more than (1 - Merge) of the wall between them (0: the paper's regions)",
           default=DEFAULT_MERGE, minimum=0.0, maximum=1.0),
    Option("fill", "Fill Solids", "Treat meshes as closed solids: their inside is scene too", default=False),
)

#: Every declared setting by name.
OPTIONS = {o.name: o for o in _DECLARED}
