"""The maneuver registry: names a supervisor data file can use, bound to validated factories.

``MANEUVERS[name](params)`` builds a fresh :class:`~hybridverify.control.maneuver.Maneuver`
from a mapping of parameters (a data file's table); unknown names, unknown parameters and bad
values raise :class:`~hybridverify.errors.InputError` with a hint.  The controllers design
themselves on the nominal LAUV unless a ``vehicle`` is given.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from hybridverify.control.cross_track import FollowTrackManeuver, FollowTrackParams
from hybridverify.control.dock import (DirectDockManeuver, DirectDockParams, DockedManeuver,
                                          DockedParams)
from hybridverify.control.escape import (AbortEscapeManeuver, AbortEscapeParams,
                                         MoveAwayManeuver, MoveAwayParams)
from hybridverify.control.los import LOSManeuver, LOSParams
from hybridverify.control.maneuver import Maneuver
from hybridverify.control.params import build_params, describe
from hybridverify.control.roundabout import RoundaboutManeuver, RoundaboutParams
from hybridverify.control.tube_policy import TubePolicyManeuver, TubePolicyParams
from hybridverify.errors import InputError, did_you_mean
from hybridverify.vehicles.lauv import LAUV

ManeuverFactory = Callable[..., Maneuver]

_TABLE: dict[str, tuple[type, type]] = {
    "los": (LOSManeuver, LOSParams),
    "follow_track": (FollowTrackManeuver, FollowTrackParams),
    "roundabout": (RoundaboutManeuver, RoundaboutParams),
    "move_away": (MoveAwayManeuver, MoveAwayParams),
    "abort_escape": (AbortEscapeManeuver, AbortEscapeParams),
    "direct_dock": (DirectDockManeuver, DirectDockParams),
    "docked": (DockedManeuver, DockedParams),
    "tube_policy": (TubePolicyManeuver, TubePolicyParams),
}

#: Parameter dataclass of each registered maneuver (for schema checks and docs).
PARAMS: dict[str, type] = {name: params for name, (_, params) in _TABLE.items()}


def _factory(name: str, cls: type, params_cls: type) -> ManeuverFactory:
    def make(params: Mapping[str, Any] | None = None, *, vehicle: LAUV | None = None
             ) -> Maneuver:
        return cls(build_params(params_cls, params, name), vehicle=vehicle)

    make.__name__ = f"make_{name}"
    make.__doc__ = f"A fresh `{name}` maneuver from its parameters (defaults: " \
                   f"{describe(params_cls)})."
    return make


MANEUVERS: dict[str, ManeuverFactory] = {
    name: _factory(name, cls, params) for name, (cls, params) in _TABLE.items()}


def make_maneuver(name: str, params: Mapping[str, Any] | None = None, *,
                  vehicle: LAUV | None = None) -> Maneuver:
    """``MANEUVERS[name](params)``, with an InputError naming the close match for a bad name."""
    if name not in MANEUVERS:
        raise InputError(f"unknown maneuver `{name}`",
                         hint=did_you_mean(name, MANEUVERS)
                         or "known maneuvers: " + ", ".join(sorted(MANEUVERS)))
    return MANEUVERS[name](params, vehicle=vehicle)
