"""Block-wise streaming (RunningComfort, SignalFiguresAccumulator) equals one batch pass.

The batch oracle is computed here from the metrics functions (weighting from rest, then
rms/vdv/mtvv/peak of the whole weighted array, the absorbed-power filter from rest), not
from the accumulator itself.
"""
import math

import numpy as np
import pytest

from afv_dynamics.comfort import (
    FIGURE_KEYS,
    ComfortError,
    RunningComfort,
    SignalFiguresAccumulator,
    absorbed_power_vertical,
    apply_weighting,
    crest_factor,
    mtvv,
    peak,
    rms,
    signal_figures,
    vdv,
)

FS = 1000.0


def _random_chunks(x, rng):
    edges = np.cumsum(rng.integers(0, 700, size=x.size))  # includes empty chunks
    edges = np.concatenate(([0], edges[edges < x.size], [x.size]))
    return [x[a:b] for a, b in zip(edges[:-1], edges[1:], strict=True)]


def _record(rng):
    x = rng.standard_normal(30_000)
    x[12_345:12_400] += 8.0  # a shock, so the MTVV is not at the end
    return x


def _batch_oracle(x, weighting, tau):
    weighted = x if weighting is None else apply_weighting(weighting, x, FS)
    return {'peak_m_s2': peak(x), 'rms_m_s2': rms(x), 'weighted_rms_m_s2': rms(weighted),
            'weighted_peak_m_s2': peak(weighted), 'vdv_m_s1_75': vdv(weighted, FS),
            'mtvv_m_s2': mtvv(weighted, FS, tau, 'exponential'),
            'crest_factor': crest_factor(weighted),
            'absorbed_power_w': absorbed_power_vertical(x, FS), 'duration_s': x.size / FS,
            'weighting': weighting}


@pytest.mark.parametrize('seed', [11, 12, 13])
@pytest.mark.parametrize('weighting', ['Wk', 'Wd', None])
def test_random_blocks_equal_one_batch_pass(weighting, seed):
    rng = np.random.default_rng(seed)
    x = _record(rng)
    expected = _batch_oracle(x, weighting, 0.8)
    accumulator = SignalFiguresAccumulator(FS, weighting, tau_s=0.8)
    for chunk in _random_chunks(x, rng):
        accumulator.update(chunk)
    streamed = accumulator.figures().to_dict()
    one_call = signal_figures(x, FS, weighting, tau_s=0.8).to_dict()
    assert tuple(streamed) == FIGURE_KEYS
    for key, value in expected.items():
        if key == 'weighting':
            assert streamed[key] == one_call[key] == value
            continue
        assert streamed[key] == pytest.approx(value, rel=1e-12, abs=0.0), key
        assert one_call[key] == pytest.approx(value, rel=1e-12, abs=0.0), key
    assert accumulator.sample_count == x.size


def test_running_comfort_blocks_return_the_weighted_samples():
    rng = np.random.default_rng(5)
    x = _record(rng)
    stream = RunningComfort('Wk', FS)
    weighted = np.concatenate([stream.update(chunk) for chunk in _random_chunks(x, rng)])
    np.testing.assert_allclose(weighted, apply_weighting('Wk', x, FS), rtol=1e-12, atol=1e-15)
    assert stream.weighted_rms == pytest.approx(rms(weighted), rel=1e-12)


def test_running_rms_tracks_a_steady_sine():
    stream = SignalFiguresAccumulator(FS, None, tau_s=1.0)
    t = np.arange(20_000) / FS
    stream.update(3.0 * np.sin(2 * np.pi * 10.0 * t))
    # After 20 tau the start-up has decayed (e^-20); the 20 Hz ripple of a^2 through the
    # one-pole average is below 1e-2 relative.
    assert stream.running_rms_m_s2 == pytest.approx(3.0 / math.sqrt(2), rel=1e-2)


def test_empty_and_bad_blocks_leave_the_state_unchanged():
    stream = SignalFiguresAccumulator(FS)
    figures = stream.figures()
    assert figures.duration_s == 0.0 and figures.weighted_rms_m_s2 == 0.0
    assert figures.absorbed_power_w == 0.0 and math.isnan(figures.crest_factor)
    stream.update(np.ones(100))
    before = stream.figures()
    stream.update(np.zeros(0))
    with pytest.raises(ComfortError):
        stream.update(np.array([1.0, np.inf]))
    with pytest.raises(ComfortError):
        stream.update(np.ones((2, 2)))
    assert stream.figures() == before
    stream.reset()
    assert stream.sample_count == 0 and stream.figures().peak_m_s2 == 0.0


def test_the_accumulator_refuses_a_rate_the_weighting_cannot_take():
    with pytest.raises(ComfortError, match='Wk'):
        SignalFiguresAccumulator(200.0, 'Wk')


def test_one_call_upsamples_a_slow_record_for_the_weighted_figures():
    """200 Hz sine at 4 Hz: a_w = |Wk(4 Hz)| A / sqrt(2) (analogue gain), while peak and
    r.m.s. are of the 200 Hz samples as given.
    """
    from afv_dynamics.comfort import weighting_response
    rate, freq, amplitude = 200.0, 4.0, 1.5
    t = np.arange(round(60.0 * rate)) / rate
    x = amplitude * np.sin(2 * np.pi * freq * t)
    figures = signal_figures(x, rate)
    gain = abs(complex(weighting_response('Wk', np.array([freq]))[0]))
    assert figures.weighted_rms_m_s2 == pytest.approx(gain * amplitude / math.sqrt(2), rel=0.01)
    assert figures.peak_m_s2 == float(np.max(np.abs(x)))
    assert figures.rms_m_s2 == pytest.approx(rms(x), rel=1e-15)
    assert figures.duration_s == pytest.approx(60.0)
