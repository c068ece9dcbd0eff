"""The tube checker picks a slice time's node by exact comparison (review finding 5): node j
counts for "by tau" only when j h <= tau for a grid step h of the checker's step ball, and for
"at tau" only when tau / j lies in the ball; otherwise the interval holding tau."""

from __future__ import annotations

from flint import arb

from hybridverify.certificates.checker.tube_cells import budget_node, step_ball


def test_the_step_ball_holds_the_decimal_step():
    assert step_ball(0.1).contains(arb(1) / 10)
    assert step_ball(0.05).contains(arb(1) / 20)


def test_by_takes_no_node_after_the_time():
    assert budget_node(5.0, 0.1, 50, "by") == (50, True)
    assert budget_node(2.0, 0.1, 50, "by") == (20, True)
    # 1e-12 s before node 50: the old 1e-9-step tolerance took node 50
    assert budget_node(5.0 - 1e-12, 0.1, 50, "by") == (49, True)
    assert budget_node(7.0, 0.1, 50, "by") == (50, True)     # past the horizon: the last node
    assert budget_node(0.0, 0.1, 50, "by") == (0, True)


def test_at_takes_a_node_only_at_its_time():
    assert budget_node(2.0, 0.1, 50, "at") == (20, True)
    assert budget_node(1.05, 0.1, 50, "at") == (10, False)
    assert budget_node(5.0, 0.1, 50, "at") == (50, True)
    # 1e-11 s after node 20: the old tolerance called it node 20
    assert budget_node(2.0 + 1e-11, 0.1, 50, "at") == (20, False)
    assert budget_node(2.0 - 1e-11, 0.1, 50, "at") == (19, False)
    assert budget_node(5.0 + 1e-11, 0.1, 50, "at") is None
    assert budget_node(0.0, 0.1, 50, "at") == (0, True)
