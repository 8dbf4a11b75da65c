"""The figures of one acceleration record: one type for every output of the project.

:class:`SignalFigures` is what ``simulate``, ``ride``, the live comfort topic, ``compare``
and ``seat-opt`` report for a record, under the same keys (:data:`FIGURE_KEYS`, each
named with its unit). :class:`SignalFiguresAccumulator` computes them block by block
(state carried between blocks, memory independent of the record's length);
:func:`signal_figures` in one call. :func:`spectrum_figures` gives the figures a spectrum
determines (no peak, VDV or MTVV), under the same keys.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from . import metrics
from .absorbed_power import absorbed_power_from_spectrum, absorbed_power_sos
from .parameters import canonical_name
from .running import RunningComfort
from .spectrum import spectral_integral, weighted_rms_from_spectrum
from .weighting import minimum_sample_rate

#: The keys of :meth:`SignalFigures.to_dict`, in order (also the JSON schema's).
FIGURE_KEYS = ('peak_m_s2', 'rms_m_s2', 'weighted_rms_m_s2', 'weighted_peak_m_s2',
               'vdv_m_s1_75', 'mtvv_m_s2', 'crest_factor', 'absorbed_power_w', 'duration_s',
               'weighting')
#: The keys of :func:`spectrum_figures`: the figures a spectrum determines.
SPECTRUM_FIGURE_KEYS = ('rms_m_s2', 'weighted_rms_m_s2', 'absorbed_power_w', 'weighting')


@dataclass(frozen=True)
class SignalFigures:
    """Figures of one acceleration record (SI units, the unit in each name).

    Attributes
    ----------
    peak_m_s2, rms_m_s2 : float
        Peak |a| and r.m.s. of the record as given (unweighted), m/s^2.
    weighted_rms_m_s2 : float
        a_w, r.m.s. of the weighted record (ISO 2631-1 Eq. 1), m/s^2.
    weighted_peak_m_s2 : float
        Peak |a_w|, m/s^2.
    vdv_m_s1_75 : float
        Vibration dose value of a_w (Eq. 5), m/s^1.75.
    mtvv_m_s2 : float
        Maximum transient vibration value: maximum of the exponential running r.m.s. of a_w,
        tau = 1 s (Eqs. 3-4), m/s^2.
    crest_factor : float
        weighted_peak / weighted_rms (ISO 2631-1 §6.2); NaN (JSON null) when a_w = 0.
    absorbed_power_w : float
        Average vertical absorbed power of the (unweighted) record, time domain, from rest
        (:func:`~.absorbed_power.absorbed_power_vertical`), W.
    duration_s : float
        Record length, s.
    weighting : str or None
        The ISO 2631-1 weighting of the weighted figures (None: unweighted).
    """

    peak_m_s2: float
    rms_m_s2: float
    weighted_rms_m_s2: float
    weighted_peak_m_s2: float
    vdv_m_s1_75: float
    mtvv_m_s2: float
    crest_factor: float
    absorbed_power_w: float
    duration_s: float
    weighting: str | None

    @property
    def mtvv_ratio(self) -> float:
        """MTVV / a_w (ISO 2631-1 Eq. 7)."""
        return metrics.mtvv_ratio(self.mtvv_m_s2, self.weighted_rms_m_s2)

    @property
    def vdv_ratio(self) -> float:
        """VDV / (a_w T^(1/4)) (ISO 2631-1 Eq. 8)."""
        return metrics.vdv_ratio(self.vdv_m_s1_75, self.weighted_rms_m_s2, self.duration_s)

    @property
    def additional_methods_needed(self) -> bool:
        """MTVV/a_w > 1.5 or VDV/(a_w T^1/4) > 1.75: the basic method is not enough."""
        return metrics.additional_methods_needed(self.mtvv_ratio, self.vdv_ratio)

    def to_dict(self) -> dict[str, float | str | None]:
        """Exactly :data:`FIGURE_KEYS`, in that order."""
        return dataclasses.asdict(self)


class SignalFiguresAccumulator:
    """:class:`SignalFigures` of a record fed block by block (a live run, a long ride).

    Feeding a record in blocks of any size gives the figures of one :func:`signal_figures`
    call on the whole record: the weighting filter, the running r.m.s. and the
    absorbed-power filter carry their state between blocks (the record starts from rest),
    and only a few sums are kept, so memory does not grow with the record.

    Parameters
    ----------
    sample_rate_hz : float
        Sample rate, Hz; at least the weighting's minimum (500 Hz for Wk and Wd, see
        :func:`~.weighting.minimum_sample_rate`), else :class:`~.errors.ComfortError`
        (:func:`signal_figures` upsamples a record sampled slower).
    weighting : str or None
        ISO 2631-1 weighting name (``'Wk'``, ``'Wd'``, ...); None evaluates unweighted.
    tau_s : float
        Integration time of the running r.m.s. (MTVV), s.
    """

    def __init__(self, sample_rate_hz: float, weighting: str | None = 'Wk',
                 tau_s: float = metrics.DEFAULT_TAU) -> None:
        self.weighting = None if weighting is None else canonical_name(weighting)
        self._comfort = RunningComfort(self.weighting, sample_rate_hz, tau_s)
        self.sample_rate_hz = self._comfort.fs
        self._absorbed_sos = absorbed_power_sos(self.sample_rate_hz)
        self.reset()

    def reset(self) -> None:
        """Forget everything: back to rest, no samples."""
        self._comfort.reset()
        self._absorbed_state = np.zeros((self._absorbed_sos.shape[0], 2))
        self._sum_square = 0.0
        self._sum_absorbed = 0.0
        self._peak = 0.0

    def update(self, samples: ArrayLike) -> None:
        """Add a block of accelerations (m/s^2, 1-D, any length; empty changes nothing).

        A block that is not 1-D or holds non-finite values raises
        :class:`~.errors.ComfortError` and leaves the state unchanged.
        """
        x = np.asarray(samples, dtype=float)
        if x.size == 0:
            return
        x = metrics.as_signal(x, 'samples')    # checked before any state changes
        self._comfort.update(x)
        absorbed, self._absorbed_state = signal.sosfilt(self._absorbed_sos, x,
                                                        zi=self._absorbed_state)
        self._sum_square += float(np.sum(x * x))
        self._sum_absorbed += float(np.sum(absorbed * absorbed))
        self._peak = max(self._peak, float(np.max(np.abs(x))))

    @property
    def sample_count(self) -> int:
        """Samples seen since the start (or the last :meth:`reset`)."""
        return self._comfort.sample_count

    @property
    def duration_s(self) -> float:
        """Record length so far, s."""
        return self._comfort.duration

    @property
    def running_rms_m_s2(self) -> float:
        """Current exponential running r.m.s. of a_w (tau_s), m/s^2."""
        return self._comfort.running_rms

    def figures(self) -> SignalFigures:
        """:class:`SignalFigures` of everything so far (zeros and a NaN crest factor if empty)."""
        count = self.sample_count
        comfort = self._comfort
        return SignalFigures(
            peak_m_s2=self._peak,
            rms_m_s2=math.sqrt(self._sum_square / count) if count else 0.0,
            weighted_rms_m_s2=comfort.weighted_rms,
            weighted_peak_m_s2=comfort.weighted_peak,
            vdv_m_s1_75=comfort.vdv,
            mtvv_m_s2=comfort.mtvv,
            crest_factor=comfort.crest_factor,
            absorbed_power_w=self._sum_absorbed / count if count else 0.0,
            duration_s=self.duration_s,
            weighting=self.weighting,
        )


def upsampling_factor(weighting: str | None, sample_rate_hz: float) -> int:
    """Least integer factor that lifts ``sample_rate_hz`` to the weighting's minimum rate."""
    rate = metrics.check_positive(sample_rate_hz, 'fs', 'Hz')
    if weighting is None:
        return 1
    return max(1, math.ceil(minimum_sample_rate(weighting) / rate - 1e-9))


