"""The fast import path against its oracles (issue 11).

* pyarrow's parser (``ascii_file._fast_parse``) against the careful line-by-line reader, the
  second implementation: on random files (separators, blank lines, CRLF and lone CR, BOM,
  odd whitespace, bad lines at chunk boundaries) both give the same values, counts and
  line-exact errors, word for word.
* The block serializer of Imu messages against the rosbags serializer, message by message.
* ``BagWriter.write_block`` against ``BagWriter.write`` of each message: the same bytes.
* The flat-run (clipping) detector against a brute-force scan of the whole record.
* An import through the fast path against one through the careful reader: the same bag.
"""
from __future__ import annotations

import itertools
import os
import signal

import numpy as np
import pytest
from afv_data.bags import read_custom_data, read_imu_series
from afv_data.bags.messages import IMU_TYPE, imu_bytes, string_bytes
from afv_data.bags.writer import BagWriter
from afv_data.daq import (
    DaqFileError,
    ImportInterrupted,
    ImportOptions,
    ascii_file,
    import_recording,
)
from afv_data.daq.imu_records import ImuRecords

BAD_LINES = ['abc', '1.0,,2', 'nan', 'inf', '1e400', '0,5', '"1.0"', '\ufeff1.5', '1.5 2.5 3.5 4.5',
             '', '#comment', '1.5\x00', '--1', '1.0;2.0', '0x10', 'N/A', '1.5.2', '  ']


def _random_lines(rng, columns, n):
    """Data lines (text without line ends) in one random style."""
    t = 0.5 + np.arange(n) / 1000.0
    x = np.round(rng.normal(0.0, 1.0, (n, columns)), int(rng.integers(1, 9)))
    if columns > 1:
        x[:, 0] = t
    style = rng.integers(3)
    fmt = (repr if style == 0 else (lambda v: f'{v:.6e}') if style == 1 else (lambda v: f'{v:g}'))
    separator = str(rng.choice([',', ';', ' ', '\t', '  ', ', ', ' ,']))
    lines = [separator.join(fmt(float(v)) for v in row) for row in x]
    if rng.random() < 0.3:                        # odd whitespace on some lines
        for i in rng.integers(0, n, 5):
            lines[i] = str(rng.choice([' ', '\t', ''])) + lines[i] + str(rng.choice([' ', '\t']))
    return lines


def _random_file(rng, path, bad: str | None = None):
    """A random recording; ``bad`` replaces one data line. Returns the options to read it."""
    columns = int(rng.choice([1, 2, 3]))
    lines = _random_lines(rng, columns, int(rng.integers(30, 300)))
    if bad is not None:
        lines[int(rng.integers(2, len(lines)))] = bad
    for _ in range(int(rng.choice([0, 0, 1, 4]))):            # blank lines among the data
        lines.insert(int(rng.integers(2, len(lines))), str(rng.choice(['', '   ', '\t'])))
    header = [['# DAQ export'], ['time,accel'], ['# a', '# b', 'Info: channel 1'], []][
        int(rng.integers(4))]
    kinds = [['\n'], ['\r\n'], ['\n', '\r\n'], ['\n', '\r\n', '\r']][int(rng.integers(4))]
    ends = [str(rng.choice(kinds)) for _ in header + lines]     # the last: lone CRs too
    text = ''.join(a + b for a, b in zip(header + lines, ends, strict=True))
    if rng.random() < 0.2:
        text = text.rstrip('\r\n')                 # no line end after the last line
    data = text.encode('utf-8')
    if rng.random() < 0.2:
        data = b'\xef\xbb\xbf' + data
    path.write_bytes(data)
    if columns == 1:
        return {'sample_rate_hz': 1000.0}
    return {'time_column': True} if rng.random() < 0.7 else {'value_column': columns - 1,
                                                              'sample_rate_hz': 1000.0}


def _outcome(path, **kwargs):
    """What scan_file and read_file make of ``path``: results, or the error's type and text."""
    try:          # short clipping runs: many, so that line numbers are compared too
        scan, t, x = ascii_file.read_file(path, clip_run_length=2, **kwargs)
    except Exception as exc:          # noqa: BLE001 - compared between the two readers
        return ('error', type(exc).__name__, str(exc), getattr(exc, 'line', None))
    return ('ok', scan.sample_count, scan.blank_lines, scan.layout.header_lines,
            scan.first_time_s, scan.last_time_s, round(scan.mean, 12), scan.max_abs,
            scan.clipped_runs, [str(w) for w in scan.warnings], t.tolist(), x.tolist())


def _careful(monkeypatch):
    """The careful reader only (as where pyarrow is not installed)."""
    monkeypatch.setattr(ascii_file, '_arrow', lambda: None)


