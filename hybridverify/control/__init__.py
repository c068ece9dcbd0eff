"""control layer of hybridverify: regulation (SMC autopilots), maneuvers and motion planning.

Maneuver layer (sections 5.2-5.8, 5.11-5.14): see :mod:`hybridverify.control.maneuver` for the
interface and :data:`MANEUVERS` for the registry a supervisor binds names through.
"""

from hybridverify.control.cross_track import (CrossTrackGains, FollowTrackManeuver,
                                              FollowTrackParams, cross_track_error,
                                              cross_track_heading_error, cross_track_rudder,
                                              cross_track_surface, yaw_model)
from hybridverify.control.dock import (DirectDockManeuver, DirectDockParams, DockedManeuver,
                                          DockedParams)
from hybridverify.control.escape import (AbortEscapeManeuver, AbortEscapeParams,
                                         MoveAwayManeuver, MoveAwayParams, escape_direction)
from hybridverify.control.los import (LOSManeuver, LOSParams, along_track_distance,
                                      los_heading, los_heading_error)
from hybridverify.control.maneuver import (Maneuver, ManeuverChain, ManeuverContext,
                                           ManeuverOutput, maneuver_controller,
                                           velocity_command)
from hybridverify.control.planning import (ConeProvider, MotionPlan, PlanParams, Waypoint,
                                           offset_compensation, plan_docking)
from hybridverify.control.registry import MANEUVERS, PARAMS, make_maneuver
from hybridverify.control.roundabout import (RoundaboutManeuver, RoundaboutParams, Zone,
                                             avoidance_bounds, classify_zone, dipole_gradient,
                                             geometric_gradient, zone_flags)

__all__ = [
    "Maneuver", "ManeuverContext", "ManeuverOutput", "ManeuverChain", "maneuver_controller",
    "velocity_command", "MANEUVERS", "PARAMS", "make_maneuver",
    "ConeProvider", "MotionPlan", "PlanParams", "Waypoint", "plan_docking",
    "offset_compensation",
    "LOSManeuver", "LOSParams", "los_heading", "los_heading_error", "along_track_distance",
    "FollowTrackManeuver", "FollowTrackParams", "CrossTrackGains", "yaw_model",
    "cross_track_error", "cross_track_heading_error", "cross_track_surface",
    "cross_track_rudder",
    "RoundaboutManeuver", "RoundaboutParams", "Zone", "classify_zone", "zone_flags",
    "avoidance_bounds", "geometric_gradient", "dipole_gradient",
    "MoveAwayManeuver", "MoveAwayParams", "AbortEscapeManeuver", "AbortEscapeParams",
    "escape_direction",
    "DirectDockManeuver", "DirectDockParams", "DockedManeuver", "DockedParams",
]
