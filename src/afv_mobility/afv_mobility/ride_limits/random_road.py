"""Ride-limiting speed on random terrain, in the frequency domain.

For a stationary Gaussian road and a linear model this is exact (no record, no seed):

* road: ISO 8608 displacement PSD Gd(n) = Gd(n0) (n / n0)^-w over the band [n1, n2]
  (cycles/m), with Gd(n0) the class's geometric mean or the level whose r.m.s. elevation
  over the band is the one asked for;
* at speed V the time frequency is f = n V and the one-sided PSD G_t(f) = Gd(f / V) / V;
* every wheel runs over the same road (full coherence, in-plane model), wheel i
  lag_i = (x_1 - x_i) / V later: the seat acceleration per unit road elevation is
  H(f) = sum_i H_i(f) exp(-j 2 pi f lag_i), H_i the model's response to wheel i's road
  displacement and velocity (velocity input = j 2 pi f x displacement);
* S_a(f) = |H(f)|^2 G_t(f); absorbed power P = integral K(f) S_a df (K the absorbed-power
  coefficient), a_w^2 = integral |Wk(f)|^2 S_a df, unweighted r.m.s.^2 = integral S_a df.

The integrals run over f = n V on a fixed log grid of ``points`` spatial frequencies over
the band (trapezoidal rule). In n the lag factors exp(-j 2 pi n (x_1 - x_i)) do not depend
on the speed; at the default 2000 points the grid resolves their ripple (period 1/5.2 m =
0.19 cycles/m for the 5.2 m wheelbase) with over 20 points at the top of the band.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from afv_interfaces.specs import quantity
from afv_terrain.profiles.iso8608 import (
    DEFAULT_BAND,
    REFERENCE_FREQUENCY,
    WAVINESS,
    band_rms,
    displacement_psd,
    road_class_by_letter,
)
from afv_terrain.wheels import speed_from_kmh

from .criteria import INCH, Criterion, RideLimitError, check_range
from .scan import LimitResult, SpeedScan, find_limit
from .vehicle import VehicleSpec

DEFAULT_POINTS = 2000
#: r.m.s. elevation over the band accepted for a road (class H is ~0.49 m).
RMS_ELEVATION = quantity('rms_elevation_m', 'r.m.s. elevation of a random road', unit='m',
                         above=0.0, maximum=1.0, label='r.m.s. elevation')
POINTS = quantity('points', 'spatial frequencies of the integration grid', kind=int,
                  minimum=16, maximum=200_000)


@dataclass(frozen=True)
class RandomRoad:
    """An ISO 8608 road: Gd(n0) (m^3), band (cycles/m), waviness w; ``road_class`` if any."""

    displacement_psd_n0: float
    band: tuple[float, float] = DEFAULT_BAND
    waviness: float = WAVINESS
    road_class: str | None = None

    def __post_init__(self) -> None:
        low, high = self.band
        if not (math.isfinite(self.displacement_psd_n0) and self.displacement_psd_n0 > 0):
            raise RideLimitError(f'road: displacement_psd_n0: expected a PSD level > 0 m^3, '
                                 f'got {self.displacement_psd_n0!r}')
        if not (math.isfinite(low) and math.isfinite(high) and 0 < low < high):
            raise RideLimitError(f'road: band: expected 0 < n1 < n2 cycles/m, got '
                                 f'{tuple(self.band)!r}')

    @classmethod
    def from_class(cls, letter: str, band: tuple[float, float] = DEFAULT_BAND) -> RandomRoad:
        """The class's geometric-mean Gd(n0) (ISO 8608, A..H)."""
        road_class = road_class_by_letter(letter)
        return cls(road_class.displacement_psd_n0, tuple(band), WAVINESS, road_class.letter)

    @classmethod
    def from_rms(cls, rms_elevation_m: float, band: tuple[float, float] = DEFAULT_BAND,
                 label: str = 'rms_elevation_m') -> RandomRoad:
        """The w = 2 road whose r.m.s. elevation over ``band`` is ``rms_elevation_m``."""
        rms = check_range(RMS_ELEVATION, rms_elevation_m, label)
        unit_rms = band_rms(1.0, tuple(band), WAVINESS)       # r.m.s. for Gd(n0) = 1 m^3
        return cls((rms / unit_rms) ** 2, tuple(band), WAVINESS, None)

    @property
    def rms_elevation_m(self) -> float:
        return band_rms(self.displacement_psd_n0, self.band, self.waviness)

    def psd(self, n: ArrayLike) -> np.ndarray:
        """Gd(n) in m^3 (n in cycles/m)."""
        return displacement_psd(n, self.displacement_psd_n0, self.waviness)

    def describe(self) -> dict:
        rms = self.rms_elevation_m
        return {'terrain': 'random', 'road_class': self.road_class,
                'displacement_psd_n0_m3': self.displacement_psd_n0,
                'reference_frequency_cycles_per_m': REFERENCE_FREQUENCY,
                'waviness': self.waviness, 'band_cycles_per_m': list(self.band),
                'rms_elevation_m': rms, 'rms_elevation_in': rms / INCH}


