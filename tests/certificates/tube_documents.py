"""A small docking reach spec issued as a certificate with one tube claim, and what a forger
does to such a document: the shared set-up of the tube-claim tests (test_tube_claims.py,
test_tube_claim_terms.py, test_tube_claim_forgeries.py).  Imported by name, like the other
helper modules of the tests (pytest puts this directory on the path)."""

from __future__ import annotations

import hashlib
from pathlib import Path

from hybridverify.certificates.checker import verify_document
from hybridverify.certificates.document import build_certificate, canonical_bytes, document_hash
from hybridverify.certificates.tube_claims import tube_claim
from hybridverify.reach import compute_tube, load_spec

#: no heading_limit_deg, slice_psi, slice_r, rudder_limit_deg: the format's defaults
SMALL_SPEC = """name = "{name}"
[model]
dynamics = "lauv-yaw"
surge = 1.0
rov_surge = 0.3
[current]
nominal = [0.0, {vcy}]
bound = [0.1, 0.1]
[target]
k = 0.3
radius = 0.5
[horizon]
T = 5.0
semantics = "by"
{extra}
[options]
step = 0.1
strategy_poles = [-0.5, -0.8, -1.2]
transfer_times = [3.0, 5.0]
slice_times = [-5.0, -2.0, 0.0]
slice_grid = [25, 25]
ocp = false
"""


def issue_small(d: Path, name: str, claim_id: str, *, vcy: float = 0.1, extra: str = ""):
    """Write the small spec (with ``extra`` tables) to ``d/name.toml`` and issue it: the
    spec's path, its tube and the certificate holding the one claim ``claim_id``."""
    path = d / f"{name}.toml"
    path.write_text(SMALL_SPEC.format(name=name, vcy=vcy, extra=extra))
    tube = compute_tube(load_spec(path))
    doc = build_certificate([tube_claim(tube, claim_id)], reach_spec=path, relative_to=d)
    return path, tube, doc


def verify_items(doc: dict, d: Path):
    """The checker's report on ``doc`` and its items by id."""
    report = verify_document(doc, base_dirs=[d])
    return report, {i.id: i for i in report.items}


def reseal(doc: dict, path: Path | None = None, text: str | None = None) -> dict:
    """Recompute every hash a forger can: the claim's spec, the reach-spec file's (when
    ``text`` rewrites it at ``path``) and the document's."""
    data = doc["claims"][0]["data"]
    data["spec_sha256"] = hashlib.sha256(canonical_bytes(data["spec"])).hexdigest()
    if text is not None:
        path.write_text(text)
        doc["inputs"]["reach_spec"]["sha256"] = hashlib.sha256(path.read_bytes()).hexdigest()
    doc["sha256"] = document_hash(doc)
    return doc


def failing_item(doc: dict, d: Path, claim_id: str):
    """The claim's item of a forged document: the hashes check, the claim does not."""
    _, items = verify_items(doc, d)
    assert items["sha256"].ok          # the forger recomputed the hash
    assert not items[claim_id].ok, "the forgery verifies"
    return items[claim_id]


#: an automaton file's cases as the certificate layer reads them (the tube keys of each case)
CASES_TOML = """name = "tied"
{cases}"""
CASE_TOML = """
[[case]]
number = {number}
data = {{ final_surge = 1.0, rov_surge = 0.3, current = [0.0, {vcy}, 0.0] }}
"""


def issue_for_cases(d: Path, currents: dict[int, float]):
    """An automaton file with one case per ``currents`` entry (number -> cross current vcy),
    the small spec's tube of each case (its nominal current, ROV surge and surge U =
    sqrt(final_surge^2 + vcy^2) of check/tubes.py) and the certificate holding the tube claims
    with a property ``tube.case<number>`` each, as the check pipeline names them."""
    import math
    automaton = d / "tied.toml"
    automaton.write_text(CASES_TOML.format(cases="".join(
        CASE_TOML.format(number=n, vcy=v) for n, v in currents.items())))
    spec_path = d / "docking_small.toml"
    spec_path.write_text(SMALL_SPEC.format(name="docking_small", vcy=0.0, extra=""))
    claims, properties = [], {}
    for n, vcy in currents.items():
        spec = load_spec(spec_path).with_overrides(current_nominal=(0.0, vcy), rov_surge=0.3,
                                                   surge=math.hypot(1.0, vcy))
        tube = compute_tube(spec)
        cid = f"tube.{spec.digest()[:12]}"
        if cid not in {c.id for c in claims}:
            claims.append(tube_claim(tube, cid))
        properties[f"tube.case{n}"] = [cid]
    doc = build_certificate(claims, properties=properties, automaton=automaton,
                            reach_spec=spec_path, relative_to=d)
    return doc, automaton
