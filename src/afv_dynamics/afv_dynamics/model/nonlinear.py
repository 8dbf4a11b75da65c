"""Non-linear time-domain model: unilateral track-pad contact, bump and rebound stops.

Elements beyond the linear model (preset keys in ``vehicle.wheels``, see
:class:`~afv_dynamics.model.params.StopParams`):

* **Contact.** The track pad pushes, never pulls: its force is
  ``P_i = max(0, S_i + Kw (a_i - Yw_i) + Cw (da_i/dt - dYw_i/dt))`` with S_i the static
  load (:func:`~afv_dynamics.model.validity.static_wheel_loads`). The contact opens when
  the *total* force would go negative, and closes when it would be positive again.
* **Stops.** With jounce travel j_i = Yw_i - (Y + x_i theta) (from static equilibrium), a
  bump stop pushes the wheel down and the hull up with k d + k3 d^3 once d = j_i - c_bump
  > 0, a rebound stop the other way once d = -j_i - c_rebound > 0.
* **Jounce/rebound damping** (optional): the suspension damper uses ``jounce_damping``
  while dj/dt > 0 and ``rebound_damping`` while dj/dt < 0 instead of C_i.

Stepping. The system is piecewise linear in the contact: for each *contact configuration*
(which wheels are off the ground) the model is linear, the open pads removed with their
road input, and the lost static load S_i added as a constant downward force. Each
configuration is discretised exactly (first-order hold, as the linear
:class:`~afv_dynamics.model.stepper.Stepper`; cached). The stop and damping forces enter
as extra inputs, taken linear over the step (FOH) and iterated to convergence in each step
(fixed point: their gain over one step is ~1e-3). A wheel's configuration for a step is the
one consistent with its pad force at the step's end (an opening or closing inside a step is
placed at its end: the force is continuous through zero there, so the error is O(dt^2)).

Speed. While no wheel is off the ground and no stop or asymmetric damper acts, the
non-linear model *is* the linear one: those stretches run through the linear batch
propagator (:class:`~afv_dynamics.model.batch.LiftedPropagator`, the linear ``simulate``'s)
in windows, and the record is stepped one sample at a time only from the first sample where
the linear solution leaves the linear model's validity, until it has been linear again for
a few steps.

Road velocity. ``velocity_input='sampled'`` (default) drives the pads with the sampled road
velocity, as the linear model does (identical to it where linear).
``'eliminated'`` removes it by a change of state, x~ = x - B_v a, exact for any continuous
road whose slope may be unbounded (a half-round's edges, as the ride-limit obstacle runs);
the sampled velocity is then used only to decide the contact at the samples.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from afv_dynamics.model.assembly import WHEEL0, chassis_point
from afv_dynamics.model.batch import LiftedPropagator
from afv_dynamics.model.discretisation import discretise_foh
from afv_dynamics.model.params import N_WHEELS
from afv_dynamics.model.statespace import (
    MODELS,
    N_STATES,
    VehicleOccupantModel,
    _outputs,
)
from afv_dynamics.model.stepper import SimulationResult, road_inputs
from afv_dynamics.model.validity import StationRows, static_wheel_loads

VELOCITY_INPUTS = ('sampled', 'eliminated')
#: Steps stepped linearly (all wheels down, no stop force) before a batch window resumes.
SETTLE_STEPS = 4
#: First and largest batch window (samples): grows by doubling while the run stays linear.
FIRST_WINDOW, MAX_WINDOW = 256, 65536
#: Convergence of the per-step iteration on the stop/damper forces (N), relative to the
#: largest static wheel load, and the most iterations / contact configurations tried.
FORCE_TOLERANCE = 1e-12
MAX_ITERATIONS = 60
MAX_CONTACT_PASSES = 8


@dataclass(frozen=True)
class _Config:
    """Exact FOH step of one contact configuration: x+ = phi x + now w + nxt w+."""

    known: np.ndarray        # (28, 28 + 2 n_w - 7): of [x, w, w+ (road and constant)]
    nxt_force: np.ndarray    # (28, 7): of the last sample's suspension forces


@dataclass
class NonlinearStats:
    """What the stepper did: samples stepped one by one, batch windows, iterations."""

    stepped: int = 0
    batch_samples: int = 0
    windows: int = 0
    iterations: int = 0
    contact_passes: int = 0
    unconverged: int = 0
    configurations: set[int] = field(default_factory=set)

    def to_dict(self) -> dict:
        return {'stepped_samples': self.stepped, 'batch_samples': self.batch_samples,
                'batch_windows': self.windows, 'iterations': self.iterations,
                'unconverged_steps': self.unconverged,
                'contact_configurations': len(self.configurations)}


@dataclass(frozen=True)
class NonlinearResult(SimulationResult):
    """A :class:`SimulationResult` with the pad loads, suspension forces and stepper stats."""

    wheel_load: np.ndarray = None        # (N, 7) total pad force, N (>= 0)
    travel: np.ndarray = None            # (N, 7) jounce travel, m
    suspension_force: np.ndarray = None  # (N, 7) stop + damper-asymmetry force, N
    stats: NonlinearStats = None


class NonlinearModel:
    """The non-linear elements of ``model.params`` around the linear ``model``."""

    def __init__(self, model: VehicleOccupantModel, velocity_input: str = 'sampled') -> None:
        if velocity_input not in VELOCITY_INPUTS:
            raise ValueError(f'velocity_input: expected one of {VELOCITY_INPUTS}, got '
                             f'{velocity_input!r}')
        self.model = model
        self.velocity_input = velocity_input
        params = model.params
        v = params.vehicle
        self.static = static_wheel_loads(params)
        self.rows = StationRows.of(params, model.input_mode)
        self.kw = np.array([t.stiffness for t in v.track])
        self.cw = np.array([t.damping for t in v.track])
        self.cs = np.array([s.damping for s in v.suspension])
        self.mw = np.array(v.wheel_masses)
        self.bump, self.rebound = v.bump_stop, v.rebound_stop
        self.jounce_c = None if v.jounce_damping is None else np.array(v.jounce_damping)
        self.rebound_c = None if v.rebound_damping is None else np.array(v.rebound_damping)
        self.asymmetric = self.jounce_c is not None or self.rebound_c is not None
        masses = np.diag(model.mechanics.mass)
        # Suspension force s_i (compressive positive) on the dofs: -s_i d(travel_i)/dq.
        self.g_force = np.zeros((N_STATES, N_WHEELS))
        # Contact correction c_i (upward on wheel i) for the outputs.
        self.g_contact = np.zeros((N_STATES, N_WHEELS))
        for i in range(N_WHEELS):
            d = -chassis_point(v.wheel_positions[i])
            d[WHEEL0 + i] += 1.0
            self.g_force[1::2, i] = -d / masses
            self.g_contact[2 * (WHEEL0 + i) + 1, i] = 1.0 / self.mw[i]
        _, d_aug, _ = _outputs(model.A, np.hstack([model.B, self.g_contact, self.g_force]),
                               model.mechanics.floor_point)
        self.d_extra = d_aug[:, model.B.shape[1]:]          # (n_out, 14)
        self.n_road = N_WHEELS if velocity_input == 'eliminated' else 2 * N_WHEELS
        self._travel_rows = np.vstack([self.rows.travel, self.rows.travel_rate])
        self._configs: OrderedDict[tuple[int, int], _Config] = OrderedDict()

    # -- forces --------------------------------------------------------------------------
    def suspension_forces(self, travel: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """Stop and damper-asymmetry force per station (N, compressive positive)."""
        s = self.bump.force(travel - self.bump.clearance) - self.rebound.force(
            -travel - self.rebound.clearance)
        if self.asymmetric:
            jc = self.cs if self.jounce_c is None else self.jounce_c
            rc = self.cs if self.rebound_c is None else self.rebound_c
            s = s + (np.where(rate > 0.0, jc, rc) - self.cs) * rate
        return s

    def total_pad_force(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """S + Kw (a - Yw) + Cw (da - dYw): the linear pad's total force (may be < 0)."""
        return self.static + x @ self.rows.load.T + u @ self.rows.load_input.T

    # -- configurations ------------------------------------------------------------------
    def _config(self, open_mask: int, dt_key: int) -> _Config:
        key = (open_mask, dt_key)
        cfg = self._configs.get(key)
        if cfg is not None:
            self._configs.move_to_end(key)
            return cfg
        model = self.model
        a = model.A.copy()
        b = model.B.copy()
        const = np.zeros(N_STATES)
        for i in range(N_WHEELS):
            if open_mask >> i & 1:
                pos, vel = 2 * (WHEEL0 + i), 2 * (WHEEL0 + i) + 1
                a[vel, pos] += self.kw[i] / self.mw[i]
                a[vel, vel] += self.cw[i] / self.mw[i]
                b[:, i] = 0.0
                b[:, N_WHEELS + i] = 0.0
                const[vel] = -self.static[i] / self.mw[i]
        if self.velocity_input == 'eliminated':
            b_vel = b[:, N_WHEELS:]
            b_road = b[:, :N_WHEELS] + a @ b_vel
            shift = b_vel
        else:
            b_road, shift = b, None
        b_w = np.hstack([b_road, const[:, None], self.g_force])
        disc = discretise_foh(a, b_w, dt_key * 1e-9)
        now = disc.input_now.copy()
        nxt = disc.gamma1.copy()
        if shift is not None:
            now[:, :N_WHEELS] -= disc.phi @ shift
            nxt[:, :N_WHEELS] += shift
        n_rc = self.n_road + 1
        cfg = _Config(known=np.ascontiguousarray(np.hstack([disc.phi, now, nxt[:, :n_rc]])),
                      nxt_force=np.ascontiguousarray(nxt[:, n_rc:]))
        self._configs[key] = cfg
        if len(self._configs) > 512:
            self._configs.popitem(last=False)
        return cfg

    def _linear_propagator(self, dt: float) -> tuple[LiftedPropagator, np.ndarray | None]:
        model = self.model
        if self.velocity_input == 'eliminated':
            b_vel = model.B[:, N_WHEELS:]
            disc = discretise_foh(model.A, model.B[:, :N_WHEELS] + model.A @ b_vel, dt)
            return LiftedPropagator(disc), b_vel
        return LiftedPropagator(discretise_foh(model.A, model.B, dt)), None

    # -- simulation ----------------------------------------------------------------------
    def simulate(self, t: np.ndarray, road_displacement: np.ndarray,
                 road_velocity: np.ndarray, x0: np.ndarray | None = None,
                 batch: bool = True) -> NonlinearResult:
        """Run on uniformly sampled road inputs (N, 7) each, from static equilibrium (x0 = 0)
        unless ``x0``. ``batch=False`` steps every sample (tests of the stepped path).
        """
        t = np.asarray(t, dtype=float)
        u = road_inputs(road_displacement, road_velocity)
        n = t.shape[0]
        if t.ndim != 1 or n != u.shape[0] or n < 2:
            raise ValueError(f't: expected {u.shape[0]} (>= 2) sample times, got shape {t.shape}')
        steps = np.diff(t)
        dt = float(steps.mean())
        if not np.allclose(steps, dt, rtol=1e-9, atol=1e-12):
            raise ValueError('t: expected uniform sampling')
        dt_key = int(round(dt * 1e9))
        x = np.empty((n, N_STATES))
        x[0] = 0.0 if x0 is None else np.asarray(x0, dtype=float)
        s = np.zeros((n, N_WHEELS))
        open_masks = np.zeros(n, dtype=np.int64)
        w_road = (np.hstack([u[:, :N_WHEELS], np.ones((n, 1))])
                  if self.velocity_input == 'eliminated' else np.hstack([u, np.ones((n, 1))]))
        pad_input = self.static + u @ self.rows.load_input.T      # S + Kw a + Cw da
        stats = NonlinearStats()
        use_batch = batch and not self.asymmetric
        propagator = shift = None
        if use_batch:
            propagator, shift = self._linear_propagator(dt_key * 1e-9)
        scale = max(float(self.static.max()), 1.0)
        k = 0                      # samples 0..k are known
        quiet = SETTLE_STEPS if use_batch else 0
        window = FIRST_WINDOW
        s[0] = self.suspension_forces(x[0] @ self.rows.travel.T, x[0] @ self.rows.travel_rate.T)
        total0 = self.total_pad_force(x[0], u[0])
        open_masks[0] = _mask(total0 < 0.0)
        while k < n - 1:
            if use_batch and quiet >= SETTLE_STEPS and open_masks[k] == 0 and not s[k].any():
                end = min(n, k + window)
                xs = self._batch(propagator, shift, u[k:end], x[k])
                first = self._first_active(xs, u[k:end])
                stats.windows += 1
                if first is None:
                    x[k + 1:end] = xs[1:]
                    stats.batch_samples += end - 1 - k
                    k = end - 1
                    window = min(2 * window, MAX_WINDOW)
                    continue
                if first > 1:
                    x[k + 1:k + first] = xs[1:first]
                    stats.batch_samples += first - 1
                    k += first - 1
                quiet = 0
                window = FIRST_WINDOW
            # One non-linear step k -> k + 1.
            self._step(k, x, s, open_masks, w_road, pad_input, dt_key, scale, stats)
            k += 1
            quiet = quiet + 1 if (open_masks[k] == 0 and not s[k].any()) else 0
        return self._result(t, u, x, s, stats)

    def _batch(self, propagator: LiftedPropagator, shift: np.ndarray | None, u: np.ndarray,
               x0: np.ndarray) -> np.ndarray:
        if shift is None:
            return propagator.propagate(u, x0)
        a = u[:, :N_WHEELS]
        xs = propagator.propagate(a, x0 - shift @ a[0])
        xs += a @ shift.T
        return xs

    def _first_active(self, xs: np.ndarray, u: np.ndarray) -> int | None:
        """First sample of a linear window where a non-linear element would act."""
        travel = xs @ self.rows.travel.T
        active = (self.total_pad_force(xs, u) < 0.0).any(axis=1)
        active |= (travel > self.bump.clearance).any(axis=1)
        active |= (-travel > self.rebound.clearance).any(axis=1)
        hits = np.flatnonzero(active)
        return int(hits[0]) if hits.size else None

    def _step(self, k: int, x: np.ndarray, s: np.ndarray, open_masks: np.ndarray,
              w_road: np.ndarray, pad_input: np.ndarray, dt_key: int, scale: float,
              stats: NonlinearStats) -> None:
        """One step k -> k + 1: the contact configuration consistent with the pad forces
        at its end, the stop/damper forces iterated to a fixed point.
        """
        mask = int(open_masks[k])
        z = np.concatenate([x[k], w_road[k], s[k], w_road[k + 1]])
        tol = FORCE_TOLERANCE * scale
        force = s[k]
        converged = True
        for _ in range(MAX_CONTACT_PASSES):
            stats.contact_passes += 1
            cfg = self._config(mask, dt_key)
            base = cfg.known @ z
            xn = base + cfg.nxt_force @ force if force.any() else base
            for _ in range(MAX_ITERATIONS):
                stats.iterations += 1
                new = self._forces_at(xn)
                if new is None:                   # no stop engaged, dampers symmetric
                    if not force.any():
                        converged = True
                        break
                    new = _ZEROS
                change = float(np.max(np.abs(new - force)))
                force = new
                xn = base + cfg.nxt_force @ force
                converged = change <= tol
                if converged:
                    break
            new_mask = _mask(pad_input[k + 1] + self.rows.load @ xn < 0.0)
            if new_mask == mask:
                break
            mask = new_mask
        if not converged:
            stats.unconverged += 1
        stats.configurations.add(mask)
        stats.stepped += 1
        x[k + 1] = xn
        s[k + 1] = force
        open_masks[k + 1] = mask

    def _forces_at(self, xn: np.ndarray) -> np.ndarray | None:
        """Suspension forces at state ``xn``, or None when they are all zero."""
        jr = self._travel_rows @ xn
        travel = jr[:N_WHEELS]
        if not self.asymmetric and not ((travel > self.bump.clearance).any()
                                        or (travel < -self.rebound.clearance).any()):
            return None
        return self.suspension_forces(travel, jr[N_WHEELS:])

    def _result(self, t: np.ndarray, u: np.ndarray, x: np.ndarray, s: np.ndarray,
                stats: NonlinearStats) -> NonlinearResult:
        model = self.model
        total = self.total_pad_force(x, u)
        load = np.maximum(total, 0.0)
        contact = load - total                        # upward correction on the wheel
        outputs = x @ model.C.T + u @ model.D.T + np.hstack([contact, s]) @ self.d_extra.T
        return NonlinearResult(t=t, outputs=outputs, states=x, output_names=model.output_names,
                               wheel_load=load, travel=x @ self.rows.travel.T,
                               suspension_force=s, stats=stats)


_BITS = 1 << np.arange(N_WHEELS)
_ZEROS = np.zeros(N_WHEELS)


def _mask(flags: np.ndarray) -> int:
    """The open wheels as a bit mask (bit i: wheel i + 1 off the ground)."""
    return int(_BITS @ flags)


def simulate_nonlinear(model: VehicleOccupantModel, t: np.ndarray, road_displacement: np.ndarray,
                       road_velocity: np.ndarray, x0: np.ndarray | None = None, *,
                       velocity_input: str = 'sampled', batch: bool = True) -> NonlinearResult:
    """Batch run of the non-linear model (see the module docstring); from static equilibrium."""
    return NonlinearModel(model, velocity_input).simulate(t, road_displacement, road_velocity,
                                                          x0, batch=batch)


__all__ = ['MODELS', 'VELOCITY_INPUTS', 'NonlinearModel', 'NonlinearResult', 'NonlinearStats',
           'simulate_nonlinear']
