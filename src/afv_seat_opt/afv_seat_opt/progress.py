"""Progress and cooperative cancellation of a long optimisation (no rclpy, no threads).

The core's search loops (pymoo GA and NSGA-II, scipy differential evolution, least squares,
COBYQA) call a :class:`Monitor` at every objective evaluation and every generation. It
counts them, keeps the best objective so far, hands a :class:`Progress` snapshot to its
``report`` callback, and raises :class:`~afv_seat_opt.errors.OptimisationCancelled` once its
``cancel`` event is set, so that a search stops within one evaluation wherever it is. Who
watches decides what to do with the snapshots: the node passes them to its publisher
through a :class:`ProgressBoard`, the CLI draws a progress bar. Counts never decrease and
the best objective never worsens; :meth:`Monitor.finish` ends with the result's objective.
"""
from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

from afv_seat_opt.errors import OptimisationCancelled


@dataclass(frozen=True)
class Progress:
    """One snapshot of a run: what it is doing and how far it got."""

    stage: str                         # 'search', 'polish', 'pareto', 'before/after', 'done'
    evaluations: int                   # objective (model) evaluations so far
    generations: int                   # generations so far, over all stages and restarts
    best_objective: float | None       # best objective so far (None: none yet)
    objective_name: str                # what the objective is ('F (eq 18)', 'a_w (m/s^2)')
    elapsed_s: float                   # since the monitor was made
    finished: bool = False             # the last snapshot, best_objective = the result's

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class Monitor:
    """Counts, best objective and the cancel check of one run.

    ``report(progress)`` is called at every change (keep it cheap: the GA calls it for
    every generation); ``cancel`` is checked at the same places; ``clock`` (s) gives the
    elapsed time.
    """

    def __init__(self, report: Callable[[Progress], None] | None = None,
                 cancel: threading.Event | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self._report = report
        self._cancel = cancel
        self._clock = clock
        self._start = clock()
        self.stage_name = 'start'
        self.objective_name = ''
        self.evaluations = 0
        self.generations = 0
        self.best: float | None = None

    def snapshot(self, finished: bool = False) -> Progress:
        return Progress(self.stage_name, self.evaluations, self.generations, self.best,
                        self.objective_name, self._clock() - self._start, finished)

    def check(self) -> None:
        """Raise :class:`OptimisationCancelled` if the run was asked to stop."""
        if self._cancel is not None and self._cancel.is_set():
            raise OptimisationCancelled(f'cancelled during {self.stage_name} after '
                                        f'{self.evaluations} evaluations')

    def _changed(self) -> None:
        if self._report is not None:
            self._report(self.snapshot())
        self.check()

    def stage(self, name: str, objective_name: str | None = None) -> None:
        """A new stage of the run begins."""
        self.stage_name = name
        if objective_name is not None:
            self.objective_name = objective_name
        self._changed()

    def evaluated(self, count: int = 1, candidate: float | None = None) -> None:
        """``count`` evaluations were made; ``candidate`` is the best objective among them
        that the result could take (e.g. feasible), None if none.
        """
        self.evaluations += int(count)
        if candidate is not None and math.isfinite(candidate) and (
                self.best is None or candidate < self.best):
            self.best = float(candidate)
        self._changed()

    def generation(self) -> None:
        """One more generation of a population search."""
        self.generations += 1
        self._changed()

    def finish(self, objective: float | None) -> Progress:
        """The run ended with ``objective``: the last snapshot (no cancel check)."""
        if objective is not None:
            self.best = float(objective)
        self.stage_name = 'done'
        last = self.snapshot(finished=True)
        if self._report is not None:
            self._report(last)
        return last


class ProgressBoard:
    """The latest snapshot of a run, posted by the worker thread and taken by a publisher:
    each posted item is taken at most once, and only the latest one counts.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._latest: Any = None
        self._fresh = False

    def post(self, item: Any) -> None:
        with self._lock:
            self._latest, self._fresh = item, True

    def take(self) -> Any:
        """The item posted since the last take, or None."""
        with self._lock:
            if not self._fresh:
                return None
            self._fresh = False
            return self._latest
