"""Streaming ISO 2631-1 evaluation for a live signal fed block by block."""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from . import metrics
from .weighting import weighting_sos


class RunningComfort:
    """Weighted r.m.s., VDV, exponential running r.m.s. and MTVV of a growing record.

    The weighted part of :class:`~.figures.SignalFiguresAccumulator` (which adds the
    unweighted figures and the absorbed power). Feeding a signal in blocks of any size gives
    the same figures as one pass over the whole record: the weighting filter and the
    running-r.m.s. recursion carry their state between blocks, and the record starts from
    rest. The work per block is a few vectorised passes.

    Parameters
    ----------
    weighting : str or None
        Weighting name (``'Wk'``, ``'Wd'``, ...); ``None`` evaluates unweighted.
    fs : float
        Sample rate in Hz (>= 500 Hz for Wk and Wd, see ``weighting_sos``).
    tau : float
        Exponential running r.m.s. integration time, s.
    """

    def __init__(self, weighting: str | None, fs: float, tau: float = metrics.DEFAULT_TAU):
        self.fs = metrics.check_positive(fs, 'fs', 'Hz')
        self.tau = metrics.check_positive(tau, 'tau', 's')
        self.weighting = weighting
        self._sos = None if weighting is None else weighting_sos(weighting, self.fs)
        self._decay = metrics.exponential_decay(self.fs, self.tau)
        self.reset()

    def reset(self) -> None:
        """Forget everything: back to rest, no samples."""
        self._filter_state = None if self._sos is None else np.zeros((self._sos.shape[0], 2))
        self._running_state = np.zeros(1)
        self._running_mean_square = 0.0
        self._maximum_running_mean_square = 0.0
        self._sample_count = 0
        self._sum_square = 0.0
        self._sum_fourth = 0.0
        self._peak = 0.0

    def update(self, samples: ArrayLike) -> np.ndarray:
        """Add a block of acceleration samples (m/s^2, 1-D); return its weighted samples.

        An empty block changes nothing. A block that is not 1-D or holds non-finite
        values raises :class:`~.errors.ComfortError` and leaves the state unchanged.
        """
        x = np.asarray(samples, dtype=float)
        if x.size == 0:
            return np.zeros(0)
        x = metrics.as_signal(x, 'samples')
        if self._sos is None:
            weighted = x
        else:
            weighted, self._filter_state = signal.sosfilt(self._sos, x, zi=self._filter_state)
        squared = weighted * weighted
        running, self._running_state = signal.lfilter(
            [1.0 - self._decay], [1.0, -self._decay], squared, zi=self._running_state)
        self._running_mean_square = float(running[-1])
        self._maximum_running_mean_square = max(self._maximum_running_mean_square,
                                                float(np.max(running)))
        self._sample_count += x.size
        self._sum_square += float(np.sum(squared))
        self._sum_fourth += float(np.sum(squared * squared))
        self._peak = max(self._peak, float(np.max(np.abs(weighted))))
        return weighted

    @property
    def sample_count(self) -> int:
        """Samples seen since the start (or the last :meth:`reset`)."""
        return self._sample_count

    @property
    def duration(self) -> float:
        """Record length so far, s."""
        return self._sample_count / self.fs

    @property
    def running_rms(self) -> float:
        """Current exponential running r.m.s. a_w(t0), m/s^2."""
        return math.sqrt(max(self._running_mean_square, 0.0))

    @property
    def weighted_rms(self) -> float:
        """a_w of everything so far, m/s^2 (0 before any sample)."""
        count = self._sample_count
        return math.sqrt(self._sum_square / count) if count else 0.0

    @property
    def weighted_peak(self) -> float:
        """Peak |a_w| so far, m/s^2."""
        return self._peak

    @property
    def vdv(self) -> float:
        """Vibration dose value so far (ISO 2631-1 Eq. 5), m/s^1.75."""
        return (self._sum_fourth / self.fs) ** 0.25

    @property
    def mtvv(self) -> float:
        """Maximum of the exponential running r.m.s. so far (ISO 2631-1 Eq. 4), m/s^2."""
        return math.sqrt(max(self._maximum_running_mean_square, 0.0))

    @property
    def crest_factor(self) -> float:
        """Peak |a_w| / a_w (ISO 2631-1 §6.2); NaN while a_w = 0."""
        value = self.weighted_rms
        return self._peak / value if value > 0.0 else math.nan
