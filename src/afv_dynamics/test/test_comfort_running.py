"""RunningComfort: block-wise streaming equals one batch evaluation."""
import math

import numpy as np
import pytest

from afv_dynamics.comfort import RunningComfort, SignalError, comfort_figures

FS = 1000.0


def _random_chunks(x, rng):
    edges = np.cumsum(rng.integers(0, 700, size=x.size))  # includes empty chunks
    edges = np.concatenate(([0], edges[edges < x.size], [x.size]))
    return [x[a:b] for a, b in zip(edges[:-1], edges[1:], strict=True)]


@pytest.mark.parametrize('weighting', ['Wk', 'Wd', None])
def test_chunked_equals_batch(weighting):
    rng = np.random.default_rng(11)
    x = rng.standard_normal(30_000)
    x[12_345:12_400] += 8.0  # a shock, so the MTVV is not at the end
    batch = comfort_figures(x, FS, weighting=weighting, tau=0.8, mtvv_method='exponential')
    stream = RunningComfort(weighting, FS, tau=0.8)
    weighted = [stream.update(chunk) for chunk in _random_chunks(x, rng)]
    figures = stream.figures()
    for key, value in batch.to_dict().items():
        assert figures.to_dict()[key] == pytest.approx(value, rel=1e-12, abs=0.0), key
    assert stream.sample_count == x.size
    assert np.concatenate(weighted).size == x.size


def test_running_rms_tracks_a_steady_sine():
    stream = RunningComfort(None, FS, tau=1.0)
    t = np.arange(20_000) / FS
    stream.update(3.0 * np.sin(2 * np.pi * 10.0 * t))
    # After 20 tau the start-up has decayed (e^-20); the 20 Hz ripple of a^2 through the
    # one-pole average is below 1e-2 relative.
    assert stream.running_rms == pytest.approx(3.0 / math.sqrt(2), rel=1e-2)


def test_empty_and_bad_blocks_leave_the_state_unchanged():
    stream = RunningComfort('Wk', FS)
    figures = stream.figures()
    assert figures.duration == 0.0 and figures.weighted_rms == 0.0
    assert math.isnan(figures.crest_factor)
    stream.update(np.ones(100))
    before = stream.figures()
    stream.update(np.zeros(0))
    with pytest.raises(SignalError):
        stream.update(np.array([1.0, np.inf]))
    assert stream.figures() == before
    stream.reset()
    assert stream.sample_count == 0
