"""Drive the model from a stream of stamped wheel inputs (pure Python, no rclpy).

The dynamics node is a thin wrapper around :class:`RideStream`: each wheel-input
sample advances the model exactly from the previous sample's stamp to its own (FOH
between samples). Stamps are integer nanoseconds, so the same input sequence gives
bit-identical outputs whatever the wall-clock timing. A stamp that does not move
forward is rejected (never integrated); a step longer than ``gap_factor`` times the
nominal period is integrated but reported as a gap.

A run knows whether it is complete: the producer announces its sample count
(:meth:`RideStream.announce`, the terrain's 'started' status) and may say it is done
(:meth:`RideStream.mark_done`); a run that ends (:meth:`RideStream.reset`) before it has
seen the announced count is incomplete, and its figures are only those of the part seen.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from afv_dynamics.comfort import SignalFiguresAccumulator, minimum_sample_rate
from afv_dynamics.model import VehicleOccupantModel
from afv_dynamics.model.stepper import Stepper
from afv_interfaces.errors import InputError

COMFORT_OUTPUTS = {'seat': 'seat.acceleration', 'head': 'head.acceleration'}
COMFORT_BLOCK = 100     # samples buffered per comfort update (sosfilt per block, not per sample)


class StampError(InputError):
    """An input stamp that does not advance the model."""


@dataclass
class StreamCounters:
    """Counters over every run of the stream (``samples`` of all runs together)."""

    samples: int = 0
    runs: int = 0
    gaps: int = 0
    backwards_stamps: int = 0
    rejected_messages: int = 0
    largest_gap_s: float = 0.0
    incomplete_runs: int = 0     # runs that ended before their announced sample count

    def as_dict(self) -> dict[str, float | int]:
        return dict(self.__dict__)

    @property
    def problems(self) -> int:
        """How many problems were seen (any makes the stream's diagnostics WARN)."""
        return self.gaps + self.backwards_stamps + self.rejected_messages + self.incomplete_runs


@dataclass(frozen=True)
class RunCompleteness:
    """How much of a run the stream has seen, against what its producer announced."""

    samples_seen: int
    samples_announced: int | None = None    # None: no count announced (or an endless run)
    terrain_done: bool = False              # the producer said it published its last sample

    @property
    def complete(self) -> bool | None:
        """True once every announced sample was seen; None when nothing was announced."""
        if self.samples_announced is None:
            return None
        return self.samples_seen >= self.samples_announced

    @property
    def missing(self) -> int | None:
        if self.samples_announced is None:
            return None
        return max(0, self.samples_announced - self.samples_seen)

    def describe(self) -> str:
        """One line: what was seen of what was announced."""
        if self.samples_announced is None:
            return (f'{self.samples_seen} samples seen; no sample count was announced, so '
                    'completeness is unknown')
        text = f'{self.samples_seen} of {self.samples_announced} announced samples seen'
        if self.complete:
            return text
        return text + ('; the producer said done, so samples were lost' if self.terrain_done
                       else "; the producer never said 'done'")

    def as_dict(self) -> dict[str, bool | int | None]:
        """The keys that mark figures as complete or partial (diagnostics, comfort, JSON);
        None = unknown (nothing announced).
        """
        return {'complete': self.complete, 'samples_seen': self.samples_seen,
                'samples_announced': self.samples_announced, 'terrain_done': self.terrain_done}


@dataclass(frozen=True)
class StepOutput:
    stamp_ns: int
    outputs: np.ndarray          # all model outputs at the stamp
    gap_s: float | None = None   # set when this step bridged a gap


@dataclass
class RideStream:
    """One model fed sample by sample; ``reset()`` ends a run."""

    model: VehicleOccupantModel
    gap_factor: float = 1.5
    nominal_period_s: float | None = None     # None: learnt from the first step
    counters: StreamCounters = field(default_factory=StreamCounters)

    def __post_init__(self) -> None:
        self._configured_period = self.nominal_period_s
        self._stepper = Stepper(self.model)
        self._last_ns: int | None = None
        self._comfort: dict[str, SignalFiguresAccumulator] = {}
        self._buffer: list[np.ndarray] = []
        self._comfort_rows = [self.model.output_index(n) for n in COMFORT_OUTPUTS.values()]
        self.comfort_disabled_reason: str | None = None
        self._first_ns: int | None = None
        self._run_samples = 0
        self._announced: int | None = None
        self._done = False

    @property
    def running(self) -> bool:
        return self._last_ns is not None

    @property
    def last_stamp_ns(self) -> int | None:
        return self._last_ns

    @property
    def first_stamp_ns(self) -> int | None:
        """Stamp of the current run's first sample (None before it)."""
        return self._first_ns

    def announce(self, samples: int | None) -> None:
        """The current (or, before its first sample, the next) run has ``samples`` samples."""
        if samples is not None and samples < 0:
            raise ValueError(f'announced sample count: expected >= 0, got {samples}')
        self._announced = samples

    def mark_done(self) -> None:
        """The producer has published the current run's last sample."""
        self._done = True

    def completeness(self) -> RunCompleteness:
        """What the current run has seen so far, against its announced count."""
        return RunCompleteness(self._run_samples, self._announced, self._done)

    def reset(self, model: VehicleOccupantModel | None = None) -> RunCompleteness | None:
        """End the current run; the next sample starts a new one from rest.

        Returns the ended run's completeness (None if it had no sample); an ended run
        short of its announced count counts in ``counters.incomplete_runs``.
        """
        ended = self.completeness() if self._run_samples else None
        if ended is not None and ended.complete is False:
            self.counters.incomplete_runs += 1
        self.flush_comfort()
        if model is not None:
            self.model = model
            self._comfort_rows = [model.output_index(n) for n in COMFORT_OUTPUTS.values()]
        self._stepper = Stepper(self.model)
        self._last_ns = None
        self._comfort = {}
        self._buffer = []
        # A new run may come at another rate: learn its period again.
        self.nominal_period_s = self._configured_period
        self.comfort_disabled_reason = None
        self._first_ns = None
        self._run_samples = 0
        self._announced = None
        self._done = False
        return ended

    def feed(self, stamp_ns: int, u: np.ndarray) -> StepOutput:
        """Advance to ``stamp_ns`` with input ``u``; raises StampError if it goes backwards."""
        if self._last_ns is None:
            y = self._stepper.reset(u)
            self._last_ns = self._first_ns = stamp_ns
            self.counters.runs += 1
            self.counters.samples += 1
            self._run_samples = 1
            self._record(y)
            return StepOutput(stamp_ns, y)
        step_ns = stamp_ns - self._last_ns
        if step_ns <= 0:
            self.counters.backwards_stamps += 1
            raise StampError(f'input stamp {stamp_ns} ns does not advance on the previous '
                             f'{self._last_ns} ns (step {step_ns} ns): sample not integrated')
        dt = step_ns * 1e-9
        gap = None
        if self.nominal_period_s is None:
            self.nominal_period_s = dt
        elif dt > self.gap_factor * self.nominal_period_s:
            gap = dt
            self.counters.gaps += 1
            self.counters.largest_gap_s = max(self.counters.largest_gap_s, dt)
        y = self._stepper.step(dt, u)
        self._last_ns = stamp_ns
        self.counters.samples += 1
        self._run_samples += 1
        self._record(y)
        return StepOutput(stamp_ns, y, gap)

    # --- live comfort (ISO 2631-1 Wk) -----------------------------------------
    def _record(self, y: np.ndarray) -> None:
        if self.comfort_disabled_reason is None:
            self._buffer.append(y[self._comfort_rows])
            if len(self._buffer) >= COMFORT_BLOCK:
                self.flush_comfort()

    def flush_comfort(self) -> None:
        if not self._buffer or self.nominal_period_s is None:
            return
        rate = 1.0 / self.nominal_period_s
        if not self._comfort:
            needed = minimum_sample_rate('Wk')
            if rate < needed:
                self.comfort_disabled_reason = (f'input rate {rate:.1f} Hz is below the '
                                                f'{needed:.0f} Hz the Wk weighting needs')
                self._buffer = []
                return
            self._comfort = {k: SignalFiguresAccumulator(rate, 'Wk') for k in COMFORT_OUTPUTS}
        block = np.array(self._buffer)
        self._buffer = []
        for column, key in enumerate(COMFORT_OUTPUTS):
            self._comfort[key].update(block[:, column])

    def comfort(self) -> dict[str, dict]:
        """Figures of the current run so far ({} before any): per output the
        :class:`~afv_dynamics.comfort.SignalFigures` keys and ``running_rms_m_s2``.
        """
        self.flush_comfort()
        return {key: {**c.figures().to_dict(), 'running_rms_m_s2': c.running_rms_m_s2}
                for key, c in self._comfort.items() if c.sample_count}
