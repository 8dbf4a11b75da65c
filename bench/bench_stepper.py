"""Batch stepper speed: 60 s of the paper's test track at 1 kHz (issue 2).

    /work/main/.venv/bin/python bench/bench_stepper.py [--preset plausible|paper|both]
        [--repeats 5] [--tune] [--check-reference] [--blas-threads 1]

Runs, on the same record (7 wheels, 60001 samples, 14 inputs):
  * propagate_fast      afv_dynamics.model.batch (lifted FOH), states then y = C x + D u
  * outputs_fast        afv_dynamics.model.batch.simulate_outputs_fast (seat output only)
  * reference loop      afv_dynamics.model.stepper.propagate (the naive numpy loop)
  * lsim                scipy.signal.lsim(interp=True): the same FOH discretisation
  * solve_ivp           RK45, LSODA, Radau at rtol 1e-6 and 1e-9 (atol = 1e-2 rtol),
                        continuous closed-form u(t), Jacobian A for LSODA/Radau, t_eval =
                        the 1 kHz samples
Every FOH run includes its matrix exponential. Wall times are the min of --repeats runs
(the machine is shared: noisy). Errors are on 'seat.acceleration' against a tight
reference: the same FOH recursion at a 10x finer step (0.1 ms), read at the 1 kHz
instants (FOH error is O(dt^2): ~100x below the 1 kHz runs); --check-reference prints
its distance to Radau rtol 1e-11 (measured 2.2e-6 plausible, 3.8e-6 paper, m/s^2).

Targets (issue 2), printed as PASS/MISS for information: propagate_fast >= 10x faster
than lsim, >= 5x faster than the fastest solve_ivp run, and within 3x of 0.1 us per
step (a compiled C loop measured by the issue author; not compiled here).

Non-linear stepper (issue 16, ``--part nonlinear``; ``all`` runs both parts):
  * a road where no wheel lifts (the paper track at 0.01 m, 40 km/h, 60 s, plausible):
    afv_dynamics.model.nonlinear.simulate_nonlinear against the linear propagate_fast (+
    all outputs) on the same record; target: within 3x;
  * a 0.2 m half-round at 30 km/h (plausible, wheels leave the ground, stops at 0.2/0.1 m):
    the stepper (velocity input eliminated) at 1, 2, 4, 8, 16 kHz against solve_ivp LSODA with
    contact and stop events (src/afv_dynamics/test/nonlinear_oracle.py) at rtol 1e-2..1e-6;
    errors of the peak seat acceleration against the same oracle with DOP853 at rtol 1e-10;
    target: the stepper >= 5x faster than LSODA at equal (or better) accuracy.
"""
from __future__ import annotations

import argparse
import os
import sys

# BLAS threads: the GEMMs here are small and the 2 cores are shared, so one thread is
# both faster and less noisy. Respect an explicit setting from the environment.
if '--blas-threads' in sys.argv:
    os.environ['OPENBLAS_NUM_THREADS'] = sys.argv[sys.argv.index('--blas-threads') + 1]
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np  # noqa: E402
from scipy import integrate, signal  # noqa: E402
from timing import best_time  # noqa: E402  (bench/timing.py: bench/ is on sys.path)

from afv_dynamics.model import build_model, load_preset  # noqa: E402
from afv_dynamics.model.batch import LiftedPropagator, propagate_fast, simulate_outputs_fast  # noqa: E402
from afv_dynamics.model.stepper import discretise_foh, propagate  # noqa: E402
from afv_terrain.profiles import make_profile  # noqa: E402

# Paper track (paper-values.yaml road_input): A' = 0.15 m, lambda = 4 m, two cycles of
# A'/2 (1 - cos), 40 km/h.
AMPLITUDE = 0.15
WAVELENGTH = 4.0
CYCLES = 2
SPEED = 40.0 / 3.6
DURATION = 60.0
DT = 1e-3
C_LOOP_US_PER_STEP = 0.1      # external baseline: compiled C loop, measured by the issue author
OUTPUT = 'seat.acceleration'


