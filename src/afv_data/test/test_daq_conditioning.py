"""Conditioning against known sinusoids; streaming equals in memory; import -> bag (2 readers)."""
from __future__ import annotations

import json

import numpy as np
import pytest
from afv_data.bags import bag_info, read_imu_series
from afv_data.daq import (
    DAQ_IMU_TOPIC,
    Conditioning,
    DaqError,
    ImportOptions,
    condition,
    condition_blocks,
    import_recording,
)
from afv_data.daq.conditioning import lowpass, resample
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from scipy import signal

FS = 20_000.0


def _amplitude(x, f, fs):
    """Amplitude of the f component by projection on sin/cos (an independent oracle)."""
    t = np.arange(len(x)) / fs
    return 2 * np.hypot(np.mean(x * np.sin(2 * np.pi * f * t)),
                        np.mean(x * np.cos(2 * np.pi * f * t)))


def test_lowpass_gain_pass_and_stop_band():
    c = Conditioning(FS, cutoff_hz=100.0, order=4, publish_rate_hz=1000.0)
    t = np.arange(int(2 * FS)) / FS
    x = 1.0 * np.sin(2 * np.pi * 10 * t) + 1.0 * np.sin(2 * np.pi * 400 * t)
    y = lowpass(x, c)
    core = slice(int(0.5 * FS), int(1.5 * FS))           # 1 s, whole periods of both
    assert _amplitude(y[core], 10, FS) == pytest.approx(1.0, abs=1e-3)
    # zero-phase Butterworth: |H|^2 = 1 / (1 + (f/fc)^(2n)) at 400 Hz, order 4
    assert _amplitude(y[core], 400, FS) == pytest.approx(1 / (1 + 4.0 ** 8), rel=0.05)
    assert _amplitude(y[core], 400, FS) < 1e-4
    # no phase shift at 10 Hz: the residual against the pure 10 Hz sine is tiny
    assert np.max(np.abs(y[core] - np.sin(2 * np.pi * 10 * t[core]))) < 2e-3
    # -6 dB (|H|^2 = 1/2) at the cut-off
    y100 = lowpass(np.sin(2 * np.pi * 100 * t), c)
    assert _amplitude(y100[core], 100, FS) == pytest.approx(0.5, abs=5e-3)


def test_resample_keeps_pass_band_and_times():
    c = Conditioning(FS, publish_rate_hz=1000.0)
    assert c.ratio == (1, 20)
    t = np.arange(int(2 * FS)) / FS
    y = resample(np.sin(2 * np.pi * 10 * t), c)
    assert len(y) == 2000
    tt = np.arange(2000) / 1000.0
    core = slice(200, 1800)
    np.testing.assert_allclose(y[core], np.sin(2 * np.pi * 10 * tt[core]), atol=2e-3)


def _resample_poly_gain(f, fs, up, down):
    """|H(f)| of resample_poly's default anti-aliasing FIR, normalised to 1 at DC.

    scipy designs it as ``firwin(2 * 10 * max(up, down) + 1, 1 / max(up, down),
    window=('kaiser', 5.0))`` at the up-sampled rate (scaled by ``up``, which
    cancels the zero stuffing); this evaluates that design with freqz.
    """
    m = max(up, down)
    h = signal.firwin(2 * 10 * m + 1, 1.0 / m, window=('kaiser', 5.0))
    _, response = signal.freqz(h, worN=[f], fs=fs * up)
    return float(np.abs(response[0]))


def _butterworth_power_gain(f, fc, fs, order):
    """|H|^2 of the digital Butterworth (bilinear transform, pre-warped): the zero-phase gain."""
    return 1.0 / (1.0 + (np.tan(np.pi * f / fs) / np.tan(np.pi * fc / fs)) ** (2 * order))


def _alias(f, fs_out):
    """Where a tone at f lands after sampling at fs_out."""
    f = f % fs_out
    return min(f, fs_out - f)


@pytest.mark.parametrize('fs, tone', [(10_000.0, 700.0), (10_000.0, 1300.0), (10_000.0, 3100.0),
                                      (100_000.0, 700.0), (100_000.0, 1300.0),
                                      (100_000.0, 40_300.0)])
def test_resampler_stop_band_above_the_new_nyquist(fs, tone):
    """A tone above 500 Hz (Nyquist of 1 kHz) is attenuated as resample_poly's FIR promises."""
    c = Conditioning(fs, publish_rate_hz=1000.0)
    up, down = c.ratio
    assert (up, down) == (1, int(fs / 1000))
    x = np.sin(2 * np.pi * tone * np.arange(int(2 * fs)) / fs)
    y = resample(x, c)                      # the resampler alone: no 100 Hz low-pass
    assert len(y) == 2000
    core = slice(100, 1900)                 # away from the zero-padded ends; whole periods
    measured = _amplitude(y[core], _alias(tone, 1000.0), 1000.0)
    expected = _resample_poly_gain(tone, fs, up, down)
    assert measured == pytest.approx(expected, rel=1e-3)
    # the Kaiser (beta 5) design promises > 55 dB from 0.6 x the new rate up; the brief's
    # bound is 40 dB
    assert expected < 10 ** (-55 / 20)
    assert 20 * np.log10(measured) < -55
    assert np.max(np.abs(y[core])) < 10 ** (-50 / 20)          # nothing else leaks in


