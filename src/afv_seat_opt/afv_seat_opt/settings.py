"""The seat optimiser's requests as typed settings: one source for every default and check.

One settings class per method, keyed in :data:`REQUEST_TYPES` by the ``method`` a request
names:

* :class:`ClosedFormRequest`, ``invariant-closed-form``: method 1, eq 17;
* :class:`InvariantGaRequest`, ``invariant-ga``: method 2, eqs 18-23;
* :class:`ComfortRequest`, ``comfort``: ISO 2631-1 comfort of the 14-dof model;

The ``ride-limit`` method of ``afv-ride seat-opt`` builds on these classes but lives in
afv_ride (:mod:`afv_mobility.ride_limits.seat_settings`): it needs the ride-limit core, which
afv_seat_opt may not import; the node and the request schema do not know it.

Each field owns its default, unit, range and description; the paper's values come from
:mod:`afv_seat_opt.paper` (the same objects), cited in each class's docstring. Paper symbols
(ms, mt, Ks, Cs, Kt, Kp, Cp, Kth, Cth) appear in descriptions; names are spelled out with
unit suffixes. Generated from these classes, and nowhere written again:

* the options of ``afv-ride seat-opt METHOD`` (``--travel-limit-m``, ...);
* the ROS parameters of the seat_optimiser node, ``METHOD_NAMESPACE.name``
  (``comfort.travel_limit_m``, ``invariant_ga.population``, ...);
* the JSON schema of a request, :func:`request_schema`, kept in
  ``docs/schemas/seat_opt_request.schema.json`` (``python -m afv_seat_opt.settings`` prints it).

A request as JSON is ``{"method": "comfort", "travel_limit_m": 0.02, ...}``: the method and
any of its settings (:func:`parse_request`, :func:`request_dict`). The run defaults these
share with ``afv-ride simulate``/``ride`` (preset, road class, sample rate) are the run
settings' own objects (:class:`afv_dynamics.settings.ModelSettings`,
:class:`afv_terrain.run.TerrainSettings`). No optimiser is imported, so that the CLI's
``--help`` loads none.
"""
from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from afv_dynamics.settings import ModelSettings
from afv_interfaces.specs import (
    Settings,
    SpecError,
    field,
    from_tagged_mapping,
    setting,
    tagged_json_schema,
)
from afv_seat_opt.paper import (
    PAPER_BOUNDS,
    PAPER_GA_SETTINGS,
    PAPER_NOMINAL,
    PAPER_TRACK_SPEED_KMH,
    PAPER_WEIGHTS,
)
from afv_terrain.profiles.iso8608 import ROAD_CLASSES
from afv_terrain.run import TerrainSettings

ROADS = ('paper-track', 'iso8608')
BASES = ('track', 'floor')
#: Eq 17's damping: the corrected (ms + mt)^4 and the printed (ms mt)^4 (ERRATA 1).
FORMULAS = ('corrected', 'as-printed')
ALGORITHMS = ('ga', 'de')
LOCATIONS = ('seat', 'head')
#: Order of the method-2 design variables (as eq 23 lists them).
METHOD2_VARIABLES = ('ms', 'mt', 'Cs', 'Ks', 'Kt')
COMFORT_VARIABLES = ('seat_stiffness', 'seat_damping', 'cushion_stiffness', 'cushion_damping')
#: The seed of a search when none is given (any fixed value: runs are reproducible).
DEFAULT_SEED = 1


def default_of(cls: type[Settings], name: str) -> Any:
    """The default of setting ``name`` of ``cls`` (the spec's own object)."""
    return field(cls, name).default


def check_bound_pairs(settings: Settings, names: Mapping[str, str]) -> None:
    """Refuse a ``(low, high)`` setting of ``settings`` (by field name) with low > high."""
    for name in names.values():
        low, high = getattr(settings, name)
        if low > high:
            raise SpecError(f'{name}: lower bound {low:g} is above upper bound {high:g}')


@dataclass(frozen=True)
class RoadSettings(Settings):
    """The model and road of every method (comfort's search; the invariant methods'
    before/after run). Defaults: the paper's track at its 40 km/h (section 3.2).
    """

    preset: str = setting(
        field(ModelSettings, 'preset').default, "14-dof model parameters: 'paper' (Tables 1 "
        "and 3 as printed), 'plausible' (Table 3 suspension stiffness and damping swapped, "
        'ERRATA 8) or a YAML file (comfort; the floor base of the invariant methods)')
    road: str = setting(
        ROADS[0], "'paper-track' (section 3.2: two (1 - cos) waves, A' = 0.15 m, pitch 4 m) or "
        "'iso8608' (a random road of road_class)", choices=ROADS)
    speed_kmh: float = setting(PAPER_TRACK_SPEED_KMH, 'vehicle speed (section 3.2)',
                               unit='km/h', above=0.0)
    road_class: str = setting(field(TerrainSettings, 'road_class').default,
                              'ISO 8608 class of the iso8608 road', choices=ROAD_CLASSES)


