"""Campaigns: the closed-loop check over sampled or gridded start states, currents, ROV surge
and hydrodynamic perturbations, on a local process pool or a Dask cluster, with falsification
of one target and attainability maps (issue 8).

Public API::

    load_spec(name_or_path) -> CampaignSpec            campaign_spec.py (TOML, validated)
    Campaign(problem, spec, CampaignOptions(...)).run() -> CampaignResult     engine.py
    run_campaign(problem, spec, **options) -> CampaignResult
    sample_unit(method, names, n, seed, levels)        search/sampling.py (Sobol', LHS, grid)
    recover(results_csv) -> (rows, report)             search/store.py (torn-line repair)

Layering: above ``check``, below ``report`` (docs/architecture.md); it imports ``search``
(samplers, runner, executors, differential evolution, results file), ``check`` (the run,
:func:`hybridverify.check.run_task.run_task`), ``sim``, ``automata``, ``reach`` and
``vehicles``, never the CLI.  Dask is imported only by
:class:`~hybridverify.search.executors.DaskExecutor`.
"""

from hybridverify.campaign.engine import (Campaign, CampaignInterrupted, CampaignOptions,
                                          CampaignResult, run_campaign)
from hybridverify.campaign.campaign_spec import CampaignSpec, builtin_specs, load_spec, parse_spec
from hybridverify.search.sampling import sample_unit
from hybridverify.search.store import recover

__all__ = ["Campaign", "CampaignInterrupted", "CampaignOptions", "CampaignResult",
           "CampaignSpec", "builtin_specs", "load_spec", "parse_spec", "recover",
           "run_campaign", "sample_unit"]
