"""Model parameters: YAML presets loaded into typed, validated dataclasses.

The YAML files under ``presets/`` are the single source of truth. ``paper`` is the
seed paper's Tables 1 and 3 as printed; ``plausible`` swaps the Table 3 suspension
stiffness and damping (ERRATA 8). All values are SI.

Sign conventions: wheel and seat positions are signed distances ahead of the chassis
c.g. (x forward, REP 103). The chassis pitch ``theta`` follows the paper: the chassis
point at x moves by ``Y + x * theta`` (positive theta = nose up).
"""
from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from afv_interfaces.errors import InputError, check_positive

N_WHEELS = 7
PRESETS = ('paper', 'plausible')
#: Upper limits of the seat suspension overrides (with_seat, the dynamics node's ranges).
SEAT_STIFFNESS_MAX = 1e8       # Kp, N/m
SEAT_DAMPING_MAX = 1e7         # Cp, N s/m
_ELEMENT = {'stiffness': None, 'damping': None}
#: A bump or rebound stop (non-linear model only): clearance from static equilibrium (m),
#: stiffness at contact (N/m) and cubic stiffening (N/m^3).
_STOP = {'clearance': None, 'stiffness': None, 'cubic_stiffness': None}
#: Road-wheel suspension: the linear K, C and, for the non-linear model only, optional
#: separate jounce and rebound damping (N s/m; absent: ``damping`` both ways).
_SUSPENSION = {'stiffness': None, 'damping': None, 'jounce_damping': None,
               'rebound_damping': None}
#: Every key of a parameter file (None: a leaf); other keys are refused.
SCHEMA: dict[str, Any] = {
    'name': None, 'description': None,
    'occupant': {
        'masses': {'head': None, 'upper_torso': None, 'lower_torso': None,
                   'thigh_pelvis': None},
        'head_neck': _ELEMENT, 'upper_lower_torso': _ELEMENT, 'upper_torso_thigh': _ELEMENT,
        'lower_torso_thigh': _ELEMENT, 'thigh_seat': _ELEMENT,
    },
    'vehicle': {
        'chassis_mass': None, 'pitch_inertia': None,
        'seat': {'mass': None, 'stiffness': None, 'damping': None, 'x': None},
        'wheels': {'positions': None, 'mass': None, 'suspension': _SUSPENSION,
                   'track': _ELEMENT, 'bump_stop': _STOP, 'rebound_stop': _STOP},
        'gravity': None,
    },
}

#: Keys of SCHEMA the packaged presets leave out (their absence has a stated meaning).
OPTIONAL_KEYS = frozenset({'vehicle.wheels.suspension.jounce_damping',
                           'vehicle.wheels.suspension.rebound_damping'})


class ParameterFileError(InputError):
    """A parameter file is missing a key or holds a value outside its domain."""


@dataclass(frozen=True)
class SpringDamper:
    """A linear spring (N/m) in parallel with a viscous damper (N s/m)."""

    stiffness: float
    damping: float


@dataclass(frozen=True)
class StopParams:
    """A suspension stop (non-linear model): it engages ``clearance`` m of travel from static
    equilibrium and then pushes back with k d + k3 d^3 (d: travel past the clearance, m).
    """

    clearance: float          # m from static equilibrium (inf: no stop)
    stiffness: float          # k, N/m
    cubic_stiffness: float    # k3, N/m^3

    def force(self, penetration: np.ndarray) -> np.ndarray:
        """Stop force (N, >= 0) at ``penetration`` m past the clearance (<= 0: none)."""
        d = np.maximum(penetration, 0.0)
        return d * (self.stiffness + self.cubic_stiffness * d * d)

    def energy(self, penetration: np.ndarray) -> np.ndarray:
        """Energy stored in the stop (J) at ``penetration``."""
        d = np.maximum(penetration, 0.0)
        return d * d * (0.5 * self.stiffness + 0.25 * self.cubic_stiffness * d * d)


#: No stop: what a parameter file without ``bump_stop`` / ``rebound_stop`` means.
NO_STOP = StopParams(math.inf, 0.0, 0.0)


@dataclass(frozen=True)
class OccupantParams:
    """4-dof seated human (paper Table 1, from Abbas et al.)."""

    head_mass: float                    # mh
    upper_torso_mass: float             # mut
    lower_torso_mass: float             # mlt
    thigh_pelvis_mass: float            # mth
    head_neck: SpringDamper             # Kh, Ch: head - upper torso
    upper_lower_torso: SpringDamper     # Kut, Cut: upper torso - lower torso
    upper_torso_thigh: SpringDamper     # Ktth, Ctth: upper torso - thigh/pelvis
    lower_torso_thigh: SpringDamper     # Klt, Clt: lower torso - thigh/pelvis
    thigh_seat: SpringDamper            # Kth, Cth: thigh/pelvis - seat (cushion)

    @property
    def total_mass(self) -> float:
        return (self.head_mass + self.upper_torso_mass + self.lower_torso_mass
                + self.thigh_pelvis_mass)