@dataclass(frozen=True)
class InvariantRunSettings(RoadSettings):
    """The 2-dof before/after run of the invariant methods (Figs 8(a) and 9)."""

    base: str = setting(
        BASES[0], "base of the 2-dof model: 'track' (the road applied directly to the seat "
        "spring, as the paper did, ERRATA 11) or 'floor' (the chassis floor under the seat "
        'from the 14-dof model of preset)', choices=BASES)
    road_seed: int = setting(0, 'seed of the iso8608 road realisation', minimum=0)
    duration_s: float | None = setting(
        None, 'length of the before/after run (none: the crossing plus 3 s on the paper '
        'track, 10 s on iso8608)', unit='s', above=0.0, maximum=3600.0)
    sample_rate_hz: float = setting(field(TerrainSettings, 'sample_rate_hz').default,
                                    'sample rate of the before/after run', unit='Hz',
                                    above=0.0, maximum=100000.0)


@dataclass(frozen=True)
class ClosedFormRequest(InvariantRunSettings):
    """Method 1 (eq 17): Ks' = Kt ms mt / (ms + mt)^2 and Cs' of the 2-dof model (Fig. 2).

    Defaults: the nominal ms = 61 kg, mt = 10 kg, Kt = 90000 N/m of section 3.3.1, which
    give section 4.4.1's Ks' = 10891 N/m, Cs' = 806.94 N s/m with the corrected formula.
    """

    method: ClassVar[str] = 'invariant-closed-form'
    parameter_namespace: ClassVar[str] = 'invariant_closed_form'
    summary: ClassVar[str] = "method 1, eq 17: closed-form Ks', Cs' (both damping formulas)"

    occupant_mass_kg: float = setting(PAPER_NOMINAL['ms'], 'occupant (sprung) mass ms',
                                      unit='kg', above=0.0, maximum=1000.0)
    seat_mass_kg: float = setting(PAPER_NOMINAL['mt'], 'seat (unsprung) mass mt', unit='kg',
                                  above=0.0, maximum=1000.0)
    seat_stiffness_n_per_m: float = setting(
        PAPER_NOMINAL['Kt'], 'seat spring Kt (the seat suspension Kp, ERRATA 11)', unit='N/m',
        above=0.0, maximum=1e9)
    formula: str = setting(
        FORMULAS[0], "Cs' of eq 17 with (ms + mt)^4 ('corrected', gives the paper's 806.94 "
        "N s/m, ERRATA 1) or (ms mt)^4 ('as-printed'); both are reported, this picks the "
        'headline Ks, Cs', choices=FORMULAS)


#: The method-2 bounds by paper symbol.
METHOD2_BOUND_FIELDS = {'ms': 'occupant_mass_bounds_kg', 'mt': 'seat_mass_bounds_kg',
                        'Cs': 'cushion_damping_bounds_n_s_per_m',
                        'Ks': 'cushion_stiffness_bounds_n_per_m',
                        'Kt': 'seat_stiffness_bounds_n_per_m'}


