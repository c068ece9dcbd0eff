"""What ``verify`` returns: one entry per claim, and the exit code the CLI uses."""

from __future__ import annotations

from dataclasses import dataclass, field


class MalformedCertificate(ValueError):
    """The file is not a certificate this checker can read (exit code 2)."""


@dataclass(frozen=True)
class Derived:
    """What a checker re-derived for a claim: its status and margin, and what failed."""

    status: str
    margin: float | None
    problems: tuple[str, ...] = ()


@dataclass(frozen=True)
class ClaimReport:
    """The outcome of re-checking one claim (or a document-level item such as a hash)."""

    id: str
    kind: str
    ok: bool
    problems: tuple[str, ...] = ()
    stored_status: str | None = None
    derived_status: str | None = None


@dataclass(frozen=True)
class VerifyReport:
    """All claim reports; ``ok`` when every one checks."""

    path: str
    items: tuple[ClaimReport, ...] = field(default_factory=tuple)
    scope: str | None = None     # the certificate's scope statement (checked as item "scope")

    @property
    def ok(self) -> bool:
        return all(i.ok for i in self.items)

    @property
    def failures(self) -> tuple[ClaimReport, ...]:
        return tuple(i for i in self.items if not i.ok)

    @property
    def exit_code(self) -> int:
        """0 when every claim checks, 1 when one fails (2 is raised as MalformedCertificate)."""
        return 0 if self.ok else 1

    def summary(self) -> str:
        if self.ok:
            return f"{self.path}: all {len(self.items)} items check"
        names = ", ".join(f"{i.id} ({'; '.join(i.problems[:2])})" for i in self.failures)
        return f"{self.path}: {len(self.failures)} of {len(self.items)} items fail: {names}"
