"""hybridverify: formal verification of hybrid systems and reachability for AUV docking.

The Python API, one function per job (the CLI is a face over the same calls)::

    import hybridverify as hv
    automaton = hv.load_automaton("thermostat")        # a built-in name or a .toml path
    tube = hv.compute_tube("docking")                  # the backward reach tube (5.1)-(5.10)
    result = hv.check_problem("problem1")              # validate, reach, simulate, certify
    doc = hv.certify("problem1", "problem1.json")      # the certificate document (and file)
    report = hv.verify("problem1.json")                # re-check it with the trusted checker
    campaign = hv.run_campaign("problem3", "quick", out="campaign-quick")

Each function imports its layer when called, so ``import hybridverify`` loads nothing else and
no layer below imports these (docs/architecture.md).  Layers, bottom up (imports only point
down): leaves (errors, data, ...), vehicles, control, automata, sim, reach, certificates, check,
campaign, report, cli.  See README.md and the thesis this package follows ("Docking control of
an AUV into a moving ROV", 2010).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover - names for the type hints only
    from collections.abc import Callable

    from hybridverify.automata.model import Automaton
    from hybridverify.campaign.campaign_spec import CampaignSpec
    from hybridverify.campaign.engine import CampaignOptions, CampaignResult
    from hybridverify.certificates.checker import VerifyReport
    from hybridverify.check.problem_result import CheckResult
    from hybridverify.reach.reach_spec import ReachSpec
    from hybridverify.reach.tube import Tube

__version__ = "0.1.0"

__all__ = ["__version__", "certify", "check_problem", "compute_tube", "load_automaton",
           "run_campaign", "verify"]


def load_automaton(path_or_name: str | Path, **options: Any) -> Automaton:
    """Load a hybrid automaton H = (Q, R^n, Sigma, E, Phi) (2.23) from a ``.toml`` file or a
    built-in name (``thermostat``, ``problem1``...); a bad file raises ``InputError``.

    ``options`` are those of :func:`hybridverify.automata.load_automaton` (``maneuvers``,
    ``quantities``, ``strict``, ``require_cases``, ``case_keys``); the file format is
    docs/automata-format.md.
    """
    from hybridverify.automata import load_automaton as load
    return load(path_or_name, **options)


def compute_tube(spec: ReachSpec | str | Path, *, cache: bool = False,
                 **overrides: Any) -> Tube:
    """The backward reach tube of a reach spec (thesis (5.1)-(5.10), docs/reach.md).

    ``spec`` is a :class:`~hybridverify.reach.reach_spec.ReachSpec`, a built-in name
    (``docking``) or a ``.toml`` path.  ``overrides`` are those of ``ReachSpec.with_overrides``
    (``semantics``, ``current_nominal``, ``current_bound``, ``horizon``, ``rov_surge``, ``k``,
    ``radius``, ``surge``).  ``cache=True`` reads and writes the tube cache
    (``HYBRIDVERIFY_CACHE``).
    """
    from hybridverify.reach.reach_spec import load_spec
    from hybridverify.reach.tube import compute_tube as compute
    if isinstance(spec, (str, Path)):
        spec = load_spec(spec)
    if overrides:
        spec = spec.with_overrides(**overrides)
    return compute(spec, cache=cache)


def check_problem(problem: str | Path, *, case: str | int | None = None, jobs: int = 1,
                  certify: bool = True,
                  progress: Callable[[str], None] | None = None,
                  envelope: bool = True, envelope_runs: int | None = None, seed: int = 0,
                  executor: str = "local", scheduler: str | None = None) -> CheckResult:
    """What ``hybridverify check`` does, without the report: validate the automaton, compute
    the reach tubes, simulate every case (or only ``case``) and judge its properties, search
    the declared envelope, issue the certificate; ``result.status`` combines them (holds,
    violated or unknown).

    ``problem`` is a built-in name (``problem1``...) or an automaton file.  The envelope search
    (``result.envelope``, docs/check.md) runs ``envelope_runs`` runs (None: the file's) from
    ``seed`` on ``executor`` (``local`` or ``dask``) over ``jobs`` workers; ``envelope=False``
    checks the cases alone, as does ``case`` unless ``envelope_runs`` is given.  No
    counterexample in the envelope is search evidence, not a proof.
    """
    from hybridverify.check.pipeline import check_problem as check
    search = envelope and (case is None or envelope_runs is not None)
    return check(problem, case=case, jobs=jobs, certify=certify, progress=progress,
                 command="hybridverify.check_problem", envelope=search,
                 envelope_runs=envelope_runs, seed=seed, executor=executor,
                 scheduler=scheduler)


def certify(problem: str | Path, output: str | Path | None = None, *,
            jobs: int = 1) -> dict[str, Any]:
    """Issue a problem's certificate (docs/certificates.md) and return the document.

    With ``output``, the certificate is also written there, its input paths relative to that
    directory (the bytes ``hybridverify certify -o`` writes); without, the paths are relative
    to the automaton's directory.  ``InputError`` when the automaton has no vehicle claims.
    """
    from hybridverify.certificates.document import write_certificate
    from hybridverify.errors import InputError
    result = check_problem(problem, jobs=jobs, envelope=False)   # the certificate holds proofs
    directory = Path(output).resolve().parent if output is not None else Path(result.file).parent
    doc = result.certificate_for(directory)
    if doc is None:
        raise InputError("this automaton has no vehicle claims to certify", file=result.file,
                         hint="certify a docking problem")
    if output is not None:
        write_certificate(doc, output)
    return doc


def verify(certificate: str | Path) -> VerifyReport:
    """Re-check every claim, hash and verdict of a certificate file with the independent
    checker (``report.ok``, ``report.failures``, ``report.exit_code``); a malformed file
    raises ``InputError``.  Trace claims are re-checked by re-simulation."""
    from hybridverify.check.trace_claims import verify_certificate
    return verify_certificate(certificate)


def run_campaign(problem: str | Path, spec: CampaignSpec | str | Path,
                 options: CampaignOptions | None = None, **fields: Any) -> CampaignResult:
    """Run a problem's base case over the start states, currents and speeds a campaign spec
    declares (a built-in name such as ``quick``, a ``.toml`` path or a ``CampaignSpec``),
    writing ``results.csv``, the maps and the summary into ``out`` (docs/campaign.md).

    ``fields`` are :class:`~hybridverify.campaign.engine.CampaignOptions` fields (``out``,
    ``samples``, ``jobs``, ``maps``, ``falsify``...).
    """
    from hybridverify.campaign.engine import run_campaign as run
    return run(problem, spec, options, **fields)
