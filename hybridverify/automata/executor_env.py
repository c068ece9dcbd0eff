"""The environment of one sample of a run, with quantities computed only when read.

A system may give some of its quantities as *deferred* entries (a zero-argument callable
each, :class:`SampleQuantities`): a guard that reads one calls it, once; a guard that never
gets to it (``and`` / ``or`` short-circuit, docs/automata-format.md) leaves it uncomputed.  The
trace column of a deferred quantity has, at each point, the value the callable gives (computed
when the column is first read) and None (NaN) where the system gave none: the same column as
if every value had been computed at the sample.  The docking system defers its path
predictions this way (``turn_clearance_*``, ``los_path_clearance``: each costs a prediction).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["Deferred", "Env", "SampleQuantities"]


class Deferred:
    """A quantity's value, computed by ``fn()`` on the first call and then remembered."""

    __slots__ = ("fn", "value", "done")

    def __init__(self, fn: Callable[[], Any]) -> None:
        self.fn = fn
        self.value: Any = None
        self.done = False

    @classmethod
    def known(cls, value: Any) -> "Deferred":
        """An entry whose value is already computed."""
        d = cls.__new__(cls)
        d.fn, d.value, d.done = None, value, True
        return d

    def __call__(self) -> Any:
        if not self.done:
            self.value = self.fn()
            self.done = True
            self.fn = None
        return self.value


class SampleQuantities(dict):
    """The quantities of one sample: computed values (the dict) and ``deferred`` entries
    (name -> :class:`Deferred`), whose names are not keys of the dict."""

    __slots__ = ("deferred",)

    def __init__(self, values: Mapping[str, Any], deferred: dict[str, Deferred]) -> None:
        dict.__init__(self, values)
        self.deferred = deferred


class Env(dict):
    """Name -> value at one sample; a deferred quantity (``deferred``) is computed on its first
    read (``env[name]``).  ``get`` and iteration see only the computed names."""

    __slots__ = ("deferred",)

    def __missing__(self, name: str) -> Any:
        entry = self.deferred.get(name) if self.deferred else None
        if entry is None:
            raise KeyError(name)
        return entry()
