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

Part 2, limit cases per second, serial (one process):
  * frequency domain: RandomRoadCase on class E, absorbed power 6 W, default scan (5..80
    km/h by 5, bisection to 0.1 km/h), each case a new seat stiffness (a cold vehicle: its
    decomposition is part of the case) and the same cases again (warm: cached responses,
    what a sweep over roads and speeds of one seat design costs);
  * time domain: ObstacleCase (half-round 0.2 m, peak 2.5 g, same scan), new seats.
  Where the time of a frequency-domain evaluation goes: seat response (modal product and
  lags), the weightings K(f) and Wk(f) at the speed's frequencies, the integrals.

Part 3, campaign cases per second (afv_mobility.campaigns, the README's 1000-case example
docs/campaigns/mobility-1000.yaml, limits included), its frequency-domain cases (random
roads) and its time-domain cases (obstacles) apart: serial (this process) vs a 2-worker
LocalCluster on 127.0.0.1 (one cluster for all runs), and the ratio. Where the time goes:
cluster start and stop, the workers' first import of the case code, the scheduling
overhead per task (empty tasks), and the random-road campaign at several batch sizes.
"""
from __future__ import annotations

import argparse
import functools
import os
import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

if '--blas-threads' in sys.argv:
    os.environ['OPENBLAS_NUM_THREADS'] = sys.argv[sys.argv.index('--blas-threads') + 1]
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np  # noqa: E402
from afv_mobility.ride_limits import (  # noqa: E402
    ObstacleCase,
    RandomRoad,
    RandomRoadCase,
    VehicleSpec,
    ride_limit,
)
from afv_mobility.ride_limits.random_road import spatial_grid  # noqa: E402
from scipy import signal  # noqa: E402
from timing import best_time as _best_time  # noqa: E402  (bench/timing.py)

from afv_dynamics.comfort import (  # noqa: E402
    absorbed_power_coefficient,
    weighted_rms_from_spectrum,
    weighting_response,
)
from afv_dynamics.model import DOF_NAMES, build_model, load_preset  # noqa: E402
from afv_dynamics.model.freqresp import FrequencyResponse  # noqa: E402
from afv_terrain.wheels import speed_from_kmh  # noqa: E402

FREQ = np.geomspace(0.1, 100.0, 2000)
OUTPUTS = [f'{dof}.displacement' for dof in DOF_NAMES]
TARGET_MS, TARGET_ERROR = 5.0, 1e-9
#: Min wall time of several runs, within 2 s per measurement unless a call says otherwise.
best_time = functools.partial(_best_time, budget=2.0)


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


def campaign_part(path: str, batch_sizes: tuple[int, ...]) -> None:
    import tempfile

    from afv_mobility.campaigns import SERIAL, load_campaign, run_campaign
    from afv_mobility.campaigns.execute import noop
    from distributed import Client, get_task_stream

    base = load_campaign(path)
    kinds = {
        'frequency domain (random roads)': base.axes.replace(obstacle_height_m=()),
        'time domain (half-round obstacles)': base.axes.replace(road_class=(),
                                                                rms_elevation_m=()),
    }
    print(f'\n=== campaign cases per second: {path} ({base.size()} cases, limits '
          f'{"on" if base.limits else "off"}, batch size {base.run.batch_size}), serial vs a '
          '2-worker LocalCluster')
    t0 = time.perf_counter()
    with Client(n_workers=2, threads_per_worker=1, processes=True, host='127.0.0.1',
                dashboard_address='127.0.0.1:0', silence_logs=50) as client:
        started = time.perf_counter() - t0
        t0 = time.perf_counter()
        client.run(lambda: __import__('afv_mobility.campaigns.evaluate'))
        warm_imports = time.perf_counter() - t0
        empty = list(range(400))
        t0 = time.perf_counter()
        client.gather(client.map(noop, empty, pure=False))
        per_task = (time.perf_counter() - t0) / len(empty)
        head = (f'{"cases":36s} {"n":>5s} {"serial c/s":>10s} {"dask c/s":>9s} '
                f'{"ratio":>6s} {"ms/case":>8s} {"ms/batch":>9s}')
        print(head)
        print('-' * len(head))
        notes = []
        with tempfile.TemporaryDirectory() as tmp:
            for n, (name, axes) in enumerate(kinds.items()):
                campaign = replace(base, axes=axes)
                serial = run_campaign(campaign, f'{tmp}/s{n}', SERIAL, progress=False)
                with get_task_stream(client) as stream:
                    dask = run_campaign(campaign, f'{tmp}/d{n}', 'local', progress=False,
                                        client=client)
                assert serial.table.equals(dask.table), 'serial and Dask tables differ'
                s_rate = serial.cases / serial.wall_s
                d_rate = dask.cases / dask.wall_s
                print(f'{name:36s} {serial.cases:5d} {s_rate:10.1f} {d_rate:9.1f} '
                      f'{d_rate / s_rate:6.2f} {serial.wall_s / serial.cases * 1e3:8.2f} '
                      f'{serial.wall_s / serial.batches * 1e3:9.1f}')
                spent = {}
                for task in stream.data:
                    for part in task['startstops']:
                        spent[part['action']] = (spent.get(part['action'], 0.0)
                                                 + part['stop'] - part['start'])
                notes.append(f'  {name}: dask wall {dask.wall_s:.2f} s x 2 workers = '
                             f'{2 * dask.wall_s:.2f} worker-s, of which '
                             + ', '.join(f'{k} {v:.2f} s' for k, v in sorted(spent.items()))
                             + f'; serial {serial.wall_s:.2f} s (compute in one process)')
            random = replace(base, axes=kinds['frequency domain (random roads)'])
            rates = []
            for size in batch_sizes:
                campaign = replace(random, run=random.run.replace(batch_size=size))
                run = run_campaign(campaign, f'{tmp}/b{size}', 'local', progress=False,
                                   client=client)
                rates.append(f'{size}: {run.cases / run.wall_s:.0f}')
        print('random-road campaign on the cluster again (warm worker caches: its limits are '
              'cached, the least work per case, where scheduling shows most), cases/s by '
              'batch size: ' + ', '.join(rates))
        print('worker time (task stream: compute, transfer, deserialize):')
        print('\n'.join(notes))
        t0 = time.perf_counter()
    stopped = time.perf_counter() - t0
    print(f'where the time goes: cluster start {started:.2f} s, stop {stopped:.2f} s, the '
          f'workers\' first import of the case code {warm_imports:.2f} s, one empty task '
          f'{per_task * 1e3:.2f} ms (map + gather of {len(empty)}, 2 workers); each dask run '
          'also builds its vehicles\' responses again in each worker (cold caches). Load '
          f'average (1, 5, 15 min) {os.getloadavg()[0]:.1f} {os.getloadavg()[1]:.1f} '
          f'{os.getloadavg()[2]:.1f} on {os.cpu_count()} cores: other work shares them.')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--preset', default='both', choices=('plausible', 'paper', 'both'))
    parser.add_argument('--repeats', type=int, default=20)
    parser.add_argument('--cases', type=int, default=20)
    parser.add_argument('--blas-threads', help='OPENBLAS_NUM_THREADS (default 1)')
    parser.add_argument('--campaign', default=str(Path(__file__).resolve().parents[1] / 'docs'
                                                  / 'campaigns' / 'mobility-1000.yaml'),
                        help='campaign of part 3 (default: the README example)')
    parser.add_argument('--parts', default='1,2,3', help='parts to run (comma-separated)')
    parser.add_argument('--batch-sizes', default='1,5,20,80',
                        help='part 3: batch sizes tried on the cluster (comma-separated)')
    args = parser.parse_args()
    presets = ('paper', 'plausible') if args.preset == 'both' else (args.preset,)
    parts = {int(v) for v in args.parts.split(',')}
    if 1 in parts:
        for preset in presets:
            frequency_response_part(preset, args.repeats)
    if 2 in parts:
        cases_per_second(args.cases)
    if 3 in parts:
        campaign_part(args.campaign, tuple(int(v) for v in args.batch_sizes.split(',')))


if __name__ == '__main__':
    main()      # under `if __name__ == '__main__'`: the Dask workers are spawned
