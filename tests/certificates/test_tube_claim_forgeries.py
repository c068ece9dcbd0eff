"""Forged tube claims an independent review found verify accepted (issue 13 item 1,
review of the tube checker): each is re-issued the way the issuer would (its cells re-derived by
the checker's own code, so no cell margin is wrong for the forged numbers) and every hash is
recomputed, so only the checker's range, default and statement checks can catch it.
"""

from __future__ import annotations

import copy
import hashlib
import math
import tomllib

import pytest

from hybridverify.certificates.checker import verify_document
from hybridverify.certificates.checker.tube_claims import (cell_rows, cells_axis_heading,
                                                           derive_cell_margins)
from hybridverify.certificates.checker.tube_spec import full_spec_problems, range_problems
from hybridverify.certificates.document import canonical_bytes, document_hash
from hybridverify.vehicles import LAUV
from tube_documents import SMALL_SPEC, failing_item, issue_small

# no heading_limit_deg, slice_psi, slice_r, rudder_limit_deg: the format's defaults
SPEC = SMALL_SPEC.format(name="docking_small", vcy=0.1, extra="")


@pytest.fixture(scope="module")
def issued(tmp_path_factory):
    d = tmp_path_factory.mktemp("forge")
    return issue_small(d, "docking_small", "tube.small")[2], d


def _reissue(doc: dict, tamper, extra_cells=()) -> dict:
    """The claim tampered, its cells re-derived by the checker's own code (as a forger would),
    every hash recomputed."""
    doc = copy.deepcopy(doc)
    claim = doc["claims"][0]
    data = claim["data"]
    tamper(data)
    data["spec_sha256"] = hashlib.sha256(canonical_bytes(data["spec"])).hexdigest()
    sl = data["slices"]
    unit = sl["margin_unit"]
    entries = [(-g["t"], i, j, cand) for g in sl["cells"] for i, j, cand, _ in
               cell_rows(g["cells"])]
    entries = list(dict.fromkeys(entries + list(extra_cells)))
    own = derive_cell_margins(data, LAUV(), entries)
    by: dict[float, list[int]] = {-g["t"]: [] for g in sl["cells"]}
    for (tau, i, j, cand), m in zip(entries, own):
        mu = int(math.floor(m / unit - 1e-6)) if math.isfinite(m) else 0
        if mu >= 1:
            by.setdefault(tau, []).extend([i, j, cand, mu])
    sl["cells"] = [{"t": -tau if tau else 0.0, "cells": c}
                   for tau, c in sorted(by.items(), reverse=True)]
    first = min(sl["cells"], key=lambda g: g["t"])["cells"]
    data["cone"]["cells_axis_heading"] = cells_axis_heading(sl["xs"], sl["ys"], first)
    units = [u for g in sl["cells"] for u in g["cells"][3::4]]
    assert units, "the forgery claims no cell"
    claim["verdict"]["margin"] = min(units) * unit
    for p in doc["properties"].values():
        if claim["id"] in p["claims"]:
            p["verdict"]["margin"] = min(units) * unit
    doc["sha256"] = document_hash(doc)
    return doc


def _problems(doc: dict, d) -> list[str]:
    return list(failing_item(doc, d, "tube.small").problems)


def test_the_untampered_claim_verifies(issued):
    doc, d = issued
    assert verify_document(doc, base_dirs=[d]).ok


def test_a_heading_limit_beyond_a_turn_is_caught(issued):
    """Finding 1: 75 + 360 deg has cos >= the clip; slices at psi = pi point away from the
    dock, but the chain coordinates take them for psi = 0."""
    doc, d = issued

    def tamper(data):
        opts = data["spec"]["options"]
        opts["heading_limit_deg"] = 75.0 + 360.0
        opts["slice_psi"] = math.pi
        data["strategy"]["heading_limit"] = math.radians(opts["heading_limit_deg"])
        data["slices"]["psi"] = math.pi

    problems = _problems(_reissue(doc, tamper), d)
    assert any("heading limit" in p and "(0, pi/2)" in p for p in problems), problems
    assert any("heading_limit_deg" in p for p in problems), problems


def test_a_slice_heading_outside_the_limit_is_caught(issued):
    doc, d = issued

    def tamper(data):
        data["spec"]["options"]["slice_psi"] = 1.4        # > 75 deg = 1.309 rad
        data["slices"]["psi"] = 1.4

    problems = _problems(_tampered_without_cells(doc, tamper), d)
    assert any("slices' psi" in p and "heading limit" in p for p in problems), problems


