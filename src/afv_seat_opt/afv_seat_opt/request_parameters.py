"""The seat optimiser's request as ROS parameters: defaults, checks, conversion (no rclpy).

The node (:mod:`afv_seat_opt.nodes.seat_optimiser_node`) declares one parameter per
entry of :data:`DEFAULTS`; :func:`check_value` is its on-set validation and
:func:`request_from_values` turns the parameter values into a core request.
"""
from __future__ import annotations

import difflib
import json
import math
from typing import Any

from afv_seat_opt.errors import SeatOptError
from afv_seat_opt.requests import METHODS

RESULT_SERVICE = '/seat_optimiser/get_result'
NODE_NAME = 'seat_optimiser'
M2_VARIABLES = ('ms', 'mt', 'Cs', 'Ks', 'Kt')
COMFORT_VARIABLES = ('seat_stiffness', 'seat_damping', 'cushion_stiffness', 'cushion_damping')

DEFAULTS: dict[str, Any] = {
    'method': 'invariant-ga', 'ms': 61.0, 'mt': 10.0, 'Kt': 90000.0, 'formula': 'corrected',
    'base': 'track', 'road_seed': 0,
    'bounds_ms': [60.0, 62.0], 'bounds_mt': [8.0, 12.0], 'bounds_Cs': [1980.0, 2970.0],
    'bounds_Ks': [39472.0, 59208.0], 'bounds_Kt': [72000.0, 108000.0],
    'weights': [1.0, 1.0, 1.0, 1.0], 'algorithm': 'ga', 'population': 50,
    'generations': 5000, 'restarts': 1, 'seed': 1,
    'preset': 'plausible', 'road': 'paper-track', 'speed_kmh': 40.0,
    'speeds_kmh': [20.0, 30.0, 40.0, 50.0], 'road_class': 'C', 'location': 'seat',
    'travel_limit': 0.05, 'static_sag_limit': 0.075, 'optimise_cushion': False,
    'bounds_seat_stiffness': [5000.0, 200000.0], 'bounds_seat_damping': [50.0, 5000.0],
    'bounds_cushion_stiffness': [10000.0, 150000.0], 'bounds_cushion_damping': [200.0, 5000.0],
    'comfort_population': 10, 'comfort_generations': 25, 'request_json': '',
}
_CHOICES = {'method': METHODS, 'algorithm': ('ga', 'de'), 'road': ('paper-track', 'iso8608'),
            'base': ('track', 'floor'), 'formula': ('corrected', 'as-printed'),
            'location': ('seat', 'head'), 'road_class': tuple('ABCDEFGH')}


def check_value(name: str, value: Any) -> None:
    """Raise :class:`SeatOptError` if ``value`` is not acceptable for parameter ``name``."""
    if name in _CHOICES:
        if value not in _CHOICES[name]:
            raise SeatOptError(f'{name}: expected one of {_CHOICES[name]}, got {value!r}')
    elif name.startswith('bounds_'):
        pair = list(value)
        if len(pair) != 2 or not all(math.isfinite(v) for v in pair):
            raise SeatOptError(f'{name}: expected [low, high], got {pair!r}')
        if pair[0] <= 0:
            raise SeatOptError(f'{name}: expected a positive lower bound, got {pair[0]!r}')
        if pair[0] > pair[1]:
            raise SeatOptError(f'{name}: lower bound {pair[0]!r} is above upper bound '
                               f'{pair[1]!r}')
    elif name in ('ms', 'mt', 'Kt', 'speed_kmh', 'travel_limit'):
        if not (math.isfinite(value) and value > 0):
            raise SeatOptError(f'{name}: expected a positive number, got {value!r}')
    elif name == 'static_sag_limit':
        if not (math.isfinite(value) and value >= 0):
            raise SeatOptError(f'static_sag_limit: expected a number >= 0 (m, 0 disables), '
                               f'got {value!r}')
    elif name == 'weights':
        w = list(value)
        if len(w) != 4 or any(not math.isfinite(v) or v < 0 for v in w) or not any(w):
            raise SeatOptError(f'weights: expected four numbers b1..b4 >= 0, not all 0, '
                               f'got {w!r}')
    elif name == 'speeds_kmh':
        if not list(value) or any(not (math.isfinite(v) and v > 0) for v in value):
            raise SeatOptError(f'speeds_kmh: expected positive speeds, got {list(value)!r}')
    elif name in ('population', 'generations', 'restarts', 'comfort_population',
                  'comfort_generations'):
        if value < 1:
            raise SeatOptError(f'{name}: expected an integer >= 1, got {value!r}')
    elif name in ('seed', 'road_seed'):
        if value < 0:
            raise SeatOptError(f'{name}: expected an integer >= 0, got {value!r}')
    elif name == 'request_json':
        if value:
            try:
                tree = json.loads(value)
            except json.JSONDecodeError as exc:
                raise SeatOptError(f'request_json: not valid JSON: {exc}') from None
            if not isinstance(tree, dict):
                raise SeatOptError('request_json: expected a JSON object')
            unknown = [key for key in tree if key not in REQUEST_KEYS]
            if unknown:
                raise SeatOptError(f'request_json: unknown key(s) {_with_hints(unknown)}; '
                                   f'expected request parameter names')
            for key, item in tree.items():
                check_value(key, item)