@pytest.mark.parametrize('seed', range(100))
def test_fast_reader_equals_the_careful_reader(tmp_path, monkeypatch, seed):
    rng = np.random.default_rng(seed)
    bad = None if seed % 3 == 0 else BAD_LINES[seed % len(BAD_LINES)]
    path = tmp_path / 'rec.txt'
    options = _random_file(rng, path, bad)
    block_bytes = int(rng.choice([23, 64, 257, 4096, 1 << 20]))
    block_lines = int(rng.choice([7, 50, 100_000]))
    fast = _outcome(path, block_bytes=block_bytes, block_lines=block_lines, **options)
    with monkeypatch.context() as patch:
        _careful(patch)
        careful = _outcome(path, block_lines=block_lines, **options)
    assert fast == careful


def test_the_common_file_goes_through_the_fast_parser_only(tmp_path, monkeypatch):
    """A clean file: every chunk is pyarrow's (the careful reader is never asked)."""
    path = tmp_path / 'rec.txt'
    t = np.arange(50_000) / 100_000.0
    path.write_text('# time_s acceleration\n' + ''.join(
        f'{a:.5f} {b:.6e}\n' for a, b in zip(t, np.sin(t * 50), strict=True)))
    taken, real = [], ascii_file._fast_parse
    monkeypatch.setattr(ascii_file, '_fast_parse',
                        lambda chunk, layout: taken.append(real(chunk, layout)) or taken[-1])
    monkeypatch.setattr(ascii_file, '_careful_chunk', None)         # would raise if called
    scan = ascii_file.scan_file(path, time_column=True, block_bytes=64 * 1024)
    assert scan.sample_count == 50_000 and len(taken) > 10
    assert all(columns is not None for columns in taken)


@pytest.mark.parametrize('bad_line, problem', [
    ('{t};1.0', '1 fields, expected 2 (as on line 1)'),
    ('\ufeff{t},1.0', "column 1: '\\ufeff{t}' is not a number"),   # pyarrow would drop it
    ('{t},1e400', 'column 2: non-finite value 1e400'),
    ('{t},,1.0', '3 fields, expected 2'),
    ('{t},0.5\r', None)])                         # a CRLF cut in two: no blank line
@pytest.mark.parametrize('where', [0, 1, 2, 3])
def test_a_bad_line_at_a_chunk_boundary_is_named_exactly(tmp_path, monkeypatch, where,
                                                         bad_line, problem):
    """Bad lines just before, on and after the cut between two chunks of the fast parser."""
    lines = [f'{i / 1000:.3f},{np.sin(i):.6f}' for i in range(2000)]
    chunk = 4096
    cut = sum(1 for _ in itertools.takewhile(lambda e: e <= chunk, itertools.accumulate(
        len(line) + 1 for line in lines)))          # lines wholly in the first chunk
    bad = cut - 2 + where                            # 0-based
    lines[bad] = bad_line.format(t=f'{bad / 1000:.3f}')
    path = tmp_path / 'rec.csv'
    path.write_text('\n'.join(lines) + '\n', newline='')
    with monkeypatch.context() as patch:
        _careful(patch)
        careful = _outcome(path, time_column=True)
    assert _outcome(path, time_column=True, block_bytes=chunk) == careful
    if problem is None:
        assert careful[0] == 'ok' and careful[2] == 0        # no blank line
    else:
        assert careful[0] == 'error' and careful[3] == bad + 1
        assert f'line {bad + 1}: ' + problem.format(t=f'{bad / 1000:.3f}') in careful[2]


def _runs_oracle(x, min_length):
    """Every maximal run of >= min_length identical samples at the record's max or min."""
    runs, start = [], 0
    for key, group in itertools.groupby(x.tolist()):
        length = len(list(group))
        if length >= min_length and (key == x.max() or key == x.min()):
            runs.append((start + 1, length, key))
        start += length
    if x.max() == x.min() == 0.0:
        return []
    return sorted(runs)


@pytest.mark.parametrize('seed', range(25))
def test_flat_runs_equal_a_brute_force_scan(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(50, 3000))
    x = np.round(rng.normal(0.0, 1.0, n), 1)
    x = np.clip(x, -rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0))     # flat tops and bottoms
    for _ in range(int(rng.integers(0, 4))):                            # long runs inside
        a = int(rng.integers(0, n))
        x[a:a + int(rng.integers(5, 300))] = float(rng.choice(x))
    flat = ascii_file._FlatRuns(min_length=int(rng.choice([2, 5, 10])))
    edges = np.unique(np.concatenate(([0, n], rng.integers(1, n, int(rng.integers(0, 12))))))
    for a, b in itertools.pairwise(edges.tolist()):
        flat.add(x[a:b], range(a + 1, b + 1))
    top, bottom = flat.finish()
    assert sorted(top + bottom) == _runs_oracle(x, flat.min_length)