@dataclass(frozen=True)
class InvariantGaRequest(InvariantRunSettings):
    """Method 2 (eqs 18-23): ms, mt, Cs, Ks, Kt minimising F = sum b_i Y_i^2.

    A pymoo GA (or scipy differential evolution) on log10 F, then a bounded least-squares
    polish (ERRATA 10). Defaults: the eq-23 bounds, b1..b4 = 1 (eq 18) and the GA settings
    of section 3.3.2.1 (population 50, 5000 generations, function tolerance 1e-15; 50
    stall generations is Matlab's default).
    """

    method: ClassVar[str] = 'invariant-ga'
    parameter_namespace: ClassVar[str] = 'invariant_ga'
    summary: ClassVar[str] = 'method 2, eqs 18-23: GA on log10 F + least-squares polish'

    occupant_mass_bounds_kg: tuple[float, ...] = setting(
        PAPER_BOUNDS['ms'], 'bounds of the occupant mass ms (eq 23)', unit='kg', above=0.0,
        length=2)
    seat_mass_bounds_kg: tuple[float, ...] = setting(
        PAPER_BOUNDS['mt'], 'bounds of the seat mass mt (eq 23)', unit='kg', above=0.0,
        length=2)
    cushion_damping_bounds_n_s_per_m: tuple[float, ...] = setting(
        PAPER_BOUNDS['Cs'], 'bounds of the thigh/pelvis-to-seat damping Cs (eq 23)',
        unit='N s/m', above=0.0, length=2)
    cushion_stiffness_bounds_n_per_m: tuple[float, ...] = setting(
        PAPER_BOUNDS['Ks'], 'bounds of the thigh/pelvis-to-seat stiffness Ks (eq 23)',
        unit='N/m', above=0.0, length=2)
    seat_stiffness_bounds_n_per_m: tuple[float, ...] = setting(
        PAPER_BOUNDS['Kt'], 'bounds of the seat spring Kt (eq 23)', unit='N/m', above=0.0,
        length=2)
    weights: tuple[float, ...] = setting(PAPER_WEIGHTS, 'weights b1..b4 of F (eq 18), not all 0',
                                         minimum=0.0, length=4)
    algorithm: str = setting(ALGORITHMS[0], "global search: 'ga' (pymoo) or 'de' (scipy "
                             'differential evolution)', choices=ALGORITHMS)
    population: int = setting(PAPER_GA_SETTINGS['population'], 'population size',
                              minimum=4, maximum=100000)
    generations: int = setting(PAPER_GA_SETTINGS['generations'],
                               'most generations of each global run', minimum=1,
                               maximum=1000000)
    function_tolerance: float = setting(
        PAPER_GA_SETTINGS['tolerance'], 'a run stops when its best log10 F changes by less '
        'than this over stall_generations', minimum=0.0)
    stall_generations: int = setting(PAPER_GA_SETTINGS['stall_generations'],
                                     'generations over which function_tolerance is judged',
                                     minimum=1, maximum=1000000)
    restarts: int = setting(1, 'independent global runs (seeds seed, seed + 1, ...); the '
                            'best is polished', minimum=1, maximum=1000)
    seed: int = setting(DEFAULT_SEED, 'seed of the first global run', minimum=0)

    def check_together(self) -> None:
        check_bound_pairs(self, METHOD2_BOUND_FIELDS)
        if not any(self.weights):
            raise SpecError(f'weights: at least one of b1..b4 must be > 0, got '
                            f'{list(self.weights)!r}')

    @classmethod
    def json_schema_extras(cls) -> dict[str, dict[str, Any]]:
        return {'weights': {'contains': {'exclusiveMinimum': 0}}}

    def bounds(self) -> dict[str, tuple[float, float]]:
        """The eq-23 box by paper symbol (ms, mt, Cs, Ks, Kt)."""
        return {symbol: getattr(self, name) for symbol, name in METHOD2_BOUND_FIELDS.items()}


#: The comfort bounds by design variable.
COMFORT_BOUND_FIELDS = {'seat_stiffness': 'seat_stiffness_bounds_n_per_m',
                        'seat_damping': 'seat_damping_bounds_n_s_per_m',
                        'cushion_stiffness': 'cushion_stiffness_bounds_n_per_m',
                        'cushion_damping': 'cushion_damping_bounds_n_s_per_m'}


