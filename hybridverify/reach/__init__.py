"""Reach layer: u-stable bridges (2.43)-(2.51) and the docking reach tube (5.1)-(5.10).

Public API:
    load_spec(path_or_name) -> ReachSpec        spec.py (TOML, validated)
    compute_tube(spec, cache=False) -> Tube     tube.py
    Tube.inside(state, t) -> (bool, margin)     certified inner approximation
    Tube.inside_many, Tube.policy, Tube.cone_heading, Tube.summary,
    Tube.ocp_boundary() -> OcpBoundary, Tube.certified_boundary(t) -> CertifiedBoundary,
    Tube.to_json / Tube.from_json               (Tube satisfies hybridverify.tube_view.TubeView)
    scalar_bridge, norm_bridge, Box, Ball       bridge.py, sets.py (section 2.3.2.4)
    adversarial_search                          validate.py (falsification, evidence only)
This layer imports only `vehicles` and the leaves (errors, data, tube_view), and numpy, scipy,
casadi.  The 6-DOF conformance measurement of a spec's [mismatch] flies the regulation layer,
so it lives in the check layer (hybridverify/check/conformance.py).
"""

from hybridverify.reach.bridge import (AffineScalarGame, Bridge, NormBridge, ScalarGame,
                                       norm_bridge, scalar_bridge)
from hybridverify.reach.sets import Ball, Box
from hybridverify.reach.reach_spec import (CurrentSpec, ModelSpec, ReachOptions, ReachSpec,
                                     TargetSpec, builtin_names, load_spec, parse_spec)
from hybridverify.reach.tube import Slice, Tube, compute_tube
from hybridverify.reach.validate import AdversarialReport, adversarial_search

__all__ = ["load_spec", "parse_spec", "builtin_names", "ReachSpec", "ModelSpec", "CurrentSpec",
           "TargetSpec", "ReachOptions", "compute_tube", "Tube", "Slice", "scalar_bridge",
           "norm_bridge", "AffineScalarGame", "ScalarGame", "Bridge", "NormBridge", "Box", "Ball",
           "adversarial_search", "AdversarialReport"]