@dataclass(frozen=True)
class RandomRoadFigures:
    """Seat figures at one speed on a random road (stationary, Gaussian)."""

    speed_kmh: float
    absorbed_power_w: float
    weighted_rms_m_s2: float      # ISO 2631-1 Wk a_w
    rms_m_s2: float               # unweighted
    frequency_hz: np.ndarray = field(repr=False, compare=False)
    acceleration_psd: np.ndarray = field(repr=False, compare=False)   # (m/s^2)^2/Hz

    def value(self, criterion: Criterion) -> float:
        if criterion.name == 'absorbed-power':
            return self.absorbed_power_w
        if criterion.name == 'aw':
            return self.weighted_rms_m_s2
        raise RideLimitError(f'criterion {criterion.name} does not apply to random terrain; '
                             'use absorbed-power or aw')

    def to_dict(self) -> dict:
        return {'speed_kmh': self.speed_kmh, 'absorbed_power_w': self.absorbed_power_w,
                'weighted_rms_m_s2': self.weighted_rms_m_s2, 'rms_m_s2': self.rms_m_s2}


def spatial_grid(road: RandomRoad, points: int = DEFAULT_POINTS) -> np.ndarray:
    """The log grid of spatial frequencies (cycles/m) over the road's band."""
    return np.geomspace(road.band[0], road.band[1], int(points))


def seat_spectrum(vehicle: VehicleSpec, road: RandomRoad, speed_kmh: float,
                  points: int = DEFAULT_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies f (Hz) and the one-sided seat acceleration PSD S_a(f), (m/s^2)^2/Hz."""
    speed = speed_from_kmh(speed_kmh)
    n = spatial_grid(road, points)
    freq = n * speed
    h = np.asarray(vehicle.seat_response(freq, speed))
    return freq, (h.real ** 2 + h.imag ** 2) * road.psd(n) / speed


def random_road_figures(vehicle: VehicleSpec, road: RandomRoad, speed_kmh: float,
                        points: int = DEFAULT_POINTS) -> RandomRoadFigures:
    """Absorbed power, a_w and r.m.s. of the seat acceleration at ``speed_kmh``."""
    # imported here (scipy.signal): the CLI's parser reads this module's defaults
    from afv_dynamics.comfort import absorbed_power_from_spectrum, weighted_rms_from_spectrum
    freq, psd = seat_spectrum(vehicle, road, speed_kmh, points)
    return RandomRoadFigures(
        speed_kmh=float(speed_kmh),
        absorbed_power_w=absorbed_power_from_spectrum(freq, psd),
        weighted_rms_m_s2=weighted_rms_from_spectrum(freq, psd, 'Wk'),
        rms_m_s2=math.sqrt(float(np.trapezoid(psd, freq))),
        frequency_hz=freq, acceleration_psd=psd)


#: The road class of a random-road case when none is given (``afv-ride ride-limit``'s too).
DEFAULT_ROAD_CLASS = 'D'


@dataclass(frozen=True)
class RandomRoadCase:
    """One ride-limit case on random terrain (a pure function of this: :func:`ride_limit`)."""

    vehicle: VehicleSpec = VehicleSpec()
    road: RandomRoad = RandomRoad.from_class(DEFAULT_ROAD_CLASS)
    criterion: Criterion = Criterion()      # NRMM's 6 W absorbed power
    scan: SpeedScan = SpeedScan()
    points: int = DEFAULT_POINTS

    method = 'frequency-domain'

    def validate(self, labels: Mapping[str, str] | None = None) -> RandomRoadCase:
        def label(name: str) -> str:
            return (labels or {}).get(name, name)

        if self.criterion.terrain != 'random':
            raise RideLimitError(f'{label("criterion")}: {self.criterion.name} applies to a '
                                 'discrete obstacle (--obstacle-height-m); on random terrain '
                                 'use absorbed-power[:W] or aw[:m/s2]')
        check_range(POINTS, self.points, label('points'))
        self.scan.validate(labels)
        validate = getattr(self.vehicle, 'validate', None)
        if validate is not None:
            validate(labels)
        return self

    def describe(self) -> dict:
        return {'method': self.method, 'points': self.points, **self.road.describe(),
                'vehicle': self.vehicle.describe(), 'scan_settings': self.scan.to_dict()}


def random_road_limit(case: RandomRoadCase) -> LimitResult:
    """The ride-limiting speed of ``case`` (scan + bisection, frequency domain)."""
    figures: dict[float, RandomRoadFigures] = {}

    def evaluate(speed_kmh: float) -> float:
        figures[speed_kmh] = random_road_figures(case.vehicle, case.road, speed_kmh,
                                                 case.points)
        return figures[speed_kmh].value(case.criterion)

    result = find_limit(evaluate, case.criterion, case.scan)
    grid = [figures[v] for v in result.speed_kmh]
    result.details.update(
        absorbed_power_w=[f.absorbed_power_w for f in grid],
        weighted_rms_m_s2=[f.weighted_rms_m_s2 for f in grid],
        rms_m_s2=[f.rms_m_s2 for f in grid])
    return result
