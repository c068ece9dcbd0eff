"""What a tube claim may say it rests on: the checker's own text of the assumptions and of the
disturbance sources, derived from the spec's terms, compared word for word with the document's.

Syntax:   problems = statement_problems(data)
Why (docs/certificates.md, "reach_tube", "assumptions"): verify prints a verified claim's
statement, so a document saying more than was checked ("the 6-DOF LAUV under the hold") must
not verify.  The text states the control timing (continuous, or sampled every h s and held,
with the sample time and Delta: PROVED on every box), the current (PROVED), the mismatch
(MEASURED, not proved, with its bounds and how they were obtained) or "not covered: the 6-DOF
vehicle".  The issuer (certificates/tube_claims.py) writes the same words; a change there that
the checker is not told of makes verify fail, never pass.
"""

from __future__ import annotations

import math

FAMILY = "chain feedback linearization (docs/reach.md)"
HEADING_IS = "evidence (optimal-control boundary fit)"
BASE_ASSUMPTIONS = (
    "reduced model (5.5)-(5.8): planar, sway neglected, constant surge U, the yaw-rate model "
    "(5.8) of the vehicle parameters",
    "perfect measurement of (x, y, psi, r)",
    "the rest-to-rest references are the exact polynomials; the flown float coefficients "
    "differ by rounding only",
)


def expected_assumptions(spec: dict) -> list[str]:
    """The assumptions a claim of this spec rests on (the module docstring)."""
    out = list(BASE_ASSUMPTIONS)
    hold, mm = spec.get("hold"), spec.get("mismatch")
    if hold:
        h, step = float(hold["period"]), math.degrees(float(hold["rudder_step"]))
        out.append(f"the strategy is sampled every {h:g} s and held (zero-order "
                   f"hold): sample time {h:g} s; the held rudder differs from the "
                   f"law by at most {step:g} deg, PROVED on every "
                   "node box, and enters (5.8) as the hold term on the last chain channel")
    else:
        out.append("the strategy is applied in continuous time (no [hold]: the zero-order hold "
                   "of the control period is not covered)")
    out.append("PROVED: the current's deviation from the case's nominal current stays in the "
               "stated box (any measurable history)")
    if mm:
        out.append(f"MEASURED, not proved: the vehicle's residual against (5.5)-(5.8) is within "
                   f"x {mm['x']:g} m/s, y {mm['y']:g} m/s, yaw {mm['yaw']:g} rad/s^2 per channel "
                   f"(conformance test, hybridverify/check/conformance.py: "
                   f"{mm['measured_by'] or 'not stated'}; safety factor "
                   f"{mm['safety_factor']:g}); the tube is proved given these bounds")
    else:
        out.append("not covered: the 6-DOF vehicle (no [mismatch]: the vehicle is taken to be "
                   "the reduced model)")
    return out


def expected_sources(spec: dict) -> dict[str, str]:
    """Where each disturbance bound comes from (``disturbances.sources``)."""
    hold, mm = spec.get("hold"), spec.get("mismatch")
    out = {"current": "spec [current] bound: PROVED for every current history in the box"}
    if mm:
        out["mismatch"] = (f"spec [mismatch] (x, y, yaw): MEASURED, not proved, by a "
                           f"conformance test (hybridverify/check/conformance.py; "
                           f"measured_by: {mm['measured_by'] or 'not stated'}; safety factor "
                           f"{mm['safety_factor']:g})")
    else:
        out["mismatch"] = "none declared (no [mismatch]): the pure reduced model"
    if hold:
        out["hold"] = (f"spec [hold]: sample time {float(hold['period']):g} s, rudder step Delta "
                       f"{math.degrees(float(hold['rudder_step'])):g} deg, PROVED on every node "
                       "box by the rudder-rate bound (docs/reach.md; membership.py step 6)")
    else:
        out["hold"] = "none declared (no [hold]): continuous-time law"
    return out


def statement_problems(data: dict) -> list[str]:
    """The document's statement fields against the checker's own."""
    out = []
    spec = data["spec"]
    if data.get("assumptions") != expected_assumptions(spec):
        out.append("the claim's assumptions are not the ones its terms were checked under "
                   f"(expected: {expected_assumptions(spec)!r})")
    if (data.get("disturbances") or {}).get("sources") != expected_sources(spec):
        out.append("the disturbance sources are not the ones the spec's terms have")
    if (data.get("strategy") or {}).get("family") != FAMILY:
        out.append(f"the strategy family is not the checked one ({FAMILY!r})")
    if (data.get("cone") or {}).get("heading_is") != HEADING_IS:
        out.append(f"the cone heading must be stated as {HEADING_IS!r}")
    return out
