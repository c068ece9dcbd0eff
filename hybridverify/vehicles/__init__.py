"""Vehicle models: the LAUV and the ROV (chapter 4), kinematics, and the decoupled subsystems.

This layer knows nothing of control, automata or reach sets.
"""

from hybridverify.vehicles.kinematics import J, J1, J2, from_rov_frame, to_rov_frame, wrap_angle
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.linear import (LinearSubsystem, SwayYawRows, diving_subsystem,
                                          lateral_zeros, pivot_length, speed_subsystem,
                                          steering_rate_model, steering_subsystem, sway_yaw_rows)
from hybridverify.vehicles.rov import ROV

__all__ = ["LAUV", "ROV", "J", "J1", "J2", "to_rov_frame", "from_rov_frame", "wrap_angle",
           "LinearSubsystem", "speed_subsystem", "steering_subsystem", "diving_subsystem",
           "steering_rate_model", "SwayYawRows", "sway_yaw_rows", "pivot_length", "lateral_zeros"]