@dataclass(frozen=True)
class ComfortRequest(RoadSettings):
    """Comfort (beyond the paper): the seat suspension Kp, Cp (and the cushion Kth, Cth)
    minimising the ISO 2631-1 Wk-weighted r.m.s. a_w of the 14-dof model.

    Subject to the dynamic seat travel |Yp - floor| <= travel_limit_m and the static sag
    of the seat suspension (m_occupant + m_seat) g / Kp <= static_sag_limit_m. No paper
    values: the limits, bounds and search budget are engineering defaults.
    """

    method: ClassVar[str] = 'comfort'
    parameter_namespace: ClassVar[str] = 'comfort'
    summary: ClassVar[str] = ('Kp, Cp (and Kth, Cth) minimising the Wk-weighted r.m.s. of the '
                              '14-dof model under travel and static-sag limits')

    speeds_kmh: tuple[float, ...] = setting(
        (20.0, 30.0, 40.0, 50.0), 'speeds of the iso8608 road (a_w is the r.m.s. over them)',
        unit='km/h', above=0.0, min_length=1)
    location: str = setting('seat', "where a_w is taken: 'seat' (the seat mass) or 'head'",
                            choices=LOCATIONS)
    travel_limit_m: float = setting(0.05, 'limit of the dynamic seat travel |Yp - floor|',
                                    unit='m', above=0.0, maximum=1.0)
    static_sag_limit_m: float = setting(
        0.075, 'limit of the static sag of the seat suspension, (m_occupant + m_seat) g / Kp, '
        'imposed as Kp >= (m_occupant + m_seat) g / limit; an engineering default (a typical '
        'mechanical suspension seat), not a standard; 0 disables', unit='m', minimum=0.0,
        maximum=1.0)
    variables: tuple[str, ...] = setting(
        COMFORT_VARIABLES[:2], 'design variables (the others keep the preset values)',
        choices=COMFORT_VARIABLES, min_length=1, unique=True)
    seat_stiffness_bounds_n_per_m: tuple[float, ...] = setting(
        (5000.0, 200000.0), 'bounds of the seat suspension stiffness Kp', unit='N/m',
        above=0.0, length=2)
    seat_damping_bounds_n_s_per_m: tuple[float, ...] = setting(
        (50.0, 5000.0), 'bounds of the seat suspension damping Cp', unit='N s/m', above=0.0,
        length=2)
    cushion_stiffness_bounds_n_per_m: tuple[float, ...] = setting(
        (10000.0, 150000.0), 'bounds of the cushion stiffness Kth', unit='N/m', above=0.0,
        length=2)
    cushion_damping_bounds_n_s_per_m: tuple[float, ...] = setting(
        (200.0, 5000.0), 'bounds of the cushion damping Cth', unit='N s/m', above=0.0,
        length=2)
    population: int = setting(10, 'differential evolution population per design variable',
                              minimum=2, maximum=10000)
    generations: int = setting(25, 'most differential evolution generations', minimum=1,
                               maximum=100000)
    seed: int = setting(DEFAULT_SEED, 'seed of the search (and of the Pareto front)',
                        minimum=0)
    pareto: bool = setting(False, 'also the NSGA-II front of a_w against seat travel')
    pareto_population: int = setting(24, 'NSGA-II population of the Pareto front', minimum=4,
                                     maximum=10000)
    pareto_generations: int = setting(20, 'NSGA-II generations of the Pareto front',
                                      minimum=1, maximum=100000)

    def check_together(self) -> None:
        check_bound_pairs(self, COMFORT_BOUND_FIELDS)

    def bounds(self) -> dict[str, tuple[float, float]]:
        """The search box of the design variables, by variable name."""
        return {name: getattr(self, COMFORT_BOUND_FIELDS[name]) for name in self.variables}


SeatOptRequest = ClosedFormRequest | InvariantGaRequest | ComfortRequest
#: The request classes by the method they name.
REQUEST_TYPES: dict[str, type[SeatOptRequest]] = {
    cls.method: cls for cls in (ClosedFormRequest, InvariantGaRequest, ComfortRequest)}
METHODS = tuple(REQUEST_TYPES)


def parse_request(values: Mapping[str, Any], source: str = 'request') -> SeatOptRequest:
    """The settings of ``{'method': ..., setting: value, ...}``; :class:`SpecError` names the
    key and what was expected (an unknown or another method's key is refused).
    """
    return from_tagged_mapping(REQUEST_TYPES, values, 'method', source)


def parameter_prefix(request_type: type[SeatOptRequest] | SeatOptRequest) -> str:
    """Where a method's settings live among the node's ROS parameters (``'comfort.'``)."""
    return request_type.parameter_namespace + '.'


def request_dict(request: SeatOptRequest) -> dict[str, Any]:
    """The request as JSON-ready data, ``{'method': ..., every setting}`` (the schema's)."""
    return {'method': request.method, **request.to_dict()}


def request_schema() -> dict[str, Any]:
    """JSON Schema (draft 2020-12) of a request, the contents of
    ``docs/schemas/seat_opt_request.schema.json``.
    """
    return tagged_json_schema(
        REQUEST_TYPES, 'method', 'seat-opt request',
        'A request of the AFV Ride seat optimiser (afv-ride seat-opt METHOD, the '
        'seat_optimiser node\'s request_json). Generated from afv_seat_opt.settings. Checked '
        'by the optimiser but not expressible here: a lower bound above its upper bound, and '
        'comfort\'s static-sag limit against the Kp bounds of the preset.')


def schema_text() -> str:
    """:func:`request_schema` as the file holds it."""
    return json.dumps(request_schema(), indent=2) + '\n'


if __name__ == '__main__':
    print(schema_text(), end='')
