"""Tube membership takes the semantics "at" or "by" (or None for the spec's); anything else is
an input error instead of being read as "at"."""

import numpy as np
import pytest

from hybridverify.errors import InputError


@pytest.mark.parametrize("bad", ["BY", "bye", "", "fixed"])
def test_unknown_semantics_is_refused_by_every_entry(kinematic_tube, bad):
    tube = kinematic_tube
    s = np.zeros(tube.model.n)
    for call in (lambda: tube.inside(s, -1.0, semantics=bad),
                 lambda: tube.inside_many(s[None], -1.0, semantics=bad),
                 lambda: tube.policy(s, -1.0, semantics=bad)):
        with pytest.raises(InputError) as e:
            call()
        assert f"unknown semantics {bad!r}" in e.value.one_line() and "`by`" in e.value.hint


def test_at_by_and_none_are_accepted(kinematic_tube):
    tube = kinematic_tube
    s = np.zeros(tube.model.n)
    assert tube.inside(s, -1.0) == tube.inside(s, -1.0, semantics=tube.semantics)
    for sem in ("at", "by"):
        inside, margin = tube.inside(s, -1.0, semantics=sem)
        assert isinstance(inside, bool) and np.isfinite(margin)