def test_resampler_stop_band_bound_over_the_whole_band():
    """The design's stop band: >= 55 dB everywhere above 600 Hz (to the input Nyquist)."""
    for fs in (10_000.0, 20_000.0, 100_000.0):
        up, down = Conditioning(fs, publish_rate_hz=1000.0).ratio
        m = max(up, down)
        h = signal.firwin(2 * 10 * m + 1, 1.0 / m, window=('kaiser', 5.0))
        _, response = signal.freqz(h, worN=np.linspace(600.0, fs * up / 2, 20_001), fs=fs * up)
        assert 20 * np.log10(np.max(np.abs(response))) < -55


@pytest.mark.parametrize('fs', [10_000.0, 100_000.0])
def test_resampler_pass_band_keeps_amplitude_and_phase(fs):
    c = Conditioning(fs, publish_rate_hz=1000.0)
    up, down = c.ratio
    t = np.arange(int(2 * fs)) / fs
    for tone in (50.0, 200.0, 350.0):
        y = resample(np.sin(2 * np.pi * tone * t), c)
        tt = np.arange(len(y)) / 1000.0
        core = slice(100, 1900)
        measured = _amplitude(y[core], tone, 1000.0)
        assert measured == pytest.approx(_resample_poly_gain(tone, fs, up, down), rel=1e-4)
        assert measured == pytest.approx(1.0, abs=3e-3)      # pass-band ripple of the design
        # linear phase, centred: no delay, the samples are the sine at the new times
        np.testing.assert_allclose(y[core], np.sin(2 * np.pi * tone * tt[core]), atol=4e-3)


def test_chain_with_a_high_cutoff_still_anti_aliases():
    """100 kHz -> 1 kHz with the low-pass set to 5 kHz: the resampler alone removes 700 Hz."""
    fs, cutoff, order = 100_000.0, 5000.0, 4
    c = Conditioning(fs, cutoff_hz=cutoff, order=order, publish_rate_hz=1000.0)
    t = np.arange(int(2 * fs)) / fs
    x = np.sin(2 * np.pi * 200 * t) + np.sin(2 * np.pi * 700 * t)
    y = condition(x, c)
    core = slice(100, 1900)
    gain_700 = _butterworth_power_gain(700.0, cutoff, fs, order) * _resample_poly_gain(
        700.0, fs, 1, 100)
    gain_200 = _butterworth_power_gain(200.0, cutoff, fs, order) * _resample_poly_gain(
        200.0, fs, 1, 100)
    assert _amplitude(y[core], 300.0, 1000.0) == pytest.approx(gain_700, rel=1e-2)
    assert _amplitude(y[core], 300.0, 1000.0) < 1e-2        # > 40 dB
    assert _amplitude(y[core], 200.0, 1000.0) == pytest.approx(gain_200, rel=1e-4)


def test_offset_removed_and_options_checked():
    c = Conditioning(FS, offset=0.7)
    t = np.arange(int(FS)) / FS
    y = condition(0.7 + np.sin(2 * np.pi * 5 * t), c)
    assert abs(np.mean(y[100:900])) < 0.02
    with pytest.raises(DaqError, match='cutoff_hz 200.*Nyquist'):
        Conditioning(300.0, cutoff_hz=200.0)
    with pytest.raises(DaqError, match='order'):
        Conditioning(FS, order=0)
    with pytest.raises(DaqError, match='publish_rate_hz'):
        Conditioning(FS, publish_rate_hz=-1.0)


@pytest.mark.parametrize('workers', [1, 2])
@pytest.mark.parametrize('step', [4000, 6000, 10_000])
def test_streaming_equals_in_memory(step, workers):
    rng = np.random.default_rng(3)
    x = rng.standard_normal(53_117) + 0.2
    c = Conditioning(FS, cutoff_hz=100.0, order=4, publish_rate_hz=1000.0, offset=0.2)
    reference = condition(x, c)
    blocks = np.array_split(x, 17)                 # odd block sizes, unrelated to step
    streamed = np.concatenate(list(condition_blocks(iter(blocks), c, step=step,
                                                    workers=workers)))
    assert len(streamed) == len(reference)
    np.testing.assert_allclose(streamed, reference, rtol=0, atol=1e-9 * np.max(np.abs(reference)))


def _write_recording(path, x, fs, t0=0.0, header=('DAQ seat accelerometer', 'time,accel_g')):
    t = t0 + np.arange(len(x)) / fs
    with path.open('w') as f:
        for line in header:
            f.write(line + '\n')
        for a, b in zip(t, x, strict=True):
            f.write(f'{a:.7f},{float(b)!r}\n')
    return path


