"""Ride-limit and sweep speed (issue 10): frequency response and limit cases per second.

    /work/main/.venv/bin/python bench/bench_sweep.py [--preset plausible|paper|both]
        [--repeats 20] [--cases 20] [--blas-threads 1]

Part 1, frequency response. The 98 responses of the paper (14 dof displacements x 7 wheels,
road displacement and velocity as the model has them) at 2000 log-spaced frequencies,
0.1..100 Hz, by:
  * FrequencyResponse (afv_dynamics.model.freqresp): decomposition once per model (set-up,
    its accuracy check included), then each grid one matrix product ('eval');
  * the per-frequency solve: one numpy.linalg.solve per frequency in a Python loop (what
    wheel_frequency_response did before);
  * the batched direct solve (the fallback): numpy.linalg.solve on a stacked (F, 28, 28);
  * scipy.signal.freqresp: 98 SISO state-space systems (A, B_d + A B_v, c, d_d + c B_v);
    scipy converts each to zeros/poles first.
  Wall times are the min of --repeats runs. Error: per response, max_f |H - H_solve| over
  max_f |H_solve| (H_solve the per-frequency solve), the worst of the 98; elementwise
  relative error is printed for information (not meaningful in the antiresonances and
  high-frequency tails, see freqresp.py). Targets (issue 10), PASS/MISS for information:
  eval <= 5 ms and error <= 1e-9 on both presets.

Part 2, limit cases per second, serial (one process, the campaign part comes later):
  * frequency domain: RandomRoadCase on class E, absorbed power 6 W, default scan (5..80
    km/h by 5, bisection to 0.1 km/h), each case a new seat stiffness (a cold vehicle: its
    decomposition is part of the case) and the same cases again (warm: cached responses,
    what a sweep over roads and speeds of one seat design costs);
  * time domain: ObstacleCase (half-round 0.2 m, peak 2.5 g, same scan), new seats.
  Where the time of a frequency-domain evaluation goes: seat response (modal product and
  lags), the weightings K(f) and Wk(f) at the speed's frequencies, the integrals.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
import warnings

if '--blas-threads' in sys.argv:
    os.environ['OPENBLAS_NUM_THREADS'] = sys.argv[sys.argv.index('--blas-threads') + 1]
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np  # noqa: E402
from scipy import signal  # noqa: E402

from afv_dynamics.comfort import (absorbed_power_coefficient,  # noqa: E402
                                  weighted_rms_from_spectrum, weighting_response)
from afv_dynamics.model import DOF_NAMES, build_model, load_preset  # noqa: E402
from afv_dynamics.model.freqresp import FrequencyResponse  # noqa: E402
from afv_terrain.ride_limits import (ObstacleCase, RandomRoad, RandomRoadCase,  # noqa: E402
                                     VehicleSpec, ride_limit)
from afv_terrain.ride_limits.random_road import spatial_grid  # noqa: E402
from afv_terrain.wheels import speed_from_kmh  # noqa: E402

FREQ = np.geomspace(0.1, 100.0, 2000)
OUTPUTS = [f'{dof}.displacement' for dof in DOF_NAMES]
TARGET_MS, TARGET_ERROR = 5.0, 1e-9


def best_time(fn, repeats: int, budget: float = 2.0):
    """Min wall time over ``repeats`` runs (fewer, at least one, once ``budget`` s is spent)."""
    best, out, spent = np.inf, None, 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        elapsed = time.perf_counter() - t0
        best, spent = min(best, elapsed), spent + elapsed
        if spent > budget:
            break
    return best, out


def response_error(h, reference) -> float:
    return float(np.max(np.abs(h - reference).max(axis=0) / np.abs(reference).max(axis=0)))


def frequency_response_part(preset: str, repeats: int) -> bool:
    model = build_model(load_preset(preset))
    rows = model.output_indices(OUTPUTS)
    c, d = model.C[rows], model.D[rows]
    b_disp, b_vel = model.B[:, :7], model.B[:, 7:]

    def per_frequency():
        out = np.empty((FREQ.size, len(rows), 7), dtype=complex)
        eye = np.eye(28)
        for k, f in enumerate(FREQ):
            s = 2j * np.pi * f
            out[k] = c @ np.linalg.solve(s * eye - model.A, b_disp + s * b_vel) + d[:, :7]
        return out

    b_shift = b_disp + model.A @ b_vel
    d_shift = c @ b_vel + d[:, :7]
    systems = [signal.StateSpace(model.A, b_shift[:, [w]], c[[o]], d_shift[[o]][:, [w]])
               for o in range(len(rows)) for w in range(7)]

    def scipy_freqresp():
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', signal.BadCoefficients)
            h = [signal.freqresp(system, w=2 * np.pi * FREQ)[1] for system in systems]
        return np.stack(h, axis=1).reshape(FREQ.size, len(rows), 7)

    t_setup, response = best_time(lambda: FrequencyResponse.of_model(model, OUTPUTS),
                                  max(3, repeats // 4))
    t_eval, h = best_time(lambda: response(FREQ), repeats)
    t_loop, h_loop = best_time(per_frequency, max(3, repeats // 4))
    t_batched, h_batched = best_time(lambda: response.direct(FREQ), max(3, repeats // 4))
    t_scipy, h_scipy = best_time(scipy_freqresp, 2)
    print(f'\n=== preset {preset!r}: 98 responses x {FREQ.size} frequencies '
          f'({FREQ[0]:g}..{FREQ[-1]:g} Hz), OPENBLAS_NUM_THREADS='
          f'{os.environ.get("OPENBLAS_NUM_THREADS")}')
    print(f'decomposition: {response.reason}')
    head = (f'{"method":38s} {"wall ms":>9s} {"x eval":>8s} {"error":>9s} '
            f'{"elementwise":>11s}')
    print(head)
    print('-' * len(head))

    def elementwise(x):
        return float(np.max(np.abs(x - h_loop) / np.abs(h_loop)))

    for name, sec, value in (
            ('FrequencyResponse eval (modal)', t_eval, h),
            ('FrequencyResponse set-up (once/model)', t_setup, None),
            ('set-up + eval', t_setup + t_eval, h),
            ('per-frequency solve (Python loop)', t_loop, h_loop),
            ('batched direct solve (fallback)', t_batched, h_batched),
            ('scipy.signal.freqresp (98 SISO)', t_scipy, h_scipy)):
        err = '' if value is None else f'{response_error(value, h_loop):9.1e}'
        elem = '' if value is None else f'{elementwise(value):11.1e}'
        print(f'{name:38s} {sec * 1e3:9.2f} {sec / t_eval:8.1f} {err:>9s} {elem:>11s}')
    print(f'ratios: per-frequency solve / eval = {t_loop / t_eval:.0f}x, '
          f'scipy.signal.freqresp / eval = {t_scipy / t_eval:.0f}x, '
          f'batched direct / eval = {t_batched / t_eval:.0f}x')
    error = response_error(h, h_loop)
    ok = t_eval * 1e3 <= TARGET_MS and error <= TARGET_ERROR
    print(f'target eval <= {TARGET_MS:g} ms and error <= {TARGET_ERROR:g}: '
          f'{"PASS" if ok else "MISS"} ({t_eval * 1e3:.2f} ms, {error:.1e})')
    return ok


def cases_per_second(cases: int) -> None:
    print(f'\n=== limit cases per second, serial, {cases} cases each, preset plausible')
    stiffness = np.geomspace(3e4, 3e5, cases)
    road = RandomRoad.from_class('E')     # the limit is reached (~70 km/h): bisection too

    def random_cases():
        return [ride_limit(RandomRoadCase(vehicle=VehicleSpec(seat_stiffness=float(k)),
                                          road=road)) for k in stiffness]

    t0 = time.perf_counter()
    results = random_cases()
    cold = time.perf_counter() - t0
    warm, _ = best_time(random_cases, 3, budget=30.0)      # responses cached: min of 3
    evaluations = np.mean([len(r.speed_kmh) + len(r.refinement_speed_kmh) + 1 * r.reached
                           for r in results])
    t0 = time.perf_counter()
    obstacle = [ride_limit(ObstacleCase(vehicle=VehicleSpec(seat_stiffness=float(k)),
                                        height_m=0.2)) for k in stiffness]
    t_obstacle = time.perf_counter() - t0
    obstacle_evaluations = np.mean([len(r.speed_kmh) + len(r.refinement_speed_kmh)
                                    + 1 * r.reached for r in obstacle])
    head = f'{"case kind":52s} {"cases/s":>9s} {"ms/case":>9s} {"evals/case":>10s}'
    print(head)
    print('-' * len(head))
    for name, total, evals in (
            ('frequency domain, new seat per case (cold)', cold, evaluations),
            ('frequency domain, responses cached (warm, min of 3)', warm, evaluations),
            ('time domain (half-round 0.2 m), new seat per case', t_obstacle,
             obstacle_evaluations)):
        print(f'{name:52s} {cases / total:9.1f} {total / cases * 1e3:9.1f} {evals:10.1f}')
    print(f'ratio frequency-domain (warm) / time-domain cases per second: '
          f'{t_obstacle / warm:.0f}x')

    # Where one frequency-domain evaluation's time goes (warm vehicle, 40 km/h).
    vehicle = VehicleSpec(seat_stiffness=float(stiffness[0]))
    speed = speed_from_kmh(40.0)
    n = spatial_grid(road)
    freq = n * speed
    parts = {
        'seat response (modal product + lags)': lambda: vehicle.seat_response(freq, speed),
        'absorbed-power K(f)': lambda: absorbed_power_coefficient(freq),
        'Wk(f) (analogue sections)': lambda: weighting_response('Wk', freq),
        'Wk integral (weighted_rms_from_spectrum)':
            lambda: weighted_rms_from_spectrum(freq, np.ones_like(freq)),
    }
    print('one frequency-domain evaluation (2000 points), min of 20 runs:')
    for name, fn in parts.items():
        sec, _ = best_time(fn, 20)
        print(f'  {name:44s} {sec * 1e3:7.3f} ms')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--preset', default='both', choices=('plausible', 'paper', 'both'))
    parser.add_argument('--repeats', type=int, default=20)
    parser.add_argument('--cases', type=int, default=20)
    parser.add_argument('--blas-threads', help='OPENBLAS_NUM_THREADS (default 1)')
    args = parser.parse_args()
    presets = ('paper', 'plausible') if args.preset == 'both' else (args.preset,)
    for preset in presets:
        frequency_response_part(preset, args.repeats)
    cases_per_second(args.cases)


if __name__ == '__main__':
    main()
