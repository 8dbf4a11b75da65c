"""One case's row: its axis values and its figures (a pure function of the case).

Figures of a case, at its speed:

* random road (frequency domain, exact for a stationary Gaussian road and the linear model,
  :func:`afv_mobility.ride_limits.random_road_figures`): ISO 2631-1 Wk a_w, unweighted
  r.m.s., average vertical absorbed power. No record exists, so no VDV and no peak (null);
* half-round obstacle (a time-domain run from rest, :func:`afv_mobility.ride_limits.
  obstacle_record`): the :class:`afv_dynamics.comfort.SignalFigures` of the seat
  acceleration over the whole run (front wheel at the obstacle at t = 0 until ``settle_s``
  after the last wheel left it): a_w, r.m.s., VDV, absorbed power, peak |a| (unfiltered);
  and the peak |a| low-passed as the limit criterion takes it (``lowpass_peak_m_s2``, and
  in g).

The figure columns have the keys (and meanings) of :class:`~afv_dynamics.comfort.SignalFigures`.

Where limits are asked, the ride-limiting speed of the case's vehicle and terrain (the same
for every speed of the grid; computed once per process and vehicle-terrain pair, cached).
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pyarrow as pa

from afv_dynamics.comfort import signal_figures
from afv_mobility.ride_limits import (
    INCH,
    STANDARD_GRAVITY,
    LimitResult,
    obstacle_record,
    random_road_figures,
    ride_limit,
)
from afv_terrain.wheels import speed_from_kmh

from .spec import SweepCase

#: The table's columns: axis values, then figures, then the limit (one row per case).
SCHEMA = pa.schema([
    ('case_index', pa.int64()), ('case_key', pa.string()),
    ('preset', pa.string()), ('input_mode', pa.string()),
    ('seat_stiffness_n_m', pa.float64()), ('seat_damping_n_s_m', pa.float64()),
    ('seat_x_m', pa.float64()),
    ('terrain', pa.string()), ('road_class', pa.string()), ('rms_elevation_m', pa.float64()),
    ('rms_elevation_in', pa.float64()), ('obstacle_height_m', pa.float64()),
    ('speed_kmh', pa.float64()), ('method', pa.string()),
    ('weighted_rms_m_s2', pa.float64()), ('rms_m_s2', pa.float64()),
    ('absorbed_power_w', pa.float64()), ('vdv_m_s1_75', pa.float64()),
    ('peak_m_s2', pa.float64()), ('lowpass_peak_m_s2', pa.float64()),
    ('lowpass_peak_g', pa.float64()),
    ('limit_criterion', pa.string()), ('limit_outcome', pa.string()),
    ('ride_limiting_speed_kmh', pa.float64()), ('value_at_limit', pa.float64()),
])
#: The computed columns (what must not depend on the executor).
FIGURE_COLUMNS = ('weighted_rms_m_s2', 'rms_m_s2', 'absorbed_power_w', 'vdv_m_s1_75',
                  'peak_m_s2', 'lowpass_peak_m_s2', 'lowpass_peak_g', 'limit_outcome',
                  'ride_limiting_speed_kmh',
                  'value_at_limit')


@functools.lru_cache(maxsize=256)
def cached_limit(limit_case) -> LimitResult:
    """:func:`ride_limit`, once per process for the speeds of one vehicle and terrain."""
    return ride_limit(limit_case)


def case_row(case: SweepCase, index: int) -> dict:
    """The table row of ``case`` (``index``: its place in the grid)."""
    vehicle = case.vehicle.describe()
    row = {'case_index': index, 'case_key': case.key(),
           'preset': case.vehicle.preset, 'input_mode': case.vehicle.input_mode,
           'seat_stiffness_n_m': vehicle['seat_stiffness'],
           'seat_damping_n_s_m': vehicle['seat_damping'], 'seat_x_m': vehicle['seat_x'],
           'terrain': case.terrain, 'speed_kmh': case.speed_kmh}
    if case.road is not None:
        rms_elevation = case.road.rms_elevation_m
        figures = random_road_figures(case.vehicle, case.road, case.speed_kmh, case.points)
        row.update(road_class=case.road.road_class, rms_elevation_m=rms_elevation,
                   rms_elevation_in=rms_elevation / INCH, method='frequency-domain',
                   weighted_rms_m_s2=figures.weighted_rms_m_s2, rms_m_s2=figures.rms_m_s2,
                   absorbed_power_w=figures.absorbed_power_w)
    else:
        record = obstacle_record(case.vehicle.displacement_system(), case.obstacle_height_m,
                                 speed_from_kmh(case.speed_kmh), case.peak_filter, case.run)
        figures = signal_figures(record.acceleration, record.rate_hz, 'Wk')
        row.update(obstacle_height_m=case.obstacle_height_m, method='time-domain',
                   weighted_rms_m_s2=figures.weighted_rms_m_s2, rms_m_s2=figures.rms_m_s2,
                   absorbed_power_w=figures.absorbed_power_w,
                   vdv_m_s1_75=figures.vdv_m_s1_75, peak_m_s2=figures.peak_m_s2,
                   lowpass_peak_m_s2=record.peak_m_s2,
                   lowpass_peak_g=record.peak_m_s2 / STANDARD_GRAVITY)
    if case.limit is not None:
        result = cached_limit(case.limit)
        row.update(limit_criterion=result.criterion.text, limit_outcome=result.outcome,
                   ride_limiting_speed_kmh=result.ride_limiting_speed_kmh,
                   value_at_limit=result.value_at_limit)
    return {name: _plain(row.get(name)) for name in SCHEMA.names}


def _plain(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def run_batch(batch: list[tuple[int, SweepCase]]) -> list[dict]:
    """The rows of a batch of ``(index, case)`` (what a worker runs; no rclpy)."""
    return [case_row(case, index) for index, case in batch]


def rows_table(rows: list[dict]) -> pa.Table:
    return pa.Table.from_pylist(rows, schema=SCHEMA)