def test_import_streaming_multi_block_equals_in_memory_and_both_readers(tmp_path):
    fs = 10_000.0
    t = np.arange(30_000) / fs
    x_g = 0.2 * np.sin(2 * np.pi * 10 * t) + 0.05 * np.sin(2 * np.pi * 400 * t) + 0.01
    src = _write_recording(tmp_path / 'run.csv', x_g, fs, t0=0.5)
    start_ns = 1_700_000_000_000_000_000
    options = ImportOptions(time_column=True, units='g', publish_rate_hz=1000.0,
                            recording_start_ns=start_ns, sensor='PCB 352C33', progress=False,
                            block_lines=4_001, block_samples=5_000)
    report = import_recording(src, tmp_path / 'bag', options)
    assert report.header_lines == 2 and report.sample_count == 30_000
    assert report.published_count == 3_000 and report.warnings == []
    # oracle: the in-memory chain on the values as written to the file
    x_si = np.array([float(repr(float(v))) for v in x_g]) * 9.80665
    expected = condition(x_si, Conditioning(fs, 100.0, 4, 1000.0, offset=float(np.mean(x_si))))
    t_s, z = read_imu_series(tmp_path / 'bag', DAQ_IMU_TOPIC)
    np.testing.assert_allclose(z, expected, rtol=0, atol=1e-9)
    stamps_ns = start_ns + 500_000_000 + np.arange(3000) * 1_000_000
    np.testing.assert_allclose(t_s, stamps_ns * 1e-9, rtol=0, atol=1e-6)
    # 10 Hz kept (0.2 g), 400 Hz removed, offset removed
    assert _amplitude(z[500:2500], 10, 1000.0) == pytest.approx(0.2 * 9.80665, rel=2e-3)
    assert _amplitude(z[500:2500], 400, 1000.0) < 1e-3
    info = bag_info(tmp_path / 'bag')
    assert info.topics[DAQ_IMU_TOPIC].message_count == 3000
    assert info.topics[DAQ_IMU_TOPIC].msgtype == 'sensor_msgs/msg/Imu'
    custom = info.custom_data
    assert custom['sensor'] == 'PCB 352C33' and custom['units'] == 'g'
    assert float(custom['original_rate_hz']) == pytest.approx(fs)
    assert float(custom['offset_removed_m_s2']) == pytest.approx(0.01 * 9.80665, rel=1e-6)
    assert custom['source_file'].endswith('run.csv') and 'sosfiltfilt' in custom['filter']
    assert json.loads(custom['warnings']) == []
    # second reader: the mcap library
    with (tmp_path / 'bag' / 'bag.mcap').open('rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        decoded = list(reader.iter_decoded_messages(topics=[DAQ_IMU_TOPIC]))
        summary = reader.get_summary()
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    assert len(decoded) == 3000
    assert {ch.message_encoding for ch in summary.channels.values()} == {'cdr'}
    assert [s.name for s in summary.schemas.values()] == ['sensor_msgs/msg/Imu']
    msgs = [m for _, _, _, m in decoded]
    assert [mm.header.stamp.sec * 10**9 + mm.header.stamp.nanosec for mm in msgs] == \
        stamps_ns.tolist()
    assert [m.log_time for _, _, m, _ in decoded] == stamps_ns.tolist()
    np.testing.assert_allclose([mm.linear_acceleration.z for mm in msgs], expected, atol=1e-9)
    assert all(mm.header.frame_id == 'crew_seat' for mm in msgs)
    assert all(mm.orientation_covariance[0] == -1.0 and mm.angular_velocity_covariance[0] == -1.0
               for mm in msgs)
    assert 'PCB 352C33' in meta['rosbag2']['serialized_metadata']


def test_volts_with_sensitivity(tmp_path):
    fs = 10_000.0
    t = np.arange(20_000) / fs
    volts = 0.1 * np.sin(2 * np.pi * 10 * t)        # 100 mV peak, 50 mV/g sensor: 2 g peak
    src = tmp_path / 'volts.txt'
    src.write_text('\n'.join(repr(float(v)) for v in volts) + '\n')
    import_recording(src, tmp_path / 'bag', ImportOptions(
        sample_rate_hz=fs, units='V', sensitivity_mv_per_g=50.0, recording_start_ns=0,
        progress=False))
    _, z = read_imu_series(tmp_path / 'bag', DAQ_IMU_TOPIC)
    assert _amplitude(z[200:1800], 10, 1000.0) == pytest.approx(2 * 9.80665, rel=2e-3)


def test_topic_constants_match_the_graph_contract():
    from afv_data.daq.importer import SEAT_FRAME

    from afv_interfaces import names
    assert DAQ_IMU_TOPIC == names.absolute(names.DAQ_IMU) and SEAT_FRAME == names.FRAME_SEAT
