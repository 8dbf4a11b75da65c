"""Invariant Points Theory (Liu et al., as used in the seed paper, section 3.3).

Method 1 (eq 17) is a closed form for the 2-dof model of Fig. 2::

    Ks' = Kt ms mt / (ms + mt)^2
    Cs' = sqrt(Kt ms^3 mt (ms + 2 mt) / (ms + mt)^4)      (corrected, ERRATA 1)
    Cs' = sqrt(Kt ms^3 mt (ms + 2 mt) / (ms mt)^4)        (as printed)

Only the corrected denominator reproduces the paper's Cs' = 806.94 N s/m. The corrected
pair is exactly the point where Y1 = Y4 = 0 of method 2 (eqs 19 and 22).

Method 2 minimises F = sum b_i Y_i^2 (eqs 18-22) over ms, mt, Cs, Ks, Kt within the
eq-23 bounds with a genetic algorithm. F spans ~15 orders of magnitude inside the bounds
and its minimum sits in a narrow curved valley (Y3 changes sign on a thin surface), so
the global search (pymoo GA or scipy differential_evolution) works on **log10(F)** in
bounds normalised to the unit cube. Its best point is then polished by bounded least
squares on the residuals sqrt(b_i) Y_i (scipy.optimize.least_squares, 'dogbox', exact
Jacobian by complex step): F is a sum of squares, and a Gauss-Newton trust region follows
the valley where log-space L-BFGS-B, SLSQP or Nelder-Mead only crawl. Without the polish a
GA stalls at seed-dependent values near log10 F = 27.1..27.6 (ERRATA 10); with it the paper's
settings reach the same minimiser from every seed tried (ms, mt, Cs, Ks at their lower
bounds, Kt = 105935 N/m, F = 7.70e26). The settings
(:class:`~afv_seat_opt.settings.InvariantGaRequest`) default to the paper's GA settings where
the library has them: population 50, at most 5000 generations, function tolerance 1e-15
(Matlab's "average relative change of the best value over 50 stall generations", reproduced
by pymoo's ``ftol``/``period`` on log10 F). Both searches call a
:class:`~afv_seat_opt.progress.Monitor` at every evaluation and generation (progress,
cancellation).
Matlab's 'rank' scaling, 'uniform' selection and 'heuristic' crossover have no exact
pymoo counterpart; pymoo's GA uses tournament selection, SBX crossover (probability
0.8 here, as the paper's crossover fraction) and polynomial mutation.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import optimize

from afv_interfaces.specs import from_mapping
from afv_seat_opt.errors import SeatOptError, check_nonnegative, check_positive
from afv_seat_opt.paper import (
    PAPER_BOUNDS,
    PAPER_GA_SETTINGS,
    PAPER_METHOD1_RESULT,
    PAPER_METHOD2_POINT,
    PAPER_WEIGHTS,
)
from afv_seat_opt.progress import Monitor
from afv_seat_opt.settings import FORMULAS, METHOD2_VARIABLES, InvariantGaRequest

__all__ = ['PAPER_BOUNDS', 'PAPER_GA_SETTINGS', 'PAPER_METHOD1_RESULT', 'PAPER_METHOD2_POINT',
           'PAPER_WEIGHTS', 'VARIABLES', 'METHOD1_FORMULAS', 'Method1Result', 'Method2Result',
           'method1', 'method1_both', 'method2_terms', 'method2_objective',
           'method2_log_objective', 'evaluate_point', 'method2_optimise']

VARIABLES = METHOD2_VARIABLES
METHOD1_FORMULAS = FORMULAS


# -- method 1 -------------------------------------------------------------------------

@dataclass(frozen=True)
class Method1Result:
    """Ks' (N/m) and Cs' (N s/m) from eq 17 with the chosen damping formula."""

    Ks: float
    Cs: float
    formula: str
    inputs: dict[str, float]

    def as_dict(self) -> dict[str, Any]:
        return {'method': 'invariant-closed-form', 'formula': self.formula,
                'Ks': self.Ks, 'Cs': self.Cs, 'inputs': dict(self.inputs)}


def method1(ms: float, mt: float, Kt: float, formula: str = FORMULAS[0]) -> Method1Result:
    """Eq 17: Ks' = Kt ms mt/(ms+mt)^2 and Cs' with the ``corrected`` or ``as-printed`` formula.

    ms occupant (sprung) mass (kg), mt seat (unsprung) mass (kg), Kt seat spring (N/m).
    """
    ms = check_positive(ms, 'ms')
    mt = check_positive(mt, 'mt')
    Kt = check_positive(Kt, 'Kt')
    if formula not in METHOD1_FORMULAS:
        raise SeatOptError(f'formula: expected one of {METHOD1_FORMULAS}, got {formula!r}')
    total = ms + mt
    ks = Kt * ms * mt / total ** 2
    denominator = total ** 4 if formula == 'corrected' else (ms * mt) ** 4
    cs = math.sqrt(Kt * ms ** 3 * mt * (ms + 2.0 * mt) / denominator)
    return Method1Result(ks, cs, formula, {'ms': ms, 'mt': mt, 'Kt': Kt})


def method1_both(ms: float, mt: float, Kt: float) -> dict[str, Method1Result]:
    """Method 1 with both damping formulas (ERRATA 1), keyed by formula name."""
    return {f: method1(ms, mt, Kt, f) for f in METHOD1_FORMULAS}


# -- method 2 objective ---------------------------------------------------------------

def method2_terms(ms: ArrayLike, mt: ArrayLike, Cs: ArrayLike, Ks: ArrayLike,
                  Kt: ArrayLike) -> tuple[np.ndarray, ...]:
    """Y1..Y4 of eqs 19-22 (broadcasting arrays allowed)."""
    return _terms(tuple(np.asarray(v, dtype=float) for v in (ms, mt, Cs, Ks, Kt)))


_COMPLEX_STEP = 1e-30


def _terms(x) -> tuple:
    """Y1..Y4 without casting (so that complex-step differentiation works)."""
    ms, mt, Cs, Ks, Kt = x
    total = ms + mt
    cs2kt = Cs ** 2 * Kt
    y1 = cs2kt + Ks * (-Kt * ms + Ks * mt)
    y2 = cs2kt * (ms + 2.0 * mt) + 2.0 * Ks * mt * (-Kt * ms + Ks * mt)
    y3 = (-2.0 * Ks ** 2 * total * (-Kt * ms * mt + Ks * total ** 2)
          + cs2kt * (-2.0 * Ks * total ** 2 + Kt * ms * total))
    y4 = -Kt * ms * mt + Ks * total ** 2
    return y1, y2, y3, y4


def method2_objective(ms: ArrayLike, mt: ArrayLike, Cs: ArrayLike, Ks: ArrayLike, Kt: ArrayLike,
                      weights: Sequence[float] = PAPER_WEIGHTS) -> np.ndarray:
    """F = b1 Y1^2 + b2 Y2^2 + b3 Y3^2 + b4 Y4^2 (eq 18)."""
    b = _check_weights(weights)
    y = method2_terms(ms, mt, Cs, Ks, Kt)
    return sum(bi * yi ** 2 for bi, yi in zip(b, y, strict=True))


def method2_log_objective(ms: ArrayLike, mt: ArrayLike, Cs: ArrayLike, Ks: ArrayLike,
                          Kt: ArrayLike, weights: Sequence[float] = PAPER_WEIGHTS) -> np.ndarray:
    """log10(F): the quantity the optimiser minimises (F > 0 except on a null set)."""
    f = method2_objective(ms, mt, Cs, Ks, Kt, weights)
    return np.log10(np.maximum(f, np.finfo(float).tiny))


def _check_weights(weights) -> tuple[float, ...]:
    try:
        b = tuple(float(w) for w in weights)
    except TypeError:
        raise SeatOptError(f'weights: expected four numbers b1..b4, got {weights!r}') from None
    if len(b) != 4:
        raise SeatOptError(f'weights: expected four numbers b1..b4, got {weights!r}')
    for i, w in enumerate(b):
        check_nonnegative(w, f'weights[b{i + 1}]')
    if not any(b):
        raise SeatOptError(f'weights: at least one b_i must be positive, got {weights!r}')
    return b


# -- method 2 optimiser ---------------------------------------------------------------

@dataclass
class Method2Result:
    """Outcome of :func:`method2_optimise`."""

    point: dict[str, float]            # ms, mt, Cs, Ks, Kt of the minimiser found
    objective: float                   # F at the point
    log10_objective: float
    terms: dict[str, float]            # Y1..Y4
    global_point: dict[str, float]     # best point of the global search (before polish)
    global_log10_objective: float
    algorithm: str
    seed: int
    settings: dict[str, Any]
    n_generations: int
    n_evaluations: int
    history: list[tuple[int, int, float]] = field(default_factory=list)  # (gen, evals, best)
    restarts: list[float] = field(default_factory=list)                 # log10 F of each run
    message: str = ''

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {'method': 'invariant-ga', **self.point,
                               'objective': self.objective,
                               'log10_objective': self.log10_objective,
                               'terms': dict(self.terms), 'algorithm': self.algorithm,
                               'seed': self.seed, 'settings': dict(self.settings),
                               'n_generations': self.n_generations,
                               'n_evaluations': self.n_evaluations,
                               'global_search': {'point': dict(self.global_point),
                                                 'log10_objective': self.global_log10_objective},
                               'restarts_log10_objective': list(self.restarts),
                               'history': [{'generation': g, 'evaluations': e,
                                            'best_log10_objective': b}
                                           for g, e, b in self.history],
                               'message': self.message}
        return out


def evaluate_point(point: dict[str, float],
                   weights: Sequence[float] = PAPER_WEIGHTS) -> dict[str, Any]:
    """F, log10 F and Y1..Y4 at a named point (ms, mt, Cs, Ks, Kt)."""
    values = [float(point[k]) for k in VARIABLES]
    y = method2_terms(*values)
    f = float(method2_objective(*values, weights=weights))
    return {'point': dict(zip(VARIABLES, values, strict=True)), 'objective': f,
            'log10_objective': math.log10(f) if f > 0 else float('-inf'),
            'terms': {f'Y{i + 1}': float(v) for i, v in enumerate(y)}}


class _Scaled:
    """log10 F on the unit cube of the bounds (vectorised over rows); every evaluation is
    counted here and reported to the monitor with the least F among it.
    """

    def __init__(self, bounds: dict[str, tuple[float, float]], weights,
                 monitor: Monitor) -> None:
        self.low = np.array([bounds[k][0] for k in VARIABLES])
        self.span = np.array([bounds[k][1] - bounds[k][0] for k in VARIABLES])
        self.weights = weights
        self.monitor = monitor
        self.evaluations = 0

    def physical(self, u: np.ndarray) -> np.ndarray:
        return self.low + np.clip(u, 0.0, 1.0) * self.span

    def count(self, n: int, best_f: float | None = None) -> None:
        self.evaluations += n
        self.monitor.evaluated(n, best_f)

    def __call__(self, u: np.ndarray) -> np.ndarray:
        x = self.physical(np.atleast_2d(u))
        f = method2_objective(*x.T, weights=self.weights)
        self.count(x.shape[0], float(np.min(f)))
        return np.log10(np.maximum(f, np.finfo(float).tiny))


def method2_optimise(settings: InvariantGaRequest | None = None, *, polish: bool = True,
                     monitor: Monitor | None = None, **changes: Any) -> Method2Result:
    """Minimise log10 F (eqs 18-22) within the eq-23 box of ``settings`` by pymoo GA or
    scipy DE (``changes``: settings by name over ``settings``, e.g. ``seed=3``).

    ``restarts`` independent global runs (seeds ``seed``, ``seed + 1``, ...) are made and
    the best is polished by bounded least squares on sqrt(b_i) Y_i (see the module docstring). The
    result is reproducible for a given seed. ``history`` holds the best log10 F per
    generation of the winning run. ``monitor`` sees every evaluation and generation and may
    stop the run (:class:`~afv_seat_opt.errors.OptimisationCancelled`).
    """
    s = from_mapping(InvariantGaRequest, changes, base=settings) if changes else (
        settings if settings is not None else InvariantGaRequest())
    monitor = monitor if monitor is not None else Monitor()
    b, w = s.bounds(), s.weights
    fun = _Scaled(b, w, monitor)
    settings_out = {'population': s.population, 'generations': s.generations,
                    'tolerance': s.function_tolerance, 'stall_generations': s.stall_generations,
                    'restarts': s.restarts, 'polish': polish, 'objective': 'log10(F)',
                    'weights': list(w), 'bounds': {k: list(v) for k, v in b.items()}}
    monitor.stage('search', 'F (eq 18)')
    runs = []
    for r in range(s.restarts):
        run_seed = s.seed + r
        if s.algorithm == 'ga':
            runs.append(_run_ga(fun, s.population, s.generations, s.function_tolerance,
                                s.stall_generations, run_seed))
        else:
            runs.append(_run_de(fun, s.population, s.generations, s.function_tolerance,
                                run_seed))
    best = min(runs, key=lambda run: run[1])
    u0, f0, n_gen, history = best
    u_best = u0
    if polish:
        monitor.stage('polish')
        u_best, _ = _polish(fun, u0, f0)
    x = fun.physical(u_best)
    point = dict(zip(VARIABLES, (float(v) for v in x), strict=True))
    ev = evaluate_point(point, w)
    return Method2Result(
        point=point, objective=ev['objective'], log10_objective=ev['log10_objective'],
        terms=ev['terms'],
        global_point=dict(zip(VARIABLES, (float(v) for v in fun.physical(u0)), strict=True)),
        global_log10_objective=float(f0), algorithm=s.algorithm, seed=s.seed,
        settings=settings_out, n_generations=n_gen, n_evaluations=fun.evaluations,
        history=history, restarts=[float(run[1]) for run in runs],
        message=f'{s.algorithm} best log10 F {f0:.4f}, polished {ev["log10_objective"]:.4f}')


def _run_ga(fun: _Scaled, population: int, generations: int, tolerance: float,
            stall_generations: int, seed: int):
    # Deferred: pymoo takes ~0.5 s to import and only a GA run needs it.
    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.core.callback import Callback
    from pymoo.core.problem import Problem
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.optimize import minimize
    from pymoo.termination.default import DefaultSingleObjectiveTermination

    class _Problem(Problem):
        def __init__(self) -> None:
            super().__init__(n_var=len(VARIABLES), n_obj=1, xl=0.0, xu=1.0)

        def _evaluate(self, x, out, *args, **kwargs):
            out['F'] = fun(x)

    class _History(Callback):
        def __init__(self) -> None:
            super().__init__()
            self.rows: list[tuple[int, int, float]] = []

        def notify(self, algorithm):
            self.rows.append((int(algorithm.n_gen), int(algorithm.evaluator.n_eval),
                              float(algorithm.opt.get('F').min())))
            fun.monitor.generation()

    history = _History()
    termination = DefaultSingleObjectiveTermination(
        xtol=0.0, cvtol=0.0, ftol=tolerance, period=stall_generations,
        n_max_gen=generations)
    algorithm = GA(pop_size=population,
                   crossover=SBX(prob=PAPER_GA_SETTINGS['crossover_probability'], eta=15),
                   eliminate_duplicates=True)
    res = minimize(_Problem(), algorithm, termination, seed=seed, callback=history,
                   verbose=False)
    u = np.asarray(res.X, dtype=float).reshape(-1)
    n_gen = history.rows[-1][0] if history.rows else 0   # pymoo's n_gen runs one ahead at the end
    return u, float(np.atleast_1d(res.F)[0]), n_gen, history.rows


def _run_de(fun: _Scaled, population: int, generations: int, tolerance: float, seed: int):
    rows: list[tuple[int, int, float]] = []

    def callback(intermediate_result):
        rows.append((len(rows) + 1, fun.evaluations, float(intermediate_result.fun)))
        fun.monitor.generation()

    n = len(VARIABLES)
    res = optimize.differential_evolution(
        lambda u: fun(u)[0], [(0.0, 1.0)] * n, popsize=max(1, population // n),
        maxiter=generations, tol=tolerance, atol=0.0, seed=seed, polish=False,
        callback=callback, updating='immediate')
    return np.asarray(res.x, float), float(res.fun), int(res.nit), rows


def _polish(fun: _Scaled, u0: np.ndarray, f0: float) -> tuple[np.ndarray, float]:
    """Bounded least squares on the residuals sqrt(b_i) Y_i (F is a sum of squares).

    scipy.optimize.least_squares ('dogbox', exact Jacobian by complex step) follows the
    narrow valley that a log-space quasi-Newton or Nelder-Mead only crawls along.
    """
    sqrt_b = np.sqrt(np.asarray(fun.weights, dtype=float))

    def residuals(u):
        fun.count(1)
        return sqrt_b * np.array(_terms(fun.low + u * fun.span))

    def jacobian(u):
        x = fun.low + np.asarray(u, float) * fun.span
        fun.count(x.size)
        jac = np.empty((4, x.size))
        for k in range(x.size):
            xc = x.astype(complex)
            xc[k] += 1j * _COMPLEX_STEP
            jac[:, k] = sqrt_b * np.array(_terms(xc)).imag / _COMPLEX_STEP * fun.span[k]
        return jac

    res = optimize.least_squares(residuals, np.clip(u0, 0.0, 1.0), jac=jacobian, bounds=(0.0, 1.0),
                                 method='dogbox', x_scale='jac', xtol=1e-15, ftol=1e-15,
                                 gtol=1e-15, max_nfev=40000)
    u = np.clip(res.x, 0.0, 1.0)
    f = float(fun(u)[0])
    return (u, f) if f < f0 else (np.asarray(u0, float), float(f0))
