"""Track: rail profiles and irregularities along the distance s, and line geometry.

The names below are imported from their modules on first use, so a command that needs one
module of the package (`railride curve`: `track.quasistatic`) does not pay for the others
(the irregularity synthesis, the line files, railML).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from railride.track.geometry import Line, arc, straight, transition
    from railride.track.irregularities import (
        Dip,
        Joint,
        MeasuredProfile,
        ProfileSum,
        synthesise,
    )
    from railride.track.linefile import read_line, resolve_line, shipped_lines, write_line
    from railride.track.profile import CosineBump, RailProfile, ZeroProfile
    from railride.track.railml import read_railml, write_railml2, write_railml3

_MODULES = {
    "geometry": ("Line", "arc", "straight", "transition"),
    "irregularities": ("Dip", "Joint", "MeasuredProfile", "ProfileSum", "synthesise"),
    "linefile": ("read_line", "resolve_line", "shipped_lines", "write_line"),
    "profile": ("CosineBump", "RailProfile", "ZeroProfile"),
    "railml": ("read_railml", "write_railml2", "write_railml3"),
}
_HOME = {name: module for module, names in _MODULES.items() for name in names}

__all__ = [
    "CosineBump",
    "Dip",
    "Joint",
    "Line",
    "MeasuredProfile",
    "ProfileSum",
    "RailProfile",
    "ZeroProfile",
    "arc",
    "read_line",
    "read_railml",
    "resolve_line",
    "shipped_lines",
    "straight",
    "synthesise",
    "transition",
    "write_line",
    "write_railml2",
    "write_railml3",
]


def __getattr__(name: str) -> Any:
    """A public name of the package, imported from its module on first use."""
    if name not in _HOME:
        raise AttributeError(f"module 'railride.track' has no attribute {name!r}")
    value = getattr(import_module(f"railride.track.{_HOME[name]}"), name)
    globals()[name] = value
    return value