def track(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Elevation z(x) (m) and slope dz/dx of the two-cycle cosine track (afv_terrain's)."""
    profile = make_profile('paper-track', amplitude=AMPLITUDE, wavelength=WAVELENGTH,
                           cycles=CYCLES)
    x = np.asarray(x, dtype=float)
    return profile.elevation(x), profile.slope(x)


def wheel_inputs(t: np.ndarray, positions: tuple[float, ...]) -> np.ndarray:
    """U (len(t), 14): a_i(t) = z(V t - (x_1 - x_i)), da_i/dt = V dz/dx."""
    offsets = positions[0] - np.asarray(positions)          # x_1 - x_i >= 0
    z, dz = track(SPEED * np.asarray(t, dtype=float)[..., None] - offsets)
    return np.concatenate([z, SPEED * dz], axis=-1)


class _Case:
    """One preset on the 60 s track: the model's matrices, the record, and each method."""

    def __init__(self, preset: str) -> None:
        model = build_model(load_preset(preset))
        self.a, self.b = model.A, model.B
        iy = model.output_index(OUTPUT)
        self.c_row, self.d_row = model.C[iy], model.D[iy]
        self.c_sel, self.d_sel = model.C[[iy]], model.D[[iy]]
        self.positions = model.params.vehicle.wheel_positions
        self.t = np.linspace(0.0, DURATION, int(round(DURATION / DT)) + 1)
        self.u = wheel_inputs(self.t, self.positions)
        self.x0 = np.zeros(self.a.shape[0])
        self.steps = self.t.size - 1

    def tight_reference(self, fine: int) -> np.ndarray:
        """FOH at a ``fine`` times finer step, read every ``fine``-th sample."""
        t_fine = np.linspace(0.0, DURATION, fine * self.steps + 1)
        u_fine = wheel_inputs(t_fine, self.positions)
        return simulate_outputs_fast(discretise_foh(self.a, self.b, DT / fine), u_fine,
                                     self.x0, self.c_sel, self.d_sel)[::fine, 0]

    def seat(self, x: np.ndarray) -> np.ndarray:
        """The seat output of the states ``x`` (one row per sample)."""
        return x @ self.c_row + self.u @ self.d_row

    def fast(self) -> np.ndarray:
        return self.seat(propagate_fast(discretise_foh(self.a, self.b, DT), self.u, self.x0))

    def outputs_fast(self) -> np.ndarray:
        return simulate_outputs_fast(discretise_foh(self.a, self.b, DT), self.u, self.x0,
                                     self.c_sel, self.d_sel)[:, 0]

    def loop(self) -> np.ndarray:
        return self.seat(propagate(discretise_foh(self.a, self.b, DT), self.u, self.x0))

    def lsim(self) -> np.ndarray:
        _, y, _ = signal.lsim((self.a, self.b, self.c_sel, self.d_sel), self.u, self.t,
                              X0=self.x0, interp=True)
        return y

    def rhs(self, time_s, x):
        return self.a @ x + self.b @ wheel_inputs(np.array(time_s), self.positions)

    def jac(self, time_s, x):   # a callable: LSODA in scipy 1.17 rejects a constant array
        return self.a

    def ivp(self, method: str, rtol: float):
        kw = {'jac': self.jac} if method in ('LSODA', 'Radau') else {}
        sol = integrate.solve_ivp(self.rhs, (0.0, DURATION), self.x0, method=method,
                                  t_eval=self.t, rtol=rtol, atol=1e-2 * rtol, **kw)
        if not sol.success:
            raise RuntimeError(f'solve_ivp {method} rtol {rtol}: {sol.message}')
        return self.seat(sol.y.T), sol.nfev

    def radau_check(self, y_ref: np.ndarray) -> str:
        """The tight reference against an independent integrator (~5 s)."""
        y_radau = self.seat(integrate.solve_ivp(self.rhs, (0.0, DURATION), self.x0,
                                                method='Radau', t_eval=self.t, rtol=1e-11,
                                                atol=1e-13, jac=self.jac).y.T)
        return f'max distance to Radau rtol 1e-11: {np.max(np.abs(y_ref - y_radau)):.1e} m/s^2'


def _time_methods(case: _Case, repeats: int) -> tuple[list, list]:
    """``(rows, solve_ivp rows)`` of (name, seconds, y, note); rows start with the FOH four."""
    rows = []
    sec, y = best_time(case.fast, max(repeats, 5))
    rows.append(('propagate_fast (lifted FOH)', sec, y, ''))
    sec, y = best_time(case.outputs_fast, max(repeats, 5))
    rows.append(('simulate_outputs_fast', sec, y, 'seat row only'))
    sec, y = best_time(case.loop, repeats)
    rows.append(('reference loop (propagate)', sec, y, 'naive numpy loop'))
    sec, y = best_time(case.lsim, repeats)
    rows.append(('scipy.signal.lsim interp=True', sec, y, 'same FOH'))
    ivp_rows = []
    for method in ('RK45', 'LSODA', 'Radau'):
        for rtol in (1e-6, 1e-9):
            sec, (y, nfev) = best_time(lambda m=method, r=rtol: case.ivp(m, r), repeats)
            ivp_rows.append((f'solve_ivp {method} rtol {rtol:.0e}', sec, y, f'nfev {nfev}'))
    return rows + ivp_rows, ivp_rows


def _print_table(preset: str, steps: int, rows: list, ivp_rows: list, y_ref: np.ndarray,
                 fine: int, check: str) -> None:
    t_lsim = rows[3][1]
    t_ivp_best = min(r[1] for r in ivp_rows)
    peak = np.max(np.abs(y_ref))
    print(f'\n=== preset {preset!r}: {steps} steps of {DT * 1e3:g} ms ({DURATION:g} s, '
          f'{SPEED:.2f} m/s, A\' = {AMPLITUDE} m, lambda = {WAVELENGTH} m), '
          f'OPENBLAS_NUM_THREADS={os.environ.get("OPENBLAS_NUM_THREADS")}')
    print(f'peak |{OUTPUT}| = {peak:.4f} m/s^2; tight reference = FOH at {DT / fine * 1e3:g} ms, '
          f'{check}')
    head = (f'{"method":32s} {"wall ms":>9s} {"x lsim":>8s} {"x best ivp":>10s} '
            f'{"us/step":>8s} {"max err m/s^2":>13s}  note')
    print(head)
    print('-' * len(head))
    for name, sec, y, note in rows:
        err = np.max(np.abs(y - y_ref))
        print(f'{name:32s} {sec * 1e3:9.2f} {t_lsim / sec:8.2f} {t_ivp_best / sec:10.2f} '
              f'{sec / steps * 1e6:8.3f} {err:13.2e}  {note}')
    print(f'{"compiled C loop (external)":32s} {C_LOOP_US_PER_STEP * steps * 1e-3:9.2f} '
          f'{"":8s} {"":10s} {C_LOOP_US_PER_STEP:8.3f} {"":13s}  issue author\'s figure, '
          'not run here')
    print('Note: the FOH runs at 1 kHz sit ~1e-4..1e-3 m/s^2 from the tight reference: the '
          'input is sampled at 1 kHz and\n      taken linear between samples (a sampling '
          'effect of the curved track, O(dt^2)), not a bug.')
    y_fast, y_loop, y_lsim = rows[0][2], rows[2][2], rows[3][2]
    print(f'Agreement, same discretisation: propagate_fast vs reference loop '
          f'{np.max(np.abs(y_fast - y_loop)) / peak:.1e}, vs lsim '
          f'{np.max(np.abs(y_fast - y_lsim)) / peak:.1e} (relative to the peak)')


def _print_targets(steps: int, rows: list, ivp_rows: list) -> None:
    t_fast, t_lsim = rows[0][1], rows[3][1]
    t_ivp_best = min(r[1] for r in ivp_rows)
    ivp_best = min(ivp_rows, key=lambda r: r[1])[0]
    us = t_fast / steps * 1e6
    targets = [
        ('>= 10x faster than lsim', t_lsim / t_fast >= 10.0, f'{t_lsim / t_fast:.1f}x'),
        (f'>= 5x faster than the fastest solve_ivp ({ivp_best})', t_ivp_best / t_fast >= 5.0,
         f'{t_ivp_best / t_fast:.1f}x'),
        (f'within 3x of {C_LOOP_US_PER_STEP} us/step (compiled C, external baseline)',
         us <= 3.0 * C_LOOP_US_PER_STEP, f'{us:.3f} us/step = {us / C_LOOP_US_PER_STEP:.2f}x'),
    ]
    for text, ok, value in targets:
        print(f'  {"PASS" if ok else "MISS"}  {text}: {value}')


def run_preset(preset: str, repeats: int, check_reference: bool) -> None:
    case = _Case(preset)
    fine = 10     # the tight reference: FOH at a 10x finer step
    y_ref = case.tight_reference(fine)
    rows, ivp_rows = _time_methods(case, repeats)
    check = 'not checked (--check-reference: Radau rtol 1e-11; measured 2e-6..4e-6 m/s^2)'
    if check_reference:
        check = case.radau_check(y_ref)
    _print_table(preset, case.steps, rows, ivp_rows, y_ref, fine, check)
    _print_targets(case.steps, rows, ivp_rows)


def tune(repeats: int) -> None:
    """Wall time of propagate_fast over block length x chunk (paper preset, 60 s record)."""
    model = build_model(load_preset('paper'))
    disc = discretise_foh(model.A, model.B, DT)
    t = np.linspace(0.0, DURATION, int(round(DURATION / DT)) + 1)
    u = wheel_inputs(t, model.params.vehicle.wheel_positions)
    x0 = np.zeros(28)
    blocks, chunks = (4, 8, 12, 16, 24, 32, 64), (1024, 2048, 4096, 8192, 16384, 65536)
    print('\npropagate_fast wall ms (min of repeats), rows: block length, columns: chunk')
    print(f'{"block":>6s} ' + ' '.join(f'{c:>7d}' for c in chunks))
    for blk in blocks:
        cells = []
        for ch in chunks:
            prop = LiftedPropagator(disc, blk, ch)
            sec, _ = best_time(lambda p=prop: p.propagate(u, x0), max(repeats, 5))
            cells.append(f'{sec * 1e3:7.2f}')
        print(f'{blk:6d} ' + ' '.join(cells))


def run_nonlinear(repeats: int) -> None:
    """Issue 16: the non-linear stepper against the linear one and against LSODA."""
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..', 'src', 'afv_dynamics',
                                    'test'))
    from nonlinear_oracle import Oracle  # noqa: PLC0415

    from afv_dynamics.model.nonlinear import simulate_nonlinear  # noqa: PLC0415
    from afv_dynamics.model.validity import static_wheel_loads  # noqa: PLC0415
    from afv_terrain.profiles.obstacles import HalfRound  # noqa: PLC0415

    model = build_model(load_preset('plausible'))
    positions = model.params.vehicle.wheel_positions
    t = np.linspace(0.0, DURATION, int(round(DURATION / DT)) + 1)
    profile = make_profile('paper-track', amplitude=0.01, wavelength=WAVELENGTH, cycles=CYCLES)
    offsets = positions[0] - np.asarray(positions)
    x = SPEED * t[:, None] - offsets
    a, da = profile.elevation(x), SPEED * profile.slope(x)
    u = np.hstack([a, da])

    def linear():
        xs = propagate_fast(discretise_foh(model.A, model.B, DT), u, np.zeros(28))
        return xs @ model.C.T + u @ model.D.T

    def nonlinear():
        return simulate_nonlinear(model, t, a, da)

    sec_lin, y_lin = best_time(linear, max(repeats, 5))
    sec_nl, res = best_time(nonlinear, max(repeats, 5))
    assert res.stats.stepped == 0 and res.wheel_load.min() > 0
    print(f'\n=== non-linear stepper, no wheel lifts: paper track A\' = 0.01 m, 40 km/h, '
          f'{DURATION:g} s at 1 kHz, plausible (min wheel load {res.wheel_load.min():.0f} N of '
          f'{static_wheel_loads(model.params).min():.0f} static)')
    print(f'linear propagate_fast + outputs {sec_lin * 1e3:8.2f} ms; simulate_nonlinear '
          f'{sec_nl * 1e3:8.2f} ms: ratio {sec_nl / sec_lin:.2f} (max difference '
          f'{np.max(np.abs(res.outputs - y_lin)):.1e})')
    ok = sec_nl / sec_lin <= 3.0
    print(f'  {"PASS" if ok else "MISS"}  within 3x of the linear stepper: '
          f'{sec_nl / sec_lin:.2f}x')

    # Half-round with lift-off.
    height, speed, start = 0.2, 30.0 / 3.6, 1.0
    hr = HalfRound(height, start)

    def road(time_s):
        xx = speed * np.asarray(time_s, dtype=float)[..., None] - offsets
        return hr.elevation(xx), speed * hr.slope(xx)

    def road1(time_s):
        e, s_ = road(np.array([time_s]))
        return e[0], s_[0]

    duration = (start + 2 * height + offsets[-1]) / speed + 1.5
    breaks = [(start + o) / speed for o in offsets] + [(start + 2 * height + o) / speed
                                                       for o in offsets]
    t1k = np.arange(int(duration * 1000) + 1) / 1000.0
    seat_row = model.C[model.output_index(OUTPUT)]
    ref = Oracle(model, road1, breaks, method='DOP853', rtol=1e-10, atol=1e-13)
    peak_ref = np.abs(ref.solve(t1k) @ seat_row).max()
    rows = []
    for rate in (1000, 2000, 4000, 8000, 16000):
        tt = np.arange(int(duration * rate) + 1) / rate
        aa, dd = road(tt)
        sec, r = best_time(lambda tt=tt, aa=aa, dd=dd: simulate_nonlinear(
            model, tt, aa, dd, velocity_input='eliminated'), repeats)
        peak = np.abs(r.output(OUTPUT)[::rate // 1000]).max()
        rows.append((f'non-linear stepper {rate} Hz', sec, abs(peak / peak_ref - 1),
                     f'{r.stats.stepped} stepped'))
    ivp = []
    for rtol in (1e-2, 1e-3, 1e-4, 1e-6):
        oracle = Oracle(model, road1, breaks, method='LSODA', rtol=rtol, atol=rtol * 1e-3)
        sec, states = best_time(lambda o=oracle: o.solve(t1k), 1)
        peak = np.abs(states @ seat_row).max()
        ivp.append((f'solve_ivp LSODA rtol {rtol:.0e}', sec, abs(peak / peak_ref - 1),
                    f'nfev {oracle.nfev}'))
    print(f'\n=== non-linear stepper, 0.2 m half-round at 30 km/h (plausible, lift-off): '
          f'peak |{OUTPUT}| {peak_ref:.4f} m/s^2 (DOP853 rtol 1e-10 with events)')
    print(f'{"method":34s} {"wall ms":>9s} {"peak rel. err":>13s}  note')
    for name, sec, err, note in rows + ivp:
        print(f'{name:34s} {sec * 1e3:9.1f} {err:13.2e}  {note}')
    for name, sec, err, _ in ivp:
        match = [r for r in rows if r[2] <= err]
        if not match:
            print(f'  ----  {name}: no stepper run as accurate ({err:.1e})')
            continue
        fastest = min(match, key=lambda r: r[1])
        ratio = sec / fastest[1]
        print(f'  {"PASS" if ratio >= 5 else "MISS"}  >= 5x faster than {name} '
              f'(err {err:.1e}) at equal accuracy: {fastest[0]} (err {fastest[2]:.1e}) '
              f'{ratio:.1f}x')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--preset', choices=('plausible', 'paper', 'both'), default='both')
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--tune', action='store_true', help='also sweep block length x chunk')
    parser.add_argument('--check-reference', action='store_true',
                        help='also compare the tight reference with Radau rtol 1e-11')
    parser.add_argument('--blas-threads', default=None,
                        help='OPENBLAS_NUM_THREADS (default 1 unless set in the environment)')
    parser.add_argument('--part', choices=('linear', 'nonlinear', 'all'), default='all',
                        help='the linear batch stepper (issue 2), the non-linear one (16) or both')
    args = parser.parse_args()
    presets = ('plausible', 'paper') if args.preset == 'both' else (args.preset,)
    if args.part in ('linear', 'all'):
        for preset in presets:
            run_preset(preset, args.repeats, args.check_reference)
    if args.part in ('nonlinear', 'all'):
        run_nonlinear(args.repeats)
    if args.tune:
        tune(args.repeats)


if __name__ == '__main__':
    main()
