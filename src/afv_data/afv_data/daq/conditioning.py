"""Signal conditioning of a recording: offset removal, zero-phase low-pass, resampling.

Order: (1) offset removal, subtracting the mean of the whole record (a piezo
accelerometer carries no static gravity component; what a mean shows is the
amplifier/DAQ offset); (2) zero-phase Butterworth low-pass (``scipy.signal.butter``
as second-order sections, ``sosfiltfilt``: the magnitude response is |H|^2 of the
order-``order`` filter, -6 dB at ``cutoff_hz``, no phase shift), as in the paper
(100 Hz, section 3.2); (3) ``scipy.signal.resample_poly`` to the publication rate
(polyphase FIR with its own anti-aliasing filter: scipy's default design,
``firwin(20 * max(up, down) + 1, 1 / max(up, down), window=('kaiser', 5.0))``,
is -6 dB at the new Nyquist frequency and attenuates by more than 55 dB from
0.6 x the publication rate up, tested; the band between 0.5 and 0.6 x the
publication rate is only partly suppressed, which the low-pass covers when
``cutoff_hz`` is well below it, as with the default 100 Hz at 1 kHz).

Streaming: both operations act locally, so :func:`condition_blocks` applies them
to overlapping windows of a long recording (``filter_padding`` plus
``resample_padding`` on each side) and keeps only the middle of each. For the FIR
resampler the result is the in-memory one (up to rounding); for the IIR filter the
difference is the filter's transient after ``filter_padding`` samples, well below
1e-9 of the signal with the default pad. The windows are independent, so several
can be conditioned at once (``workers``).
"""
from __future__ import annotations

import collections
import math
from collections.abc import Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import numpy as np

from afv_data.daq.errors import DaqError
from afv_data.daq.options import ImportOptions

# scipy.signal (~0.5 s to import) is imported where a filter is designed or run: the import
# loads this module before its first pass over the file, which needs no scipy.

MAX_RATIO_DENOMINATOR = 10_000