def test_imu_records_equal_the_rosbags_serializer():
    rng = np.random.default_rng(2)
    stamps = np.concatenate(([0, 1, 999_999_999, 10**9], rng.integers(0, 2**31 * 10**9, 200)))
    z = np.concatenate(([0.0, -0.0, 1e-300, -2e6], rng.normal(0, 3, 200)))
    for frame in ('crew_seat', '', 'a_much_longer_frame_id_of_odd_length'):
        records = ImuRecords(frame)
        data = records.block(stamps, z)
        assert len(data) == len(stamps) * records.size
        for i, (stamp, value) in enumerate(zip(stamps.tolist(), z.tolist(), strict=True)):
            assert data[i * records.size:(i + 1) * records.size] == \
                imu_bytes(stamp, value, frame), (frame, i)


@pytest.mark.parametrize('chunk_size', [1, 1000, 64 * 1024, 4 << 20])
def test_write_block_writes_the_bytes_of_one_write_per_message(tmp_path, chunk_size):
    records = ImuRecords('crew_seat')
    stamps = 7 + np.arange(5000) * 1_000_000
    data = records.block(stamps, np.sin(np.arange(5000) * 0.01))
    size = records.size
    files = []
    for name, bulk in (('one', False), ('block', True)):
        bag = tmp_path / name / 'bag'
        with BagWriter(bag, custom_data={'k': 'v'}, chunk_size_bytes=chunk_size) as writer:
            writer.add_topic('/s', 'std_msgs/msg/String')
            writer.write('/s', 3, string_bytes('before'))
            writer.add_topic('/imu', IMU_TYPE)
            for a, b in ((0, 1), (1, 700), (700, 701), (701, 5000)):
                if bulk:
                    writer.write_block('/imu', stamps[a:b], data[a * size:b * size], size)
                else:
                    for i in range(a, b):
                        writer.write('/imu', int(stamps[i]), data[i * size:(i + 1) * size])
            writer.write('/s', 10**10, string_bytes('after'))
            assert writer.counts == {'/s': 2, '/imu': 5000}
        files.append(((bag / 'bag.mcap').read_bytes(), (bag / 'metadata.yaml').read_text()))
    assert files[0] == files[1]


def _import(source, bag, **options):
    return import_recording(source, bag, ImportOptions(progress=False, recording_start_ns=0,
                                                       **options))


def test_an_import_through_the_fast_path_equals_one_through_the_careful_reader(
        tmp_path, monkeypatch):
    rng = np.random.default_rng(4)
    t = np.arange(60_000) / 20_000.0
    x = 0.3 * np.sin(2 * np.pi * 9 * t) + 0.01 * rng.standard_normal(len(t)) + 0.02
    src = tmp_path / 'rec.txt'
    lines = [f'{a:.6f} {b!r}' for a, b in zip(t.tolist(), x.tolist(), strict=True)]
    lines[30_000] = '   ' + lines[30_000]                     # one line for the careful reader
    src.write_text('# time_s accel_g\n' + '\n'.join(lines) + '\n')
    fast = _import(src, tmp_path / 'fast', units='g')
    with monkeypatch.context() as patch:
        _careful(patch)
        careful = _import(src, tmp_path / 'careful', units='g')
    assert fast.published_count == careful.published_count == 3000
    assert fast.offset_removed == pytest.approx(careful.offset_removed, rel=1e-12)
    ft, fz = read_imu_series(tmp_path / 'fast', '/daq/seat/imu')
    ct, cz = read_imu_series(tmp_path / 'careful', '/daq/seat/imu')
    np.testing.assert_array_equal(ft, ct)
    np.testing.assert_allclose(fz, cz, rtol=0, atol=1e-12)
    assert fast.time_column_note and fast.time_column_note == careful.time_column_note


def test_the_temporary_file_is_gone_however_the_import_ends(tmp_path):
    src = tmp_path / 'rec.txt'
    src.write_text('\n'.join(f'{v!r}' for v in np.sin(np.arange(5000) * 0.01).tolist()))
    out = tmp_path / 'out'
    out.mkdir()
    _import(src, out / 'ok', sample_rate_hz=1000.0)
    with pytest.raises(ImportInterrupted):
        import_recording(src, out / 'stopped', ImportOptions(sample_rate_hz=1000.0,
                                                             progress=False),
                         should_stop=lambda n: signal.SIGINT if n >= 100 else None)
    bad = tmp_path / 'bad.txt'
    bad.write_text('1.0\n' * 100 + 'x\n')
    with pytest.raises(DaqFileError):
        _import(bad, out / 'bad', sample_rate_hz=1000.0)
    assert sorted(os.listdir(out)) == ['ok', 'stopped']              # the bags, nothing else
    assert read_custom_data(out / 'stopped')['completeness'] == 'interrupted'
