"""A sensor's low-frequency roll-off applied to a reference signal, so that a simulation is
seen through the same high-pass as a piezo recording (its phase lead would otherwise bias
the lag: about atan(f_c / f) / (2 pi f) s at frequency f for a first-order high-pass).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal

from afv_data.compare.errors import CompareError
from afv_data.compare.resampling import uniform_series
from afv_data.compare.sources import AccelerationSignal


def apply_highpass(sig: AccelerationSignal, cutoff_hz: float, order: int = 1) -> AccelerationSignal:
    """``sig`` through a causal Butterworth high-pass (scipy.signal.butter, from rest)."""
    if not (math.isfinite(cutoff_hz) and cutoff_hz > 0.0):
        raise CompareError('high-pass cutoff: expected a finite frequency > 0 Hz, '
                           f'got {cutoff_hz!r}')
    if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 8:
        raise CompareError(f'high-pass order: expected an integer 1..8, got {order!r}')
    start, rate, values = uniform_series(sig.time, sig.accel)
    if cutoff_hz >= 0.5 * rate:
        raise CompareError(f'{sig.source}: high-pass cutoff {cutoff_hz:g} Hz is not below the '
                           f'Nyquist frequency {0.5 * rate:g} Hz')
    sos = signal.butter(order, cutoff_hz, btype='highpass', output='sos', fs=rate)
    # uniform_series hands back the samples themselves when they are uniform already
    time = sig.time if values is sig.accel else start + np.arange(values.size) / rate
    return AccelerationSignal(time, signal.sosfilt(sos, values), source=sig.source,
                              topic=sig.topic, metadata=dict(sig.metadata), clock=sig.clock)
