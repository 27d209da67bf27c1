"""Campaigns: many cases of one plan, run through the one runner, with a results table.

- :mod:`~pyanalysis.campaign.plan`: the cases (:class:`CaseSpec`), the sweep
  settings and the limits on a plan's size;
- :mod:`~pyanalysis.campaign.run`: :func:`run_campaign`, which makes, runs,
  resumes and measures them (the caller's measure);
- :mod:`~pyanalysis.campaign.results`, :mod:`~pyanalysis.campaign.provenance`,
  :mod:`~pyanalysis.campaign.lock`: the table and manifests, where a result
  comes from, one campaign at a time in a folder;
- :mod:`~pyanalysis.campaign.sweep`: :func:`run_sweep`, a sweep of seeded cases,
  and the rules of what a sweep or an onset search may combine;
- :mod:`~pyanalysis.campaign.onset`: the simulated onset, a campaign per round.
"""

from pyanalysis.campaign.onset import ONSET_FILE, run_onset_search
from pyanalysis.campaign.plan import MAX_CASES, MAX_CELLS, CaseSpec, case_settings, plan_cases
from pyanalysis.campaign.results import RESULTS, read_results
from pyanalysis.campaign.run import CampaignSummary, run_campaign
from pyanalysis.campaign.sweep import run_sweep

__all__ = [
    "MAX_CASES",
    "MAX_CELLS",
    "CaseSpec",
    "case_settings",
    "plan_cases",
    "RESULTS",
    "read_results",
    "CampaignSummary",
    "run_campaign",
    "run_sweep",
    "ONSET_FILE",
    "run_onset_search",
]