def signal_figures(samples: ArrayLike, sample_rate_hz: float, weighting: str | None = 'Wk',
                   tau_s: float = metrics.DEFAULT_TAU) -> SignalFigures:
    """:class:`SignalFigures` of a whole record (m/s^2, 1-D, at ``sample_rate_hz``).

    The same figures as feeding the record to a :class:`SignalFiguresAccumulator`. A record
    sampled below the weighting's minimum rate is first upsampled by an integer factor
    (``scipy.signal.resample_poly``) for the weighted figures and the absorbed power; peak,
    r.m.s. and duration are those of the samples as given.
    """
    x = metrics.as_signal(samples, 'samples')
    factor = upsampling_factor(weighting, sample_rate_hz)
    if factor == 1:
        accumulator = SignalFiguresAccumulator(sample_rate_hz, weighting, tau_s)
        accumulator.update(x)
        return accumulator.figures()
    accumulator = SignalFiguresAccumulator(float(sample_rate_hz) * factor, weighting, tau_s)
    accumulator.update(signal.resample_poly(x, factor, 1, padtype='line'))
    return dataclasses.replace(accumulator.figures(), peak_m_s2=float(np.max(np.abs(x))),
                               rms_m_s2=metrics.rms(x), duration_s=x.size / sample_rate_hz)


def spectrum_figures(freq_hz: ArrayLike, psd: ArrayLike,
                     weighting: str | None = 'Wk') -> dict[str, float | str | None]:
    """The figures of an acceleration spectrum: :data:`SPECTRUM_FIGURE_KEYS`.

    ``psd`` is the one-sided acceleration PSD, (m/s^2)^2/Hz, on the strictly increasing
    ``freq_hz`` (trapezoidal rule): r.m.s. = sqrt(integral S df), a_w with the exact
    analogue weighting, absorbed power = integral K(f) S df (frequency domain). The same
    keys mean the same figures as in :class:`SignalFigures` (for a stationary record whose
    PSD this is).
    """
    freq = np.asarray(freq_hz, dtype=float)
    name = None if weighting is None else canonical_name(weighting)
    mean_square = spectral_integral(freq, psd, np.ones_like(freq), 'psd')
    return {'rms_m_s2': float(np.sqrt(mean_square)),
            'weighted_rms_m_s2': float(weighted_rms_from_spectrum(freq, psd, name)),
            'absorbed_power_w': float(absorbed_power_from_spectrum(freq, psd)),
            'weighting': name}
