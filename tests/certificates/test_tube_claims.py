"""Reach-tube claims: issued from a tube, re-derived by the checker in arb, forgeries caught.

The tube here is the built-in docking problem on a coarse grid without the optimal-control
boundary (a few seconds).  Every forgery recomputes the document hash (and the spec hash where
it edits the spec), so only the re-derivation can catch it.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from hybridverify.certificates.checker.chain_envelope import (FINE, companion,
                                                              disturbance_envelope,
                                                              gains_from_poles)
from hybridverify.certificates.checker.tube_claims import cell_rows, derive_cell_margins
from hybridverify.certificates.document import build_certificate
from hybridverify.certificates.tube_claims import tube_claim
from hybridverify.reach import compute_tube, load_spec
from hybridverify.reach.membership import law_direction
from hybridverify.vehicles import LAUV
from flint import arb, arb_mat
from tube_documents import SMALL_SPEC, failing_item, issue_small, reseal, verify_items

SPEC = SMALL_SPEC.format(name="docking_small", vcy=0.1, extra="")


@pytest.fixture(scope="module")
def issued(tmp_path_factory):
    d = tmp_path_factory.mktemp("tube")
    _, tube, doc = issue_small(d, "docking_small", "tube.small")
    return tube, doc, d


def test_issued_tube_claim_verifies(issued):
    tube, doc, d = issued
    claim = doc["claims"][0]
    assert claim["kind"] == "reach_tube" and claim["verdict"]["status"] == "holds"
    cells = claim["data"]["slices"]["cells"]
    assert [g["t"] for g in cells] == [-5.0, -2.0, 0.0]
    assert all(len(g["cells"]) > 0 for g in cells)
    assert claim["data"]["disturbances"]["lateral"][1] == {"term": "mismatch", "input":
                                                           [1.0, 0.0, 0.0], "bound": 0.0}
    report, items = verify_items(doc, d)
    assert report.ok, report.failures


def test_claimed_cells_are_certified_by_the_tube_at_their_corners(issued):
    tube, doc, _ = issued
    sl = doc["claims"][0]["data"]["slices"]
    xs, ys = sl["xs"], sl["ys"]
    for g in sl["cells"]:
        for i, j, _, mu in cell_rows(g["cells"]):
            corners = [[xs[a], ys[b], 0.0, 0.0] for a in (i, i + 1) for b in (j, j + 1)]
            ins, margin = tube.inside_many(corners, g["t"])
            assert ins.all() and margin.min() >= mu * sl["margin_unit"]


def _failing(doc, d):
    return failing_item(doc, d, "tube.small")


def test_a_larger_margin_is_caught(issued):
    _, doc, d = issued
    doc = copy.deepcopy(doc)
    data = doc["claims"][0]["data"]
    group = data["slices"]["cells"][0]
    rows = cell_rows(group["cells"])
    k = int(np.argmax([c[3] for c in rows]))   # not the least: the verdict margin stays
    tau, (i, j, cand, mu) = -group["t"], rows[k]
    own = derive_cell_margins(data, LAUV(), [(tau, i, j, cand)])[0]
    group["cells"][4 * k + 3] = int(math.ceil(own / data["slices"]["margin_unit"])) + 1
    item = _failing(reseal(doc), d)
    assert any("claimed margin" in p for p in item.problems)


def test_a_widened_cell_is_caught(issued):
    _, doc, d = issued
    doc = copy.deepcopy(doc)
    sl = doc["claims"][0]["data"]["slices"]
    top = max(c[1] for c in cell_rows(sl["cells"][0]["cells"]))   # highest claimed row, t = -T
    step = sl["ys"][1] - sl["ys"][0]
    sl["ys"] = [y + (4 * step if k > top else 0.0) for k, y in enumerate(sl["ys"])]
    item = _failing(reseal(doc), d)
    assert any("claimed margin" in p for p in item.problems)


def test_a_changed_gain_is_caught(issued):
    _, doc, d = issued
    doc = copy.deepcopy(doc)
    doc["claims"][0]["data"]["strategy"]["gains"][0] *= 1.05
    item = _failing(reseal(doc), d)
    assert any("gains" in p for p in item.problems)


def test_a_changed_strategy_in_spec_and_claim_is_caught(issued):
    _, doc, d = issued
    doc = copy.deepcopy(doc)
    data = doc["claims"][0]["data"]
    poles = [-0.6, -0.9, -1.3]
    data["spec"]["options"]["strategy_poles"] = poles
    data["strategy"]["poles"] = poles
    data["strategy"]["gains"] = gains_from_poles(poles)
    item = _failing(reseal(doc), d)
    assert any("strategy_poles" in p for p in item.problems)


@pytest.mark.parametrize("in_spec_too", [False, True])
def test_a_changed_disturbance_bound_is_caught(issued, in_spec_too):
    _, doc, d = issued
    doc = copy.deepcopy(doc)
    data = doc["claims"][0]["data"]
    data["disturbances"]["lateral"][0]["bound"] = 0.05
    if in_spec_too:
        data["spec"]["current"]["bound"] = [0.1, 0.05]
    item = _failing(reseal(doc), d)
    word = "current.bound" if in_spec_too else "lateral current bound"
    assert any(word in p for p in item.problems)


def test_a_law_the_cos_clip_would_change_is_caught(issued):
    _, doc, d = issued
    doc = copy.deepcopy(doc)
    doc["claims"][0]["data"]["strategy"]["cos_psi_clip"] = 0.5   # cos 75 deg = 0.26 < 0.5
    item = _failing(reseal(doc), d)
    assert any("cos clip" in p for p in item.problems)


# -- the checker's envelope against the closed form, zero slack (issue 13 item 6) -------------

class ExactProjection:
    """g(q) = d . e^{Aq} e1 from the eigen-decomposition, int_0^s |g| exactly between the
    real roots (the same reference as tests/reach/test_reach_envelope_reference.py)."""

    def __init__(self, A: np.ndarray, d: np.ndarray, horizon: float):
        lam, V = np.linalg.eig(A)
        c = np.linalg.solve(V, np.eye(len(lam))[:, 0])
        self.lam, self.w = lam, (d @ V) * c
        q = np.linspace(0.0, horizon, 200001)
        v = self.g(q)
        idx = np.nonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[0]
        self.roots = [brentq(self.g, q[i], q[i + 1], xtol=1e-15, rtol=1e-15) for i in idx]

    def g(self, q):
        return np.real(np.exp(np.multiply.outer(np.asarray(q, float), self.lam)) @ self.w)

    def primitive(self, q: float) -> float:
        return float(np.real(np.sum(self.w / self.lam * np.exp(self.lam * q))))

    def integral_abs(self, s: float) -> float:
        cuts = [0.0] + [r for r in self.roots if r < s] + [s]
        return sum(abs(self.primitive(b) - self.primitive(a)) for a, b in zip(cuts, cuts[1:]))


def _envelopes(name: str, remainder: bool):
    from hybridverify.reach.dynamics import DockingModel
    from hybridverify.reach.strategy import ChainStrategy, default_poles
    spec = load_spec(name)
    model = DockingModel.from_spec(spec)
    st = ChainStrategy.from_poles(model, tuple(spec.options.strategy_poles)
                                  or default_poles(model.kind))
    n = st.order
    D = np.vstack([np.eye(n), law_direction(st)[None]])
    Darb = arb_mat([[arb(float(x)) for x in row] for row in D])
    by = float(model.bound[1])
    count = int(round(spec.horizon / spec.options.step))
    delta = disturbance_envelope(companion(list(st.gains)), Darb,
                                 [([1.0] + [0.0] * (n - 1), by)], spec.options.step, count,
                                 remainder=remainder)
    nodes = np.arange(count + 1) * spec.options.step
    exact = np.array([[by * ExactProjection(st.A, d, spec.horizon).integral_abs(s)
                       for d in D] for s in nodes])
    # the checker's numbers are exact arbs (upper ends): compare them exactly, zero slack
    below = [[bool(arb(float(exact[j, i])) > delta[j][i]) for i in range(D.shape[0])]
             for j in range(count + 1)]
    return np.array(below), delta, exact


@pytest.mark.parametrize("name", ["docking", "docking_lateral04", "docking_kinematic"])
def test_checker_envelope_is_above_the_exact_integral(name):
    below, delta, exact = _envelopes(name, remainder=True)
    assert not below.any()
    # and tight: within a millimetre of the exact worst case
    assert max(float(delta[j][i].mid()) - exact[j, i] for j in range(len(delta))
               for i in range(exact.shape[1])) < 1e-3


def test_checker_envelope_without_its_remainder_is_unsound():
    below, _, _ = _envelopes("docking", remainder=False)
    assert below.any()
    assert FINE == 20


def test_checker_and_reach_agree_at_points(issued):
    """Two implementations of the same bound: the checker (arb, its own envelope and law) on
    cells of width 1e-9 around grid points against hybridverify.reach's point margins, under
    the candidate the tube chose.  The checker's envelope and curvature are the tighter ones
    (local Lipschitz constants, L eta^2/4; componentwise curvature), so its margin is never
    below the tube's, and at most a few millimetres above."""
    tube, doc, _ = issued
    data = copy.deepcopy(doc["claims"][0]["data"])
    sl = data["slices"]
    xs, ys = sl["xs"], sl["ys"]
    sl["xs"] = [v for x in xs for v in (x, x + 1e-9)]
    sl["ys"] = [v for y in ys for v in (y, y + 1e-9)]
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    states = tube.slice_state(X, Y)
    checked = 0
    for t in (-5.0, -2.0):
        ins, margin, cand = tube.certifier.evaluate(states, np.full(len(states), -t), "by",
                                                    with_candidate=True)
        idx = np.nonzero(ins)[0][::3]
        entries = [(-t, 2 * int(k // len(ys)), 2 * int(k % len(ys)), int(cand[k])) for k in idx]
        own = np.array(derive_cell_margins(data, LAUV(), entries))
        assert np.all(own >= margin[idx] - 1e-6), float(np.min(own - margin[idx]))
        assert np.all(own <= margin[idx] + 0.02), float(np.max(own - margin[idx]))
        assert np.median(own - margin[idx]) < 5e-3
        checked += len(idx)
    assert checked > 30


@pytest.mark.parametrize("dynamics,semantics", [("kinematic", "by"), ("lauv-yaw", "at")])
def test_other_models_and_semantics_verify(tmp_path, dynamics, semantics):
    text = (SPEC.replace('dynamics = "lauv-yaw"', f'dynamics = "{dynamics}"')
            .replace('semantics = "by"', f'semantics = "{semantics}"')
            .replace("strategy_poles = [-0.5, -0.8, -1.2]\n",
                     "" if dynamics == "kinematic" else "strategy_poles = [-0.5, -0.8, -1.2]\n")
            .replace("slice_times = [-5.0, -2.0, 0.0]", "slice_times = [-5.0, -1.05, 0.0]"))
    path = tmp_path / "spec.toml"
    path.write_text(text)
    tube = compute_tube(load_spec(path))
    claim = tube_claim(tube, "tube.small")
    cells = {g["t"]: len(g["cells"]) // 4 for g in claim.data["slices"]["cells"]}
    assert cells[0.0] > 0 and sum(cells.values()) > cells[0.0]   # more than the target itself
    doc = build_certificate([claim], reach_spec=path, relative_to=tmp_path)
    report, _ = verify_items(doc, tmp_path)
    assert report.ok, report.failures
    # and a forged margin is caught there too
    forged = copy.deepcopy(doc)
    group = max(forged["claims"][0]["data"]["slices"]["cells"], key=lambda g: len(g["cells"]))
    group["cells"][3] += 5000                                      # +0.5 m = rho
    assert not _failing(reseal(forged), tmp_path).ok
