"""Drive the model from a stream of stamped wheel inputs (pure Python, no rclpy).

The dynamics node is a thin wrapper around :class:`RideStream`: each wheel-input
sample advances the model exactly from the previous sample's stamp to its own (FOH
between samples). Stamps are integer nanoseconds, so the same input sequence gives
bit-identical outputs whatever the wall-clock timing. A stamp that does not move
forward is rejected (never integrated); a step longer than ``gap_factor`` times the
nominal period is integrated but reported as a gap.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from afv_dynamics.comfort import RunningComfort, minimum_sample_rate
from afv_dynamics.model import VehicleOccupantModel
from afv_dynamics.model.stepper import Stepper

COMFORT_OUTPUTS = {'seat': 'seat.acceleration', 'head': 'head.acceleration'}
COMFORT_BLOCK = 100     # samples buffered per comfort update (sosfilt per block, not per sample)


class StampError(ValueError):
    """An input stamp that does not advance the model."""


@dataclass
class StreamCounters:
    samples: int = 0
    runs: int = 0
    gaps: int = 0
    backwards_stamps: int = 0
    rejected_messages: int = 0
    largest_gap_s: float = 0.0

    def as_dict(self) -> dict[str, float | int]:
        return dict(self.__dict__)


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
        self._comfort: dict[str, RunningComfort] = {}
        self._buffer: list[np.ndarray] = []
        self._comfort_rows = [self.model.output_index(n) for n in COMFORT_OUTPUTS.values()]
        self.comfort_disabled_reason: str | None = None

    @property
    def running(self) -> bool:
        return self._last_ns is not None

    @property
    def last_stamp_ns(self) -> int | None:
        return self._last_ns

    def reset(self, model: VehicleOccupantModel | None = None) -> None:
        """End the current run; the next sample starts a new one from rest."""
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

    def feed(self, stamp_ns: int, u: np.ndarray) -> StepOutput:
        """Advance to ``stamp_ns`` with input ``u``; raises StampError if it goes backwards."""
        if self._last_ns is None:
            y = self._stepper.reset(u)
            self._last_ns = stamp_ns
            self.counters.runs += 1
            self.counters.samples += 1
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
            self._comfort = {k: RunningComfort('Wk', rate) for k in COMFORT_OUTPUTS}
        block = np.array(self._buffer)
        self._buffer = []
        for column, key in enumerate(COMFORT_OUTPUTS):
            self._comfort[key].update(block[:, column])

    def comfort(self) -> dict[str, dict]:
        """Running ISO 2631-1 figures of the current run ({} before any)."""
        self.flush_comfort()
        return {key: {'running_rms': c.running_rms, **c.figures().to_dict()}
                for key, c in self._comfort.items() if c.sample_count}