@dataclass(frozen=True)
class Conditioning:
    """Parameters of the conditioning chain."""

    sample_rate_hz: float
    # the import's defaults, written once (afv_data.daq.options)
    cutoff_hz: float = ImportOptions.cutoff_hz
    order: int = ImportOptions.order
    publish_rate_hz: float = ImportOptions.publish_rate_hz
    offset: float = 0.0            # subtracted first (m/s^2)

    def __post_init__(self) -> None:
        for name in ('sample_rate_hz', 'cutoff_hz', 'publish_rate_hz'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise DaqError(f'{name} must be a positive number of Hz, got {value!r}')
        if not 1 <= self.order <= 12:
            raise DaqError(f'order must be an integer in [1, 12], got {self.order!r}')
        if self.cutoff_hz >= 0.5 * self.sample_rate_hz:
            raise DaqError(f'cutoff_hz {self.cutoff_hz:g} must be below the Nyquist frequency '
                           f'{0.5 * self.sample_rate_hz:g} Hz of the {self.sample_rate_hz:g} Hz '
                           'recording')
        if not math.isfinite(self.offset):
            raise DaqError(f'offset must be finite, got {self.offset!r}')

    # designed once (a streamed import applies them to hundreds of blocks)
    @cached_property
    def sos(self) -> np.ndarray:
        from scipy import signal
        return signal.butter(self.order, self.cutoff_hz, btype='lowpass', output='sos',
                             fs=self.sample_rate_hz)

    @cached_property
    def resample_taps(self) -> np.ndarray:
        """``resample_poly``'s own default FIR for (up, down), designed once."""
        up, down = self.ratio
        rate = max(up, down) // math.gcd(up, down)
        from scipy import signal
        return signal.firwin(2 * 10 * rate + 1, 1.0 / rate, window=('kaiser', 5.0))

    @property
    def min_samples(self) -> int:
        """Fewest samples the zero-phase filter takes (``sosfiltfilt``'s default padding)."""
        return 3 * (2 * len(self.sos) + 1) + 1

    @cached_property
    def ratio(self) -> tuple[int, int]:
        """(up, down) with publish_rate ~= sample_rate * up / down."""
        fraction = Fraction(self.publish_rate_hz / self.sample_rate_hz).limit_denominator(
            MAX_RATIO_DENOMINATOR)
        if fraction == 0 or abs(float(fraction) * self.sample_rate_hz - self.publish_rate_hz) > \
                1e-6 * self.publish_rate_hz:
            raise DaqError(f'publish_rate_hz {self.publish_rate_hz:g} / sample rate '
                           f'{self.sample_rate_hz:g} Hz is not a ratio of integers up to '
                           f'{MAX_RATIO_DENOMINATOR}')
        return fraction.numerator, fraction.denominator

    @property
    def filter_padding(self) -> int:
        """Samples of overlap for the block-wise zero-phase filter (30 cutoff periods x order)."""
        return int(math.ceil(self.sample_rate_hz / self.cutoff_hz * 30 * max(1, self.order / 4)))

    @property
    def resample_padding(self) -> int:
        """Input samples of overlap for block-wise resample_poly (its FIR half length, x2)."""
        up, down = self.ratio
        half_length = 10 * max(up, down)            # scipy's default (window kaiser 5.0)
        pad = 2 * (half_length // up + 2)
        return int(math.ceil(pad / down) * down)


def lowpass(x: np.ndarray, conditioning: Conditioning) -> np.ndarray:
    """Zero-phase Butterworth low-pass (sosfiltfilt)."""
    x = np.asarray(x, dtype=float)
    if len(x) < conditioning.min_samples:
        raise DaqError(f'{len(x)} samples are too few for the order-{conditioning.order} '
                       f'zero-phase filter (it needs at least {conditioning.min_samples})')
    from scipy import signal
    return signal.sosfiltfilt(conditioning.sos, x)


def resample(x: np.ndarray, conditioning: Conditioning) -> np.ndarray:
    """``scipy.signal.resample_poly`` with its default filter (passed in, not redesigned)."""
    up, down = conditioning.ratio
    if up == down == 1:
        return np.array(x, dtype=float)
    from scipy import signal
    return signal.resample_poly(np.asarray(x, dtype=float), up, down,
                                window=conditioning.resample_taps)


def condition(x: np.ndarray, conditioning: Conditioning) -> np.ndarray:
    """The whole chain in memory: offset, low-pass, resample."""
    return resample(lowpass(np.asarray(x, dtype=float) - conditioning.offset, conditioning),
                    conditioning)


def output_length(n: int, conditioning: Conditioning) -> int:
    up, down = conditioning.ratio
    return -(-n * up // down)


def _windows(blocks: Iterable[np.ndarray], *, pad: int, step: int,
             ) -> Iterator[tuple[np.ndarray, int, int | None]]:
    """Overlapping windows of a stream: ``(window, start of its own part, length or None)``.

    Each window covers ``step`` new samples (its own part; None: all the rest, at the end)
    plus ``pad`` samples on each side where there are any. Windows are independent
    arrays (views of buffers that are never written again).
    """
    buffer = np.empty(0)
    buffer_start = 0           # global index of buffer[0]
    position = 0               # next global input index to emit output for
    for block in blocks:
        buffer = np.concatenate((buffer, np.asarray(block, dtype=float)))
        while buffer_start + len(buffer) >= position + step + pad:
            window_start = max(0, position - pad)
            yield (buffer[window_start - buffer_start:position + step + pad - buffer_start],
                   position - window_start, step)
            position += step
            drop = max(0, position - pad) - buffer_start
            buffer = buffer[drop:]
            buffer_start += drop
    if buffer_start + len(buffer) > position:
        window_start = max(0, position - pad)
        yield buffer[window_start - buffer_start:], position - window_start, None


def _own_part(out: np.ndarray, start: int, length: int | None, up: int, down: int
              ) -> np.ndarray:
    begin = start * up // down
    return out[begin:] if length is None else out[begin:begin + length * up // down]


def condition_blocks(blocks: Iterable[np.ndarray], conditioning: Conditioning,
                     step: int = 1 << 20, workers: int = 1) -> Iterator[np.ndarray]:
    """The chain on a stream of blocks (bounded memory); same result as :func:`condition`.

    Each window gets the low-pass and then the resampler, with both paddings (the
    low-pass transient stays out of what the resampler's kept outputs depend on), so
    windows are independent: ``workers`` > 1 conditions that many at a time in threads
    (scipy's filters release the GIL), at most ``workers + 1`` windows ahead.
    """
    up, down = conditioning.ratio
    step = max(down, step // down * down)
    pad = -(-(conditioning.filter_padding + conditioning.resample_padding) // down) * down
    centred = (np.asarray(b, dtype=float) - conditioning.offset for b in blocks)

    def chain(window: np.ndarray) -> np.ndarray:
        return resample(lowpass(window, conditioning), conditioning)

    windows = _windows(centred, pad=pad, step=step)
    if workers <= 1:
        for window, start, length in windows:
            yield _own_part(chain(window), start, length, up, down)
        return
    pending: collections.deque = collections.deque()
    with ThreadPoolExecutor(workers, thread_name_prefix='afv-daq-condition') as pool:
        try:
            for window, start, length in windows:
                pending.append((pool.submit(chain, window), start, length))
                if len(pending) > workers:
                    done, start, length = pending.popleft()
                    yield _own_part(done.result(), start, length, up, down)
            while pending:
                done, start, length = pending.popleft()
                yield _own_part(done.result(), start, length, up, down)
        finally:
            for done, _, _ in pending:
                done.cancel()