def _tampered_without_cells(doc: dict, tamper) -> dict:
    """A tamper whose re-derived cells are all empty keeps the old cells (the checker must
    reject it before the cells)."""
    doc = copy.deepcopy(doc)
    tamper(doc["claims"][0]["data"])
    data = doc["claims"][0]["data"]
    data["spec_sha256"] = hashlib.sha256(canonical_bytes(data["spec"])).hexdigest()
    doc["sha256"] = document_hash(doc)
    return doc


def test_a_rudder_limit_above_the_fin_limit_is_caught(issued):
    """Finding 2: 1 rad (57 deg) against the LAUV's 20 deg fin; more cells verify for it."""
    doc, d = issued
    nx = len(doc["claims"][0]["data"]["slices"]["xs"]) - 1

    def tamper(data):
        data["spec"]["model"]["rudder_limit"] = 1.0
        data["model"]["control_limit"] = 1.0

    extra = [(5.0, i, j, c) for i in range(0, nx, 2) for j in range(0, nx, 2) for c in (0, 2)]
    problems = _problems(_reissue(doc, tamper, extra), d)
    assert any("rudder limit" in p and "fin limit" in p for p in problems), problems


def test_a_default_the_file_does_not_write_is_compared(issued):
    """Finding 3: slice_r is not in the file; its default 0 is the spec's."""
    doc, d = issued

    def tamper(data):
        data["spec"]["options"]["slice_r"] = 0.01
        data["slices"]["r"] = 0.01

    problems = _problems(_reissue(doc, tamper), d)
    assert any("options.slice_r" in p and "defaults" in p for p in problems), problems


def test_defaults_and_ranges_of_the_checkers_own_spec_format(issued):
    doc, _ = issued
    spec = copy.deepcopy(doc["claims"][0]["data"]["spec"])
    toml = tomllib.loads(SPEC.replace('semantics = "by"\n', ""))
    assert full_spec_problems(spec, toml) == []
    spec["semantics"] = "always"
    assert any("horizon.semantics" in p for p in full_spec_problems(spec, toml))
    assert any("unknown semantics" in p for p in range_problems(spec, LAUV().fin_limit))
    spec["semantics"] = "by"
    spec["options"]["strategy_poles"] = [-0.6, -0.9, -1.3]
    assert any("strategy_poles" in p for p in full_spec_problems(spec, toml))
    spec = copy.deepcopy(doc["claims"][0]["data"]["spec"])
    spec["model"]["rudder_limit"] = math.radians(20.0)
    toml = tomllib.loads(SPEC.replace("rov_surge = 0.3\n", "rov_surge = 0.3\nrudder_limit_deg "
                                      "= 20.0\n"))
    assert full_spec_problems(spec, toml) == []
    assert range_problems(spec, LAUV().fin_limit) == []
    spec["model"]["rudder_limit"] = math.radians(25.0)
    assert any("rudder_limit" in p for p in full_spec_problems(spec, toml))
    assert any("fin limit" in p for p in range_problems(spec, LAUV().fin_limit))


def test_an_unknown_semantics_is_caught(issued):
    doc, d = issued

    def tamper(data):
        data["spec"]["semantics"] = "always"
        data["time"]["semantics"] = "always"

    problems = _problems(_tampered_without_cells(doc, tamper), d)
    assert any("unknown semantics" in p for p in problems), problems


def test_assumptions_claiming_more_than_was_checked_are_caught(issued):
    """Finding 4: the statement fields come from the checker, not the document."""
    doc, d = issued

    def tamper(data):
        data["assumptions"] = ["the 6-DOF LAUV under the 20 Hz zero-order hold (mismatch and "
                               "hold terms bounded below)"]

    problems = _problems(_reissue(doc, tamper), d)
    assert any("assumptions" in p for p in problems), problems


def test_a_document_cos_clip_is_not_trusted(issued):
    doc, d = issued

    def tamper(data):
        data["strategy"]["cos_psi_clip"] = -1.0

    problems = _problems(_reissue(doc, tamper), d)
    assert any("cos clip" in p for p in problems), problems


@pytest.mark.parametrize("field,value", [(("disturbances", "sources", "hold"), "PROVED: all"),
                                         (("strategy", "family"), "6-DOF nonlinear MPC")])
def test_other_statement_fields_are_the_checkers(issued, field, value):
    doc, d = issued

    def tamper(data):
        node = data
        for k in field[:-1]:
            node = node[k]
        node[field[-1]] = value

    problems = _problems(_tampered_without_cells(doc, tamper), d)
    assert any(field[-2] in p or "family" in p for p in problems), problems
