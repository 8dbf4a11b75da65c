"""The campaign file: axes of a grid, optional limits, run settings; validated, expanded.

A campaign is a YAML mapping with the sections ``axes`` (required), ``limits`` (when given,
every case also gets the ride-limiting speed of its vehicle and terrain) and ``run``, and an
optional ``name``. Each section is a typed settings class (:mod:`afv_interfaces.specs`):
unknown keys are refused with a did-you-mean and every value is checked, each error one line
naming the file, the section and the key.

The grid is the product preset x input mode x seat stiffness x seat damping x seat position
x terrain x speed, in that order (speed innermost), so that consecutive cases share a vehicle
and a terrain: a batch of them reuses one model's cached frequency response and one limit.
The terrain axis is the road classes, then the r.m.s. elevations, then the obstacle heights.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass, fields, is_dataclass
from pathlib import Path
from typing import Any

import yaml

from afv_dynamics.model.params import PRESETS
from afv_dynamics.settings import ModelSettings
from afv_interfaces.specs import (
    Settings,
    SpecError,
    field,
    from_mapping,
    json_schema,
    setting,
    unknown_keys_message,
)
from afv_mobility.ride_limits import (
    Criterion,
    ObstacleCase,
    ObstacleRun,
    PeakFilter,
    RandomRoad,
    RandomRoadCase,
    RideLimitError,
    SpeedScan,
    VehicleSpec,
    parse_criterion,
)
from afv_mobility.ride_limits.random_road import DEFAULT_POINTS
from afv_terrain.profiles.iso8608 import ROAD_CLASSES
from afv_terrain.run import TerrainSettings

#: The terrain's highest speed (km/h): the campaign's speeds stay within what a run takes.
_TOP_SPEED_KMH = field(TerrainSettings, 'speed_kmh').spec.maximum

#: Part of every case key: bump it when what a case computes changes (old parts then no
#: longer count as done).
CASE_FORMAT = 'afv-sweep-case/1'
SECTIONS = ('name', 'axes', 'limits', 'run')
MAX_CASES = 1_000_000


class CampaignError(RideLimitError):
    """A campaign file or campaign option that cannot be run (one line, names the key)."""


@dataclass(frozen=True)
class Axes(Settings):
    """The grid: every combination of these values is one case."""

    speed_kmh: tuple[float, ...] = setting(
        (field(TerrainSettings, 'speed_kmh').default,), 'speeds of the figures', unit='km/h',
        above=0.0, maximum=_TOP_SPEED_KMH, min_length=1, unique=True)
    road_class: tuple[str, ...] = setting(
        (), 'ISO 8608 road classes (geometric mean)', choices=ROAD_CLASSES, unique=True)
    rms_elevation_m: tuple[float, ...] = setting(
        (), 'road r.m.s. elevations over the ISO 8608 band (w = 2)', unit='m', above=0.0,
        maximum=1.0, unique=True)
    obstacle_height_m: tuple[float, ...] = setting(
        (), 'half-round obstacle heights', unit='m', above=0.0, maximum=2.0, unique=True)
    preset: tuple[str, ...] = setting(
        (field(ModelSettings, 'preset').default,), 'model presets (paper, plausible or a YAML '
        'file, relative to the campaign file)', min_length=1, unique=True)
    input_mode: tuple[str, ...] = setting(
        (field(ModelSettings, 'input_mode').default,), 'input modes',
        choices=field(ModelSettings, 'input_mode').spec.choices, min_length=1, unique=True)
    seat_stiffness: tuple[float, ...] = setting(
        (), "seat suspension stiffnesses Kp (empty: the preset's)", unit='N/m', above=0.0,
        unique=True)
    seat_damping: tuple[float, ...] = setting(
        (), "seat suspension dampings Cp (empty: the preset's)", unit='N s/m', minimum=0.0,
        unique=True)
    seat_x: tuple[float, ...] = setting(
        (), "seat positions Xp ahead of the c.g. (empty: the preset's)", unit='m', unique=True)

    @classmethod
    def source_name(cls) -> str:
        return 'axes'

    def check_terrain(self) -> Axes:
        """At least one terrain (not in check_together: the defaults have none)."""
        if not (self.road_class or self.rms_elevation_m or self.obstacle_height_m):
            raise SpecError('axes: expected at least one terrain: road_class, rms_elevation_m '
                            'or obstacle_height_m')
        return self


@dataclass(frozen=True)
class RideLimitSection(Settings):
    """Ride-limiting speeds asked for (a ``limits`` section present), and their scan."""

    random_terrain: str = setting(
        'absorbed-power:6', "criterion on random roads: absorbed-power[:W] or aw[:m/s2] "
        "('': none)")
    obstacle: str = setting('peak-g:2.5', "criterion over obstacles: peak-g[:g] ('': none)")
    lowest_kmh: float = setting(5.0, 'lowest speed of the scan', unit='km/h', above=0.0,
                                maximum=_TOP_SPEED_KMH)
    highest_kmh: float = setting(80.0, 'highest speed of the scan', unit='km/h', above=0.0,
                                 maximum=_TOP_SPEED_KMH)
    step_kmh: float = setting(5.0, 'scan step', unit='km/h', above=0.0)
    tolerance_kmh: float = setting(0.1, 'bisection to this width', unit='km/h', above=0.0)

    @classmethod
    def source_name(cls) -> str:
        return 'limits'

    def check_together(self) -> None:
        for name, terrain in (('random_terrain', 'random'), ('obstacle', 'obstacle')):
            text = getattr(self, name)
            if text:
                criterion = _criterion(text, f'limits: {name}')
                if criterion.terrain != terrain:
                    raise SpecError(f'limits: {name}: {criterion.name} applies to '
                                    f'{criterion.terrain} terrain, not to {terrain} terrain')
        try:
            self.scan().validate({'lowest_kmh': 'limits: lowest_kmh',
                                  'highest_kmh': 'limits: highest_kmh',
                                  'step_kmh': 'limits: step_kmh',
                                  'tolerance_kmh': 'limits: tolerance_kmh'})
        except RideLimitError as exc:
            raise SpecError(str(exc)) from None

    def scan(self) -> SpeedScan:
        return SpeedScan(self.lowest_kmh, self.highest_kmh, self.step_kmh, self.tolerance_kmh)

    def criterion(self, terrain: str) -> Criterion | None:
        text = self.random_terrain if terrain == 'random' else self.obstacle
        return _criterion(text, terrain) if text else None


@dataclass(frozen=True)
class RunSettings(Settings):
    """How each case is computed and how the cases are batched."""

    points: int = setting(DEFAULT_POINTS, 'random roads: spatial frequencies of the '
                          'integration grid', minimum=16, maximum=200_000)
    lowpass_hz: float = setting(30.0, 'obstacles: Butterworth low-pass before the peak (0: '
                                'none)', unit='Hz', minimum=0.0)
    lowpass_order: int = setting(4, 'obstacles: low-pass order', minimum=1, maximum=12)
    batch_size: int = setting(20, 'cases per task (see docs/campaigns/README.md)', minimum=1,
                              maximum=10_000)

    @classmethod
    def source_name(cls) -> str:
        return 'run'

    def peak_filter(self) -> PeakFilter:
        return PeakFilter(self.lowpass_hz, self.lowpass_order, True)


def _criterion(text: str, label: str) -> Criterion:
    try:
        return parse_criterion(text, label)
    except RideLimitError as exc:
        raise SpecError(str(exc)) from None


@dataclass(frozen=True)
class SweepCase:
    """One case: figures of ``vehicle`` at ``speed_kmh`` on one terrain, and its limit.

    Exactly one of ``road`` (random terrain) and ``obstacle_height_m`` is set. ``limit`` is
    the speed-free limit case of the same vehicle and terrain, or None.
    """

    vehicle: VehicleSpec
    speed_kmh: float
    road: RandomRoad | None = None
    obstacle_height_m: float | None = None
    points: int = DEFAULT_POINTS
    peak_filter: PeakFilter = PeakFilter()
    run: ObstacleRun = ObstacleRun()
    limit: RandomRoadCase | ObstacleCase | None = None

    @property
    def terrain(self) -> str:
        return 'random' if self.road is not None else 'obstacle'

    def key(self) -> str:
        """A hash of the case's canonical form (equal cases, equal keys, any process)."""
        text = json.dumps([CASE_FORMAT, _canonical(self)], sort_keys=True,
                          separators=(',', ':'))
        return hashlib.sha256(text.encode()).hexdigest()[:24]


