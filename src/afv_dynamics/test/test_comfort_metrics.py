"""Metrics against closed forms of hand-computable signals."""
import math

import numpy as np
import pytest

from afv_dynamics.comfort import (
    FIGURE_KEYS,
    ComfortError,
    SignalFigures,
    comfort_reaction,
    comfort_reactions,
    crest_factor,
    mtvv,
    rms,
    running_rms,
    signal_figures,
    vdv,
)

FS = 1000.0


def sine(amplitude=2.0, freq=5.0, duration=20.0):
    t = np.arange(round(duration * FS)) / FS
    return amplitude * np.sin(2 * np.pi * freq * t)


def test_sine_rms_crest_factor_and_vdv():
    amplitude, duration = 2.0, 20.0  # whole periods, so the sums are exact
    x = sine(amplitude, duration=duration)
    assert rms(x) == pytest.approx(amplitude / math.sqrt(2), rel=1e-12)
    assert crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-9)
    assert vdv(x, FS) == pytest.approx(amplitude * (3 / 8) ** 0.25 * duration ** 0.25, rel=1e-12)


def test_unweighted_figures_of_a_sine():
    amplitude, duration = 2.0, 20.0
    figures = signal_figures(sine(amplitude, duration=duration), FS, weighting=None)
    assert figures.duration_s == pytest.approx(duration)
    assert figures.rms_m_s2 == pytest.approx(amplitude / math.sqrt(2), rel=1e-12)
    assert figures.weighted_rms_m_s2 == pytest.approx(figures.rms_m_s2, rel=1e-12)
    assert figures.weighted_peak_m_s2 == pytest.approx(amplitude, rel=1e-9)
    assert figures.peak_m_s2 == figures.weighted_peak_m_s2 and figures.weighting is None
    # The sine ratios: (3/8)^(1/4) sqrt(2) = 1.107 for VDV, about 1 for MTVV.
    assert figures.vdv_ratio == pytest.approx((3 / 8) ** 0.25 * math.sqrt(2), rel=1e-9)
    assert figures.mtvv_ratio == pytest.approx(1.0, abs=0.02)
    assert not figures.additional_methods_needed


def test_gaussian_noise_vdv_ratio_is_fourth_root_of_three():
    x = np.random.default_rng(7).standard_normal(200_000)
    figures = signal_figures(x, FS, weighting=None)
    # Kurtosis 3 of a Gaussian: VDV^4 / (a_w^4 T) = 3. 2e5 samples: std of the ratio ~0.3 %.
    assert figures.vdv_ratio == pytest.approx(3 ** 0.25, rel=0.015)


def test_exponential_running_rms_of_a_step_is_one_minus_exponential():
    tau, level = 0.5, 3.0
    x = np.full(2000, level)
    t_end = np.arange(1, x.size + 1) / FS  # sample n holds the interval ending at (n + 1) dt
    expected = level * np.sqrt(1 - np.exp(-t_end / tau))
    np.testing.assert_allclose(running_rms(x, FS, tau, 'exponential'), expected, rtol=1e-12)


def test_linear_running_rms_window():
    tau = 0.2
    x = np.zeros(3000)
    x[1000:1050] = 4.0  # 50 ms pulse
    expected_peak = 4.0 * math.sqrt(0.05 / tau)
    assert mtvv(x, FS, tau, 'linear') == pytest.approx(expected_peak, rel=1e-12)
    run = running_rms(x, FS, tau, 'linear')
    assert run[999] == 0.0 and run[1049 + 200] == 0.0  # window has passed
    assert run[1049 + 199] == pytest.approx(4.0 * math.sqrt(0.001 / tau), rel=1e-9)
    # A sine over a whole number of periods: A / sqrt(2) once the window is full.
    steady = running_rms(sine(1.0, freq=10.0, duration=3.0), FS, 1.0, 'linear')[1000:]
    np.testing.assert_allclose(steady, 1 / math.sqrt(2), rtol=1e-9)


def test_shock_raises_the_additional_methods_flag():
    x = 0.1 * np.random.default_rng(1).standard_normal(60_000)
    x[30_000:30_050] += 10.0
    figures = signal_figures(x, FS, weighting='Wk')
    assert figures.mtvv_ratio > 1.5 and figures.vdv_ratio > 1.75
    assert figures.additional_methods_needed


def test_to_dict_round_trip():
    figures = signal_figures(sine(), FS, weighting='wk')
    values = figures.to_dict()
    assert tuple(values) == FIGURE_KEYS
    assert SignalFigures(**values) == figures
    assert values['weighting'] == 'Wk'
    assert not figures.additional_methods_needed


def test_comfort_reaction_cut_points():
    assert comfort_reaction(0.0) == 'not uncomfortable'
    assert comfort_reaction(0.3149) == 'not uncomfortable'
    assert comfort_reaction(0.315) == 'a little uncomfortable'
    assert comfort_reaction(0.7) == 'fairly uncomfortable'
    assert comfort_reaction(1.0) == 'uncomfortable'
    assert comfort_reaction(2.0) == 'very uncomfortable'
    assert comfort_reaction(2.5) == 'extremely uncomfortable'
    # The standard's own bands overlap.
    assert comfort_reactions(0.9) == ('fairly uncomfortable', 'uncomfortable')
    with pytest.raises(ComfortError):
        comfort_reaction(-0.1)


def test_bad_signals_raise_value_errors():
    with pytest.raises(ComfortError, match='non-finite'):
        rms([1.0, np.nan])
    with pytest.raises(ComfortError, match='1-D'):
        rms([])
    with pytest.raises(ValueError, match='fs'):
        vdv([1.0, 2.0], 0.0)
    with pytest.raises(ComfortError, match='exponential'):
        running_rms([1.0], FS, method='box')
