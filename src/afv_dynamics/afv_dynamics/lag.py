"""How far the model's output lags the wall clock in real-time runs (pure Python, no rclpy).

In a real-time run the terrain stamps sample k with the wall (system) time at which it is
due (its clock at the start + k / rate) and publishes it then; the lag of an output is the
wall time at which the dynamics node publishes it minus that stamp: terrain batching,
transport, queueing and the model step together. A graph that keeps real time has a lag
of a few milliseconds; one that cannot keep up has a lag that grows until its queues
overflow. In fast mode the stamps are simulation time, which no wall clock can be
compared with: there is no lag to report (:class:`LagMonitor` is then not applicable).

"Behind real time" is judged on the recent window, not on one late sample: more than 5 %
of the last ``window`` outputs (at least ``MIN_JUDGED`` of them) past the limit, i.e. the
window's 95th percentile is past it. One start-up hiccup is counted (``over_limit``, max)
but does not say the graph cannot keep up.

The monitor is driven with stamps and wall times given by the caller, so tests feed it a
fake clock.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_MAX_LAG_S = 0.050
DEFAULT_WINDOW = 5000       # outputs in the recent window (5 s at 1 kHz)
PERCENTILE = 95.0
MIN_JUDGED = 100            # outputs the window needs before it can say "behind"


@dataclass(frozen=True)
class LagSummary:
    """The lag of a run: the latest, the largest, and the 95th percentile of a recent window."""

    applicable: bool
    reason: str = ''                  # why there is no lag, when not applicable
    samples: int = 0                  # outputs measured in the run
    current_s: float = float('nan')
    max_s: float = float('nan')
    p95_s: float = float('nan')       # over the last ``window_samples`` outputs
    window_samples: int = 0
    over_limit: int = 0               # outputs of the run that lagged more than the limit
    limit_s: float = DEFAULT_MAX_LAG_S
    behind: bool = False              # the recent window's p95 is past the limit
    fell_behind: bool = False         # ``behind`` at some moment of the run

    def describe(self) -> str:
        if not self.applicable:
            return f'real-time lag not applicable: {self.reason}'
        if not self.samples:
            return 'real-time lag: no output yet'
        text = (f'output lags the wall clock by {self.current_s * 1e3:.1f} ms (p95 of the last '
                f'{self.window_samples} samples {self.p95_s * 1e3:.1f} ms, max '
                f'{self.max_s * 1e3:.1f} ms); {self.over_limit} of {self.samples} samples over '
                f'the {self.limit_s * 1e3:.0f} ms limit')
        if self.behind:
            text += ': the graph is not keeping real time'
        elif self.fell_behind:
            text += ': the graph fell behind real time during the run'
        return text

    def as_dict(self) -> dict[str, object]:
        if not self.applicable:
            return {'applicable': False, 'reason': self.reason, 'limit_s': self.limit_s}
        return {'applicable': True, 'samples': self.samples, 'current_s': self.current_s,
                'max_s': self.max_s, 'p95_s': self.p95_s, 'window_samples': self.window_samples,
                'over_limit': self.over_limit, 'limit_s': self.limit_s, 'behind': self.behind,
                'fell_behind': self.fell_behind}


class LagMonitor:
    """Lag of each output behind the wall clock: ``wall_ns - stamp_ns`` at publication."""

    def __init__(self, limit_s: float = DEFAULT_MAX_LAG_S, window: int = DEFAULT_WINDOW) -> None:
        if window < 1:
            raise ValueError(f'lag window: expected >= 1 sample, got {window}')
        self._lags = np.empty(window)
        self._late = np.zeros(window, dtype=bool)
        self._judged = min(MIN_JUDGED, window)      # outputs before "behind" can be said
        self.limit_s = limit_s
        self.reset()

    @property
    def limit_s(self) -> float:
        return self._limit_s

    @limit_s.setter
    def limit_s(self, value: float) -> None:
        if not value > 0:
            raise ValueError(f'max_lag_s: expected > 0 s, got {value}')
        self._limit_s = float(value)
        if hasattr(self, '_count'):     # judge the window again against the new limit
            filled = self._filled()
            self._late[:filled] = self._lags[:filled] > self._limit_s
            self._late_in_window = int(self._late[:filled].sum())

    def reset(self, reason: str | None = None) -> None:
        """Start a new run; ``reason`` given: its stamps are not wall-clock times (no lag)."""
        self._reason = reason
        self._count = 0
        self._next = 0
        self._current = float('nan')
        self._max = -float('inf')
        self._over = 0
        self._late[:] = False
        self._late_in_window = 0
        self._fell_behind = False

    @property
    def applicable(self) -> bool:
        return self._reason is None

    def _filled(self) -> int:
        return min(self._count, len(self._lags))

    @property
    def behind(self) -> bool:
        """More than 5 % of the recent window past the limit (O(1): for every sample)."""
        filled = self._filled()
        return (filled >= self._judged
                and self._late_in_window > (1.0 - PERCENTILE / 100.0) * filled)

    def record(self, stamp_ns: int, wall_ns: int) -> float | None:
        """The lag (s) of an output stamped ``stamp_ns`` published at ``wall_ns``."""
        if self._reason is not None:
            return None
        lag = (wall_ns - stamp_ns) * 1e-9
        late = lag > self._limit_s
        i = self._next
        self._late_in_window += late - bool(self._late[i])
        self._lags[i] = lag
        self._late[i] = late
        self._next = (i + 1) % len(self._lags)
        self._count += 1
        self._current = lag
        if lag > self._max:
            self._max = lag
        self._over += late
        # "behind" can only start with a late output or when the window is first judged.
        if not self._fell_behind and (late or self._count == self._judged) and self.behind:
            self._fell_behind = True
        return lag

    def summary(self) -> LagSummary:
        if self._reason is not None:
            return LagSummary(False, self._reason, limit_s=self._limit_s)
        if not self._count:
            return LagSummary(True, limit_s=self._limit_s)
        recent = self._lags[:self._filled()]
        return LagSummary(True, samples=self._count, current_s=self._current, max_s=self._max,
                          p95_s=float(np.percentile(recent, PERCENTILE)),
                          window_samples=len(recent), over_limit=self._over,
                          limit_s=self._limit_s, behind=self.behind,
                          fell_behind=self._fell_behind)