@dataclass(frozen=True)
class VehicleParams:
    """10-dof in-plane tracked vehicle with crew seat (paper Table 3)."""

    chassis_mass: float                        # M
    pitch_inertia: float                       # Iy
    seat_mass: float                           # mp
    seat: SpringDamper                         # Kp, Cp
    seat_x: float                              # Xp, ahead of the c.g. (m)
    wheel_positions: tuple[float, ...]         # signed l1..l7, ahead of the c.g. (m)
    wheel_masses: tuple[float, ...]            # mw1..mw7
    suspension: tuple[SpringDamper, ...]       # K1..K7, C1..C7
    track: tuple[SpringDamper, ...]            # Kw1..Kw7, Cw1..Cw7
    gravity: float = 9.81                      # g
    # Non-linear model only (the linear model ignores them).
    bump_stop: StopParams = NO_STOP            # jounce stop, same at every station
    rebound_stop: StopParams = NO_STOP         # rebound stop
    jounce_damping: tuple[float, ...] | None = None    # N s/m per wheel (None: suspension C)
    rebound_damping: tuple[float, ...] | None = None   # N s/m per wheel (None: suspension C)


@dataclass(frozen=True)
class ModelParams:
    """Everything the 14-dof vehicle-occupant model needs."""

    name: str
    description: str
    occupant: OccupantParams
    vehicle: VehicleParams
    source: str = '<memory>'

    def seat_x_range(self) -> tuple[float, float]:
        """Where the seat may be (m ahead of the c.g.): from the rear to the front road wheel."""
        positions = self.vehicle.wheel_positions
        return min(positions), max(positions)

    def with_seat(self, stiffness: float | None = None, damping: float | None = None,
                  x: float | None = None, *,
                  labels: Mapping[str, str] | None = None) -> ModelParams:
        """A copy with the seat suspension (Kp, Cp) and/or position (Xp) replaced.

        Kp in (0, SEAT_STIFFNESS_MAX], Cp in (0, SEAT_DAMPING_MAX], Xp on the hull
        (:meth:`seat_x_range`). Errors name ``override: seat_x (Xp, m)``, or
        ``labels['seat_x']`` etc. when given (the CLI's option names).
        """
        v = self.vehicle
        labels = labels or {}

        def name(field: str, symbol: str) -> str:
            return labels.get(field, f'override: {field} ({symbol})')

        seat = SpringDamper(
            v.seat.stiffness if stiffness is None else _check_override(
                stiffness, name('seat_stiffness', 'Kp, N/m'), 'Kp', SEAT_STIFFNESS_MAX, 'N/m'),
            v.seat.damping if damping is None else _check_override(
                damping, name('seat_damping', 'Cp, N s/m'), 'Cp', SEAT_DAMPING_MAX, 'N s/m'))
        seat_x = v.seat_x
        if x is not None:
            seat_x = _check_seat_x(x, name('seat_x', 'Xp, m'), self.seat_x_range(),
                                   f'of {self.name!r}')
        return dataclasses.replace(
            self, vehicle=dataclasses.replace(v, seat=seat, seat_x=seat_x))

    def with_cushion(self, stiffness: float | None = None,
                     damping: float | None = None) -> ModelParams:
        """A copy with the thigh/pelvis-to-seat element (Kth, Cth) replaced."""
        o = self.occupant
        where = 'override'
        cushion = SpringDamper(
            o.thigh_seat.stiffness if stiffness is None else _check_positive(
                stiffness, 'cushion_stiffness (Kth, N/m)', where),
            o.thigh_seat.damping if damping is None else _check_positive(
                damping, 'cushion_damping (Cth, N s/m)', where))
        return dataclasses.replace(self, occupant=dataclasses.replace(o, thigh_seat=cushion))


