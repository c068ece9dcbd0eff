"""Checkers by claim kind.  A checker is ``fn(data: dict, ctx: Context) -> Derived``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from hybridverify.certificates.checker.report import Derived
from hybridverify.vehicles.lauv import LAUV


@dataclass(frozen=True)
class Context:
    """What every checker may use: the vehicle rebuilt from the certificate's parameters, a
    seed derived from the claim's canonical bytes (for deterministic random subsets)."""

    vehicle: LAUV
    seed: int
    claim_id: str
    inputs: dict | None = None            # the certificate's (hash-checked) inputs
    base_dirs: tuple = ()                 # where the inputs are looked up (certificate dir, cwd)


Checker = Callable[[dict, Context], Derived]
CHECKERS: dict[str, Checker] = {}


def register_checker(kind: str, checker: Checker) -> None:
    """Register the independent checker of a claim kind (e.g. reach tubes, traces)."""
    if not kind or not isinstance(kind, str):
        raise ValueError("claim kind must be a non-empty string")
    CHECKERS[kind] = checker


def get(kind: str) -> Checker | None:
    return CHECKERS.get(kind)


def as_float(x: Any, what: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ValueError(f"{what} must be a number")
    return float(x)
