"""An independent solution of the non-linear model: scipy ``solve_ivp`` with contact events.

Written from the equations, not from :mod:`afv_dynamics.model.nonlinear`: in deviation
coordinates (static equilibrium = 0) M q'' = -K' q - C' q' + sum_i (P_i - S_i) e_wi
- sum_i s_i d_i, with K', C' the model's matrices without the track pads, P_i the pad force
max(0, S_i + Kw (a_i - Yw_i) + Cw (da_i - dYw_i)), s_i the stop force on the jounce travel
j_i = d_i . q plus, with separate jounce/rebound damping, (c - C_i) dj_i/dt (continuous
through dj/dt = 0, no event). The integration runs between events (a pad opening or
closing, a stop engaging or releasing, each wheel's obstacle edges), each segment with a
fixed set of active elements, so the right-hand side is smooth inside it. For a pad in
contact the wheel's velocity variable is dYw - (Cw/mw) a, which removes the road velocity
from the equations (the half-round's slope is unbounded at its edges); the road velocity
enters only the contact's event function.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from afv_dynamics.model.assembly import WHEEL0, chassis_point
from afv_dynamics.model.params import N_WHEELS
from afv_dynamics.model.statespace import VehicleOccupantModel
from afv_dynamics.model.validity import static_wheel_loads

N_DOF = 14


class Oracle:
    """``road(t) -> (a (7,), da (7,))``; ``breaks``: times where the road has a kink."""

    def __init__(self, model: VehicleOccupantModel, road: Callable, breaks=(),
                 method: str = 'DOP853', rtol: float = 1e-9, atol: float = 1e-12,
                 contact_pulls: bool = False) -> None:
        p = model.params
        v = p.vehicle
        mech = model.mechanics
        self.m = np.diag(mech.mass).copy()
        self.kw = np.array([t.stiffness for t in v.track])
        self.cw = np.array([t.damping for t in v.track])
        self.k = mech.stiffness.copy()
        self.c = mech.damping.copy()
        self.w = WHEEL0 + np.arange(N_WHEELS)
        self.k[self.w, self.w] -= self.kw
        self.c[self.w, self.w] -= self.cw
        self.d = np.zeros((N_WHEELS, N_DOF))
        for i in range(N_WHEELS):
            self.d[i] = -chassis_point(v.wheel_positions[i])
            self.d[i, WHEEL0 + i] += 1.0
        self.static = static_wheel_loads(p)
        self.bump, self.rebound = v.bump_stop, v.rebound_stop
        cs = np.array([e.damping for e in v.suspension])
        # Jounce/rebound damping: the extra force (c - C_i) dj/dt, continuous through
        # dj/dt = 0 (the integrator's step control takes the kink).
        self.extra_jounce = (np.zeros(N_WHEELS) if v.jounce_damping is None
                             else np.array(v.jounce_damping) - cs)
        self.extra_rebound = (np.zeros(N_WHEELS) if v.rebound_damping is None
                              else np.array(v.rebound_damping) - cs)
        self.road, self.breaks = road, tuple(breaks)
        self.method, self.rtol, self.atol = method, rtol, atol
        self.contact_pulls = contact_pulls
        self.nfev = 0

    # mode: (closed (7,) bool, bump (7,) bool, rebound (7,) bool)
    def _velocity(self, t, z, closed):
        a, _ = self.road(t)
        qd = z[N_DOF:].copy()
        qd[self.w] += np.where(closed, self.cw / self.m[self.w] * a, 0.0)
        return qd

    def rhs(self, t, z, mode):
        self.nfev += 1
        closed, bump, rebound = mode
        a, _ = self.road(t)
        q = z[:N_DOF]
        qd = self._velocity(t, z, closed)
        f = -self.k @ q - self.c @ qd
        y, yd = q[self.w], qd[self.w]
        f[self.w] += np.where(closed, self.kw * (a - y) - self.cw * yd, -self.static)
        j = self.d @ q
        s = np.where(bump, self.bump.force(j - self.bump.clearance), 0.0) - np.where(
            rebound, self.rebound.force(-j - self.rebound.clearance), 0.0)
        jd = self.d @ qd
        s = s + np.where(jd > 0.0, self.extra_jounce, self.extra_rebound) * jd
        f -= s @ self.d
        return np.concatenate([qd, f / self.m])

    def _events(self, mode):
        closed, bump, rebound = mode
        events = []

        def pad(i):
            def g(t, z, *_):
                a, da = self.road(t)
                qd = self._velocity(t, z, closed)
                w = WHEEL0 + i
                return (self.static[i] + self.kw[i] * (a[i] - z[w])
                        + self.cw[i] * (da[i] - qd[w]))
            g.terminal = True
            g.direction = -1 if closed[i] else 1
            return g

        def stop(i, which):
            def g(t, z, *_):
                j = self.d[i] @ z[:N_DOF]
                return j - self.bump.clearance if which == 'bump' else (
                    -j - self.rebound.clearance)
            engaged = (bump if which == 'bump' else rebound)[i]
            g.terminal = True
            g.direction = -1 if engaged else 1
            return g

        for i in range(N_WHEELS):
            if not self.contact_pulls:
                events.append((('pad', i), pad(i)))
            if np.isfinite(self.bump.clearance):
                events.append((('bump', i), stop(i, 'bump')))
            if np.isfinite(self.rebound.clearance):
                events.append((('rebound', i), stop(i, 'rebound')))
        return events

    def _convert(self, t, z, old_closed, new_closed):
        a, _ = self.road(t)
        z = z.copy()
        ratio = self.cw / self.m[self.w] * a
        z[N_DOF + self.w] += np.where(old_closed, ratio, 0.0) - np.where(new_closed, ratio, 0.0)
        return z

    def solve(self, t_eval: np.ndarray) -> np.ndarray:
        """States (N, 28) at ``t_eval`` in the model's order (displacement, velocity per dof)."""
        t_eval = np.asarray(t_eval, dtype=float)
        t0, t1 = float(t_eval[0]), float(t_eval[-1])
        closed = np.ones(N_WHEELS, bool)
        mode = [closed, np.zeros(N_WHEELS, bool), np.zeros(N_WHEELS, bool)]
        z = np.zeros(2 * N_DOF)
        out = np.full((t_eval.size, 2 * N_DOF), np.nan)
        stops = sorted({b for b in self.breaks if t0 < b < t1} | {t1})
        t = t0
        self.events_seen = []
        while t < t1:
            t_end = next(b for b in stops if b > t)
            events = self._events(mode)
            sol = solve_ivp(self.rhs, (t, t_end), z, method=self.method, rtol=self.rtol,
                            atol=self.atol, args=(tuple(mode),),
                            events=[e for _, e in events], dense_output=True)
            if sol.status == -1:
                raise RuntimeError(sol.message)
            t_stop = sol.t[-1]
            inside = (t_eval >= t) & (t_eval <= t_stop)
            if inside.any():
                zs = sol.sol(t_eval[inside]).T
                for row, (tk, zk) in zip(np.flatnonzero(inside), zip(t_eval[inside], zs,
                                                                      strict=True), strict=True):
                    out[row] = self._state(tk, zk, mode[0])
            z = sol.y[:, -1]
            if sol.status == 1:            # an event: switch that element
                hit = [k for k, te in enumerate(sol.t_events) if te.size]
                k = hit[0]
                kind, i = events[k][0]
                self.events_seen.append((kind, i, t_stop))
                if kind == 'pad':
                    new_closed = mode[0].copy()
                    new_closed[i] = not new_closed[i]
                    z = self._convert(t_stop, z, mode[0], new_closed)
                    mode = [new_closed, mode[1], mode[2]]
                else:
                    which = 1 if kind == 'bump' else 2
                    flags = mode[which].copy()
                    flags[i] = not flags[i]
                    mode[which] = flags
            t = t_stop
        return out

    def _state(self, t, z, closed):
        qd = self._velocity(t, z, closed)
        x = np.empty(2 * N_DOF)
        x[0::2] = z[:N_DOF]
        x[1::2] = qd
        return x

    def seat_acceleration(self, model: VehicleOccupantModel, states: np.ndarray) -> np.ndarray:
        """Seat vertical acceleration (m/s^2) from states: the seat feels no road directly."""
        return states @ model.C[model.output_index('seat.acceleration')]
