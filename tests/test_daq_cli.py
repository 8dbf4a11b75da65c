"""`afv-ride daq import|recover` end to end through the CLI entry point."""
from __future__ import annotations

import json

import numpy as np
import pytest
from afv_data.bags import bag_info, read_imu_series

from afv_ride.cli.main import main


def test_import_cli_json_and_bag(tmp_path, capsys):
    src = tmp_path / 'seat.txt'
    x = 0.5 * np.sin(2 * np.pi * 10 * np.arange(40_000) / 100_000.0)
    src.write_text('DAQ ASCII export\nsampling 100 kHz\n' + '\n'.join(repr(float(v)) for v in x))
    code = main(['daq', 'import', str(src), '--out', str(tmp_path / 'bag'),
                 '--sample-rate-hz', '100000', '--units', 'g', '--sensor', 'piezo',
                 '--start-time-ns', '0', '--no-progress', '--json'])
    assert code == 0
    report = json.loads(capsys.readouterr().out)
    assert report['header_lines'] == 2 and report['sample_count'] == 40_000
    assert report['published_count'] == 400
    info = bag_info(tmp_path / 'bag')
    assert info.topics['/daq/seat/imu'].message_count == 400
    assert info.custom_data['sensor'] == 'piezo' and info.custom_data['units'] == 'g'
    t, z = read_imu_series(tmp_path / 'bag', '/daq/seat/imu')
    np.testing.assert_allclose(np.diff(t), 1e-3, atol=1e-9)


def test_import_cli_error_names_file_and_line(tmp_path, capsys):
    src = tmp_path / 'bad.txt'
    src.write_text('1.0\n2.0\nnan\n')
    code = main(['daq', 'import', str(src), '--out', str(tmp_path / 'bag'),
                 '--sample-rate-hz', '1000', '--no-progress'])
    assert code == 2
    err = capsys.readouterr().err
    assert 'bad.txt, line 3' in err and 'non-finite' in err
    assert not (tmp_path / 'bag').exists()


def test_recover_cli_on_complete_bag(tmp_path, capsys):
    from afv_data.bags import BagWriter
    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/x', 'std_msgs/msg/String')
    assert main(['daq', 'recover', str(tmp_path / 'b'), '--json']) == 0
    assert json.loads(capsys.readouterr().out)['already_complete'] is True


def _option_help(help_text: str, option: str) -> str:
    """The help of ``option`` in the options list (help printed unwrapped, COLUMNS wide)."""
    return next(line.strip() for line in help_text.splitlines()
                if line.lstrip().startswith(option + ' '))


def test_import_help_says_how_the_acceleration_column_is_chosen(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv('COLUMNS', '1000')           # one line per option
    with pytest.raises(SystemExit) as exit_info:
        main(['daq', 'import', '--help'])
    assert exit_info.value.code == 0
    help_text = capsys.readouterr().out
    text = _option_help(help_text, '--value-column')
    assert '--time-column' in text and 'one-column' in text and 'default: the last' not in text
    assert 'detected as time' in text
    assert 'header names it' in _option_help(help_text, '--time-column')
    # ... and the behaviour it describes: a first column with a uniform step is time (said
    # on stderr); --time-column or --value-column (with --rate) pick the acceleration; two
    # columns of which the first is not time are refused
    src = tmp_path / 'two.csv'
    t = np.arange(2000) / 1000.0
    a = np.sin(2 * np.pi * 5 * t)
    src.write_text('\n'.join(f'{ti:.6f},{ai:.9f}' for ti, ai in zip(t, a, strict=True)))
    base = ['daq', 'import', str(src), '--start-time-ns', '0', '--no-progress', '--json']
    assert main(base + ['--out', str(tmp_path / 'detected')]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)['sample_rate_hz'] == pytest.approx(1000.0)
    assert 'column 1 is time [s]: strictly increasing with a uniform step' in captured.err
    assert main(base + ['--out', str(tmp_path / 'timed'), '--time-column']) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)['sample_rate_hz'] == pytest.approx(1000.0)
    assert 'column 1 is time' not in captured.err              # given, not detected
    assert main(base + ['--out', str(tmp_path / 'picked'), '--value-column', '1',
                        '--sample-rate-hz', '1000']) == 0
    assert json.loads(capsys.readouterr().out)['sample_count'] == 2000
    other = tmp_path / 'channels.csv'             # two channels: the first is no time column
    other.write_text('\n'.join(f'{ai:.9f},{-ai:.9f}' for ai in a))
    assert main(['daq', 'import', str(other), '--out', str(tmp_path / 'refused'),
                 '--no-progress']) == 2
    err = capsys.readouterr().err
    assert '2 columns: say which one is the acceleration' in err and 'not a time column' in err
    assert not (tmp_path / 'refused').exists()


def test_recover_cli_on_intact_bag_reports_its_messages(tmp_path, capsys):
    from afv_data.bags import BagWriter
    from afv_data.bags.messages import string_bytes
    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/x', 'std_msgs/msg/String')
        writer.add_topic('/y', 'std_msgs/msg/String')
        for i in range(7):
            writer.write('/x', 1_000 + i, string_bytes(f'x{i}'))
        for i in range(3):
            writer.write('/y', 2_000 + i, string_bytes(f'y{i}'))
    assert main(['daq', 'recover', str(tmp_path / 'b'), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['already_complete'] is True and report['bytes_lost'] == 0
    assert report['messages'] == 10 and report['counts'] == {'/x': 7, '/y': 3}
    assert main(['daq', 'recover', str(tmp_path / 'b')]) == 0
    assert capsys.readouterr().out.strip() == (f'{tmp_path / "b"}: complete (10 messages), '
                                               'nothing to do')


def test_import_cli_refuses_values_beyond_the_range_in_one_line(tmp_path, capsys):
    src = tmp_path / 'seat.txt'
    x = [repr(float(v)) for v in 0.5 * np.sin(2 * np.pi * 5 * np.arange(2000) / 1000.0)]
    x[41] = '1e160'
    src.write_text('\n'.join(x) + '\n')
    base = ['daq', 'import', str(src), '--sample-rate-hz', '1000', '--no-progress']
    assert main(base + ['--out', str(tmp_path / 'b1')]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f'afv-ride daq: error: {src}, line 42: '
                                                   "column 1: '1e160' is beyond")
    x[41] = '12.5'                   # g: beyond a declared 10 g sensor
    src.write_text('\n'.join(x) + '\n')
    assert main(base + ['--out', str(tmp_path / 'b2'), '--units', 'g', '--full-scale', '10']) == 2
    assert "line 42: column 1: '12.5' is beyond the declared sensor range 10 g" in \
        capsys.readouterr().err
    assert not (tmp_path / 'b1').exists() and not (tmp_path / 'b2').exists()
    # within the range: imported, and the report and the bag say it is complete
    assert main(base + ['--out', str(tmp_path / 'b3'), '--units', 'g', '--full-scale', '20',
                        '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['completeness'] == 'complete' and report['samples_expected'] == 2000
    custom = bag_info(tmp_path / 'b3').custom_data
    assert custom['completeness'] == 'complete' and custom['samples_written'] == '2000'
    assert custom['full_scale'] == '20.0'