def _check_finite(value: Any, key: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterFileError(f'{source}: {key}: expected a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value):
        raise ParameterFileError(f'{source}: {key}: expected a finite number, got {value!r}')
    return value


def _check_positive(value: Any, key: str, source: str) -> float:
    return check_positive(value, key, error=ParameterFileError, source=source)


def _check_override(value: Any, name: str, symbol: str, high: float, unit: str) -> float:
    """A seat override in (0, high]; errors start with ``name``."""
    rule = f'0 < {symbol} <= {high:g} {unit}'
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterFileError(f'{name}: expected a number, {rule}, got {value!r}')
    number = float(value)
    if not (math.isfinite(number) and 0.0 < number <= high):
        raise ParameterFileError(f'{name}: expected {rule}, got {number:g}')
    return number


def _check_seat_x(value: Any, name: str, hull: tuple[float, float], whose: str) -> float:
    """Xp on the hull (``hull`` = rear, front wheel position); errors start with ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterFileError(f'{name}: expected a number, got {value!r}')
    number = float(value)
    rear, front = hull
    if not (math.isfinite(number) and rear <= number <= front):
        raise ParameterFileError(
            f'{name}: expected a seat position on the hull, {rear:g} <= Xp <= {front:g} m '
            f'(between the rear and front road wheels {whose}), got {number:g}')
    return number


def _check_keys(tree: Any, schema: Mapping[str, Any], source: str, prefix: str = '') -> None:
    """Refuse a key the schema does not know, naming the closest known one (a typo such as
    ``chassis_masss`` would otherwise be ignored, the file's value silently unused).
    """
    if not isinstance(tree, Mapping):
        return      # a wrong type is reported where the value is read
    for key, value in tree.items():
        path = f'{prefix}{key}'
        if key not in schema:
            known = [str(k) for k in schema]
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = (f'did you mean {prefix + close[0]!r}?' if close
                    else f'expected one of {", ".join(known)}')
            raise ParameterFileError(f'{source}: unknown key {path!r}; {hint}')
        if schema[key] is not None:
            _check_keys(value, schema[key], source, f'{path}.')


def _get(tree: Mapping[str, Any], path: str, source: str) -> Any:
    node: Any = tree
    walked = []
    for part in path.split('.'):
        walked.append(part)
        if not isinstance(node, Mapping) or part not in node:
            raise ParameterFileError(f'{source}: missing key {".".join(walked)!r}')
        node = node[part]
    return node


def _positive(tree: Mapping[str, Any], path: str, source: str) -> float:
    return _check_positive(_get(tree, path, source), path, source)


def _element(tree: Mapping[str, Any], path: str, source: str) -> SpringDamper:
    return SpringDamper(_positive(tree, f'{path}.stiffness', source),
                        _positive(tree, f'{path}.damping', source))


def _per_wheel(tree: Mapping[str, Any], path: str, source: str) -> tuple[Any, ...]:
    """A value given once for all wheels or as a list of seven."""
    value = _get(tree, path, source)
    if isinstance(value, list):
        if len(value) != N_WHEELS:
            raise ParameterFileError(
                f'{source}: {path}: expected {N_WHEELS} values (one per wheel), got {len(value)}')
        return tuple(value)
    return (value,) * N_WHEELS


def _wheel_elements(tree: Mapping[str, Any], path: str, source: str) -> tuple[SpringDamper, ...]:
    k = _per_wheel(tree, f'{path}.stiffness', source)
    c = _per_wheel(tree, f'{path}.damping', source)
    return tuple(SpringDamper(_check_positive(ki, f'{path}.stiffness[{i}]', source),
                              _check_positive(ci, f'{path}.damping[{i}]', source))
                 for i, (ki, ci) in enumerate(zip(k, c, strict=True)))


def _stop(tree: Mapping[str, Any], path: str, source: str) -> StopParams:
    """An optional stop: absent, no stop (infinite clearance)."""
    wheels = _get(tree, 'vehicle.wheels', source)
    if path.rsplit('.', 1)[1] not in wheels:
        return NO_STOP
    return StopParams(_positive(tree, f'{path}.clearance', source),
                      _positive(tree, f'{path}.stiffness', source),
                      _check_finite_nonnegative(_get(tree, f'{path}.cubic_stiffness', source),
                                                f'{path}.cubic_stiffness', source))


def _check_finite_nonnegative(value: Any, key: str, source: str) -> float:
    number = _check_finite(value, key, source)
    if number < 0.0:
        raise ParameterFileError(f'{source}: {key}: expected a number >= 0, got {number:g}')
    return number


def _optional_damping(tree: Mapping[str, Any], key: str, source: str
                      ) -> tuple[float, ...] | None:
    """``vehicle.wheels.suspension.<key>`` per wheel, or None when absent."""
    path = f'vehicle.wheels.suspension.{key}'
    suspension = _get(tree, 'vehicle.wheels.suspension', source)
    if not isinstance(suspension, Mapping) or key not in suspension:
        return None
    return tuple(_check_positive(c, f'{path}[{i}]', source)
                 for i, c in enumerate(_per_wheel(tree, path, source)))


def params_from_dict(tree: Any, source: str = '<dict>') -> ModelParams:
    """Build and validate :class:`ModelParams` from a parsed YAML tree."""
    if not isinstance(tree, Mapping):
        raise ParameterFileError(f'{source}: expected a mapping at the top level, '
                                 f'got {type(tree).__name__}')
    _check_keys(tree, SCHEMA, source)
    occupant = OccupantParams(
        head_mass=_positive(tree, 'occupant.masses.head', source),
        upper_torso_mass=_positive(tree, 'occupant.masses.upper_torso', source),
        lower_torso_mass=_positive(tree, 'occupant.masses.lower_torso', source),
        thigh_pelvis_mass=_positive(tree, 'occupant.masses.thigh_pelvis', source),
        head_neck=_element(tree, 'occupant.head_neck', source),
        upper_lower_torso=_element(tree, 'occupant.upper_lower_torso', source),
        upper_torso_thigh=_element(tree, 'occupant.upper_torso_thigh', source),
        lower_torso_thigh=_element(tree, 'occupant.lower_torso_thigh', source),
        thigh_seat=_element(tree, 'occupant.thigh_seat', source),
    )
    positions_raw = _get(tree, 'vehicle.wheels.positions', source)
    if not isinstance(positions_raw, list) or len(positions_raw) != N_WHEELS:
        raise ParameterFileError(f'{source}: vehicle.wheels.positions: expected a list of '
                                 f'{N_WHEELS} signed distances (m), got {positions_raw!r}')
    positions = tuple(_check_finite(x, f'vehicle.wheels.positions[{i}]', source)
                      for i, x in enumerate(positions_raw))
    if any(a <= b for a, b in zip(positions, positions[1:], strict=False)):
        raise ParameterFileError(f'{source}: vehicle.wheels.positions: expected wheel 1 at the '
                                 f'front and strictly decreasing positions, got {positions_raw!r}')
    vehicle = VehicleParams(
        chassis_mass=_positive(tree, 'vehicle.chassis_mass', source),
        pitch_inertia=_positive(tree, 'vehicle.pitch_inertia', source),
        seat_mass=_positive(tree, 'vehicle.seat.mass', source),
        seat=SpringDamper(_positive(tree, 'vehicle.seat.stiffness', source),
                          _positive(tree, 'vehicle.seat.damping', source)),
        seat_x=_check_seat_x(_get(tree, 'vehicle.seat.x', source), f'{source}: vehicle.seat.x',
                             (min(positions), max(positions)), 'in vehicle.wheels.positions'),
        wheel_positions=positions,
        wheel_masses=tuple(_check_positive(m, f'vehicle.wheels.mass[{i}]', source) for i, m in
                           enumerate(_per_wheel(tree, 'vehicle.wheels.mass', source))),
        suspension=_wheel_elements(tree, 'vehicle.wheels.suspension', source),
        track=_wheel_elements(tree, 'vehicle.wheels.track', source),
        gravity=_positive(tree, 'vehicle.gravity', source),
        bump_stop=_stop(tree, 'vehicle.wheels.bump_stop', source),
        rebound_stop=_stop(tree, 'vehicle.wheels.rebound_stop', source),
        jounce_damping=_optional_damping(tree, 'jounce_damping', source),
        rebound_damping=_optional_damping(tree, 'rebound_damping', source),
    )
    name = str(tree.get('name', Path(source).stem))
    return ModelParams(name=name, description=str(tree.get('description', '')),
                       occupant=occupant, vehicle=vehicle, source=source)


def load_params(path: str | Path) -> ModelParams:
    """Load a YAML parameter file; errors name the file and the key."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise ParameterFileError(f'{path}: cannot read parameter file: {exc.strerror}') from exc
    except UnicodeDecodeError as exc:
        raise ParameterFileError(f'{path}: cannot read parameter file: not UTF-8 text '
                                 f'({exc.reason} at byte {exc.start}); expected a YAML '
                                 'parameter file') from None
    try:
        tree = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ParameterFileError(f'{path}: not valid YAML: {exc}') from exc
    return params_from_dict(tree, source=str(path))


def preset_path(name: str) -> Path:
    """The packaged YAML file of a named preset."""
    if name not in PRESETS:
        raise ParameterFileError(f'unknown preset {name!r}: expected one of {", ".join(PRESETS)} '
                                 'or a path to a YAML parameter file')
    return Path(str(resources.files('afv_dynamics.model') / 'presets' / f'{name}.yaml'))


def load_preset(name_or_path: str | Path = PRESETS[1]) -> ModelParams:
    """Load a named preset (``paper``, ``plausible``: the default, as
    ``afv_dynamics.settings.DEFAULT_PRESET``) or a YAML file path.
    """
    text = str(name_or_path)
    if text in PRESETS:
        return load_params(preset_path(text))
    if not Path(text).exists() and not text.endswith(('.yaml', '.yml')):
        preset_path(text)  # raises the 'unknown preset' error
    return load_params(text)
