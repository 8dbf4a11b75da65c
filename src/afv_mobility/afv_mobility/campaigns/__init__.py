"""Campaigns: grids of ride cases (figures and ride-limiting speeds) run serially or on Dask.

:mod:`.spec` reads and validates the campaign file and expands the grid into
:class:`SweepCase` (small frozen dataclasses, keyed by a hash); :mod:`.evaluate` computes a
case's row (a pure function); :mod:`.store` keeps one Parquet part per finished batch, so an
interrupted campaign resumes, and writes the table; :mod:`.execute` runs the missing batches
(serial, a local Dask cluster, or a Dask scheduler); :mod:`.mobility_map` draws the map.
No rclpy anywhere here: the cases run in plain worker processes.
"""
from .evaluate import FIGURE_COLUMNS, SCHEMA, case_row, run_batch
from .execute import LOCAL, SERIAL, SweepOutcome, run_campaign
from .spec import (
    Axes,
    Campaign,
    CampaignError,
    RideLimitSection,
    RunSettings,
    SweepCase,
    campaign_from_mapping,
    load_campaign,
)
from .store import MAP, TABLE, ResultStore

__all__ = ['FIGURE_COLUMNS', 'LOCAL', 'MAP', 'SCHEMA', 'SERIAL', 'TABLE', 'Axes', 'Campaign',
           'CampaignError', 'RideLimitSection', 'ResultStore', 'RunSettings', 'SweepCase',
           'SweepOutcome', 'campaign_from_mapping', 'case_row', 'load_campaign',
           'run_batch', 'run_campaign']