def _canonical(value: Any) -> Any:
    """Plain JSON of nested frozen dataclasses; floats as their exact repr."""
    if is_dataclass(value):
        return {'__type__': type(value).__name__,
                **{f.name: _canonical(getattr(value, f.name)) for f in fields(value)}}
    if isinstance(value, (tuple, list)):
        return [_canonical(v) for v in value]
    if isinstance(value, float):
        return float.hex(value) if math.isfinite(value) else repr(value)
    return value


@dataclass(frozen=True)
class Campaign:
    """A validated campaign file."""

    path: Path
    name: str
    axes: Axes
    limits: RideLimitSection | None
    run: RunSettings

    def vehicles(self) -> list[VehicleSpec]:
        def values(axis: tuple) -> tuple:
            return axis or (None,)

        return [VehicleSpec(preset=self._preset(p), input_mode=m, seat_stiffness=k,
                            seat_damping=c, seat_x=x)
                for p, m, k, c, x in itertools.product(
                    self.axes.preset, self.axes.input_mode, values(self.axes.seat_stiffness),
                    values(self.axes.seat_damping), values(self.axes.seat_x))]

    def _preset(self, preset: str) -> str:
        if preset in PRESETS or Path(preset).is_absolute():
            return preset
        return str((self.path.parent / preset).resolve())

    def terrains(self) -> list[RandomRoad | float]:
        return ([RandomRoad.from_class(c) for c in self.axes.road_class]
                + [RandomRoad.from_rms(r) for r in self.axes.rms_elevation_m]
                + list(self.axes.obstacle_height_m))

    def size(self) -> int:
        return len(self.vehicles()) * len(self.terrains()) * len(self.axes.speed_kmh)

    def cases(self) -> list[SweepCase]:
        """The grid, in order (speed innermost)."""
        peak_filter = self.run.peak_filter()
        out = []
        for vehicle in self.vehicles():
            for terrain in self.terrains():
                limit = self._limit_case(vehicle, terrain, peak_filter)
                for speed in self.axes.speed_kmh:
                    if isinstance(terrain, RandomRoad):
                        out.append(SweepCase(vehicle, speed, road=terrain,
                                             points=self.run.points, limit=limit))
                    else:
                        out.append(SweepCase(vehicle, speed, obstacle_height_m=terrain,
                                             peak_filter=peak_filter, limit=limit))
        return out

    def _limit_case(self, vehicle, terrain, peak_filter):
        if self.limits is None:
            return None
        if isinstance(terrain, RandomRoad):
            criterion = self.limits.criterion('random')
            return None if criterion is None else RandomRoadCase(
                vehicle=vehicle, road=terrain, criterion=criterion, scan=self.limits.scan(),
                points=self.run.points)
        criterion = self.limits.criterion('obstacle')
        return None if criterion is None else ObstacleCase(
            vehicle=vehicle, height_m=terrain, criterion=criterion, scan=self.limits.scan(),
            peak_filter=peak_filter)

    def describe(self) -> dict:
        return {'name': self.name, 'path': str(self.path), 'axes': self.axes.to_dict(),
                'limits': None if self.limits is None else self.limits.to_dict(),
                'run': self.run.to_dict(), 'cases': self.size()}


