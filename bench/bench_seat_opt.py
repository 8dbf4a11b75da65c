"""Benchmark of afv_seat_opt: method 2 with the paper's GA settings and the comfort
optimisation of Kp, Cp on the paper's track. Prints wall time, evaluations, and ratios to
baselines measured in the same run (one objective evaluation). Targets: < 10 s, < 60 s.
"""
from __future__ import annotations

import time

import numpy as np

from afv_seat_opt.comfort_opt import ComfortProblem, optimise_comfort
from afv_seat_opt.invariant_points import (
    PAPER_BOUNDS,
    VARIABLES,
    method2_log_objective,
    method2_optimise,
)


def _time(fn, repeat: int) -> float:
    t0 = time.perf_counter()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - t0) / repeat


def main() -> None:
    x = np.array([np.mean(PAPER_BOUNDS[k]) for k in VARIABLES])
    one_eval = _time(lambda: method2_log_objective(*x), 2000)
    pop = np.tile(x, (50, 1))
    one_generation = _time(lambda: method2_log_objective(*pop.T), 500)
    t0 = time.perf_counter()
    r = method2_optimise(seed=1)
    wall = time.perf_counter() - t0
    print(f'method 2 (GA pop 50, <=5000 gen, tol 1e-15, + polish): {wall:.2f} s '
          f'(target < 10 s), {r.n_generations} generations, {r.n_evaluations} evaluations, '
          f'log10 F = {r.log10_objective:.4f}')
    print(f'  baseline: one F evaluation {one_eval * 1e6:.1f} us, one vectorised generation '
          f'{one_generation * 1e6:.1f} us; wall / (evaluations x one eval) = '
          f'{wall / (r.n_evaluations * one_eval):.1f}, wall / (generations x one generation) = '
          f'{wall / (r.n_generations * one_generation):.1f}')

    problem = ComfortProblem()
    problem.evaluate(problem.nominal())   # warm-up: imports and the track inputs
    one_comfort = _time(lambda: problem.evaluate(problem.nominal()), 5)
    t0 = time.perf_counter()
    c = optimise_comfort(problem)          # seed 1: the request default
    wall = time.perf_counter() - t0
    print(f'comfort Kp, Cp on the paper track 40 km/h ({problem.preset}): {wall:.2f} s '
          f'(target < 60 s), {c["n_evaluations"]} evaluations, a_w {c["objective"]:.4f} m/s^2, '
          f'improvement {c["improvement_percent"]:.1f} %')
    print(f'  baseline: one 14-dof track evaluation {one_comfort * 1e3:.1f} ms; '
          f'wall / (evaluations x one eval) = {wall / (c["n_evaluations"] * one_comfort):.2f}')


if __name__ == '__main__':
    main()