#: The keys ``request_json`` may set: every request parameter but itself.
REQUEST_KEYS = tuple(name for name in DEFAULTS if name != 'request_json')


def _with_hints(keys) -> str:
    """'metod' (did you mean 'method'?), ... for the unknown ``keys``."""
    parts = []
    for key in keys:
        close = difflib.get_close_matches(str(key), REQUEST_KEYS, n=1)
        parts.append(f'{key!r}' + (f' (did you mean {close[0]!r}?)' if close else ''))
    return ', '.join(parts)


def request_from_values(values: dict[str, Any]) -> dict[str, Any]:
    """The core request (see :mod:`afv_seat_opt.requests`) from parameter values."""
    values = dict(values)
    if values.get('request_json'):
        check_value('request_json', values['request_json'])   # unknown keys are refused
        values.update(json.loads(values['request_json']))
    method = values['method']
    req: dict[str, Any] = {'method': method, 'seed': int(values['seed'])}
    if method in ('invariant-closed-form', 'invariant-ga'):
        req.update(base=values['base'], preset=values['preset'], road=values['road'],
                   speed_kmh=float(values['speed_kmh']), road_class=values['road_class'],
                   road_seed=int(values['road_seed']))
    if method == 'invariant-closed-form':
        req.update(ms=float(values['ms']), mt=float(values['mt']), Kt=float(values['Kt']),
                   formula=values['formula'])
    elif method == 'invariant-ga':
        req.update(bounds={k: list(values[f'bounds_{k}']) for k in M2_VARIABLES},
                   weights=list(values['weights']), algorithm=values['algorithm'],
                   population=int(values['population']), generations=int(values['generations']),
                   restarts=int(values['restarts']))
    else:
        names = list(COMFORT_VARIABLES if values['optimise_cushion'] else COMFORT_VARIABLES[:2])
        req.update(preset=values['preset'], road=values['road'],
                   speed_kmh=float(values['speed_kmh']),
                   speeds_kmh=[float(v) for v in values['speeds_kmh']],
                   road_class=values['road_class'], location=values['location'],
                   travel_limit=float(values['travel_limit']),
                   static_sag_limit=float(values['static_sag_limit']), variables=names,
                   bounds={k: list(values[f'bounds_{k}']) for k in names},
                   population=int(values['comfort_population']),
                   generations=int(values['comfort_generations']))
    return req


def precheck(req: dict[str, Any]) -> None:
    """Cheap checks before a worker starts (full validation happens in the core)."""
    if req['method'] not in METHODS:
        raise SeatOptError(f'method: expected one of {METHODS}, got {req["method"]!r}')
    for name, pair in (req.get('bounds') or {}).items():
        check_value(f'bounds_{name}', pair)


def describe(name: str) -> str:
    return {
        'method': "'invariant-closed-form' (eq 17), 'invariant-ga' (eqs 18-23), 'comfort'",
        'ms': 'method 1: occupant (sprung) mass ms [kg]',
        'mt': 'method 1: seat (unsprung) mass mt [kg]',
        'Kt': 'method 1: seat spring Kt [N/m]',
        'weights': 'method 2: b1..b4 of eq 18',
        'travel_limit': 'comfort: seat travel limit |Yp - floor| [m] (dynamic stroke)',
        'static_sag_limit': 'comfort: limit of the seat suspension static sag '
                            '(m_occupant + m_seat) g / Kp [m]; 0.075 is an engineering default '
                            '(typical mechanical suspension seat), 0 disables',
        'speed_kmh': 'vehicle speed [km/h] (comfort on the paper track; invariant methods: '
                     'the before/after run)',
        'base': "invariant methods: 2-dof base, 'track' (road applied directly, as the paper) "
                "or 'floor' (chassis floor under the seat from the 14-dof model of preset)",
        'formula': "method 1: 'corrected' ((ms+mt)^4, ERRATA 1) or 'as-printed' ((ms mt)^4)",
        'road_seed': 'invariant methods on iso8608: seed of the road realisation',
        'request_json': 'optional JSON object overriding any request parameter (unknown keys '
                        'are refused)',
    }.get(name, name.replace('_', ' '))