def load_campaign(path: str | Path, batch_size: int | None = None) -> Campaign:
    """Read and validate a campaign file (errors: :class:`CampaignError`, one line)."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except FileNotFoundError:
        raise CampaignError(f'{path}: no such campaign file') from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CampaignError(f'{path}: cannot read the campaign file ({exc})') from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}' if mark is not None else ''
        problem = getattr(exc, 'problem', None) or 'invalid YAML'
        raise CampaignError(f'{path}: not valid YAML{where}: {problem}') from None
    return campaign_from_mapping(document, path, batch_size)


def campaign_from_mapping(document: Any, path: str | Path = 'campaign',
                          batch_size: int | None = None) -> Campaign:
    path = Path(path)
    if not isinstance(document, dict):
        raise CampaignError(f'{path}: expected a mapping with the sections '
                            f'{", ".join(SECTIONS)}, got {type(document).__name__}')
    unknown = [key for key in document if key not in SECTIONS]
    if unknown:
        raise CampaignError(f'{path}: unknown section(s) '
                            f'{unknown_keys_message(unknown, SECTIONS)}; expected '
                            f'{", ".join(SECTIONS)}')
    if 'axes' not in document:
        raise CampaignError(f'{path}: axes: missing; expected a mapping of axis names to '
                            'lists of values (speed_kmh, road_class, ...)')
    name = document.get('name', path.stem)
    if not isinstance(name, str):
        raise CampaignError(f'{path}: name: expected a text, got {name!r}')
    try:
        axes = from_mapping(Axes, _lists(document['axes']), source='axes').check_terrain()
        limits = (None if document.get('limits', None) is None and 'limits' not in document
                  else from_mapping(RideLimitSection, _nulls(document.get('limits') or {}),
                                    source='limits'))
        run = from_mapping(RunSettings, document.get('run') or {}, source='run')
        if batch_size is not None:
            run = run.replace(batch_size=batch_size)
    except SpecError as exc:
        raise CampaignError(f'{path}: {exc}') from None
    except TypeError as exc:                       # a mapping where a list was expected ...
        raise CampaignError(f'{path}: {exc}') from None
    campaign = Campaign(path, name, axes, limits, run)
    if campaign.size() > MAX_CASES:
        raise CampaignError(f'{path}: axes: {campaign.size()} cases, over the {MAX_CASES} a '
                            'campaign may hold; split it')
    labels = {'preset': 'axes: preset', 'seat_stiffness': 'axes: seat_stiffness',
              'seat_damping': 'axes: seat_damping', 'seat_x': 'axes: seat_x',
              'input_mode': 'axes: input_mode'}
    for vehicle in campaign.vehicles():
        try:
            vehicle.validate(labels)
        except ValueError as exc:
            raise CampaignError(f'{path}: {exc}') from None
    return campaign


def _lists(values: Any) -> Any:
    """A scalar axis value is a one-value axis (``speed_kmh: 40``)."""
    if not isinstance(values, dict):
        return values
    return {key: value if isinstance(value, (list, tuple)) else [value]
            for key, value in values.items()}


def _nulls(values: Any) -> Any:
    """``random_terrain: null`` (or false) means no limit there, as ``''`` does."""
    if not isinstance(values, dict):
        return values
    return {key: '' if key in ('random_terrain', 'obstacle') and value in (None, False)
            else value for key, value in values.items()}


def campaign_json_schema() -> dict:
    """JSON Schema of the campaign file (docs/schemas/campaign.schema.json)."""

    def section(cls, title):
        schema = json_schema(cls, title)
        del schema['$schema']
        return schema

    axes = section(Axes, 'axes')
    for item in axes['properties'].values():       # a scalar is a one-value axis
        values = {key: item.pop(key) for key in list(item) if key not in ('default',
                                                                         'description')}
        item['anyOf'] = [values, values['items']]
    axes['anyOf'] = [{'required': [name]} for name in
                     ('road_class', 'rms_elevation_m', 'obstacle_height_m')]
    limits = section(RideLimitSection, 'limits')
    for name in ('random_terrain', 'obstacle'):
        limits['properties'][name]['type'] = ['string', 'null']
    return {'$schema': 'https://json-schema.org/draft/2020-12/schema',
            'title': 'afv-ride sweep campaign', 'type': 'object', 'required': ['axes'],
            'properties': {'name': {'type': 'string'}, 'axes': axes,
                           'limits': {'anyOf': [limits, {'type': 'null'}]},
                           'run': section(RunSettings, 'run')},
            'additionalProperties': False}
