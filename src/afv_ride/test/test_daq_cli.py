"""`afv-ride daq import|recover` end to end through the CLI entry point."""
from __future__ import annotations

import json

import numpy as np

from afv_ride.bags import bag_info, read_imu_series
from afv_ride.cli.main import main


def test_import_cli_json_and_bag(tmp_path, capsys):
    src = tmp_path / 'seat.txt'
    x = 0.5 * np.sin(2 * np.pi * 10 * np.arange(40_000) / 100_000.0)
    src.write_text('DAQ ASCII export\nsampling 100 kHz\n' + '\n'.join(repr(float(v)) for v in x))
    code = main(['daq', 'import', str(src), '--out', str(tmp_path / 'bag'), '--rate', '100000',
                 '--units', 'g', '--sensor', 'piezo', '--start-time-ns', '0', '--no-progress',
                 '--json'])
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
    code = main(['daq', 'import', str(src), '--out', str(tmp_path / 'bag'), '--rate', '1000',
                 '--no-progress'])
    assert code == 2
    err = capsys.readouterr().err
    assert 'bad.txt, line 3' in err and 'non-finite' in err
    assert not (tmp_path / 'bag').exists()


def test_recover_cli_on_complete_bag(tmp_path, capsys):
    from afv_ride.bags import BagWriter
    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/x', 'std_msgs/msg/String')
    assert main(['daq', 'recover', str(tmp_path / 'b'), '--json']) == 0
    assert json.loads(capsys.readouterr().out)['already_complete'] is True
