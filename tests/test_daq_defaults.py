"""One source for every DAQ default: the import options, the conditioning, the replay.

``afv-ride daq import`` takes each default from :class:`afv_data.daq.options.ImportOptions`
(which :class:`afv_data.daq.conditioning.Conditioning` follows too), and ``afv-ride daq
replay`` and the ``daq_replay`` node from :class:`afv_data.daq.replay_settings.
ReplaySettings`. Each default is followed to where users meet it and must be the very
object the source holds (``is``): a second copy of a default on the way fails here.
"""
import dataclasses

import pytest
from afv_data.daq.conditioning import Conditioning
from afv_data.daq.options import ImportOptions
from afv_data.daq.replay_settings import ReplaySettings

from afv_interfaces.specs import fields
from afv_ride.cli.daq import import_options, replay_settings
from afv_ride.cli.main import build_parser

#: ``daq import`` option dest -> the ImportOptions field it sets
IMPORT_OPTIONS = {'units': 'units', 'cutoff_hz': 'cutoff_hz', 'order': 'order',
                  'publish_rate_hz': 'publish_rate_hz', 'sensor': 'sensor',
                  'location': 'location', 'jitter_tolerance': 'jitter_tolerance',
                  'clip_run_length': 'clip_run_length', 'sample_rate_hz': 'sample_rate_hz',
                  'value_column': 'value_column', 'full_scale': 'full_scale',
                  'sensitivity_mv_per_g': 'sensitivity_mv_per_g',
                  'start_time_ns': 'recording_start_ns'}
#: ImportOptions fields the command does not set (the library's own knobs)
NOT_OPTIONS = {'topic', 'frame_id', 'block_lines', 'block_samples'}


def _import_args():
    return build_parser().parse_args(['daq', 'import', 'rec.txt', '--out', 'bag'])


def test_the_daq_defaults_are_the_papers():
    """The values themselves, against the paper (section 3.2: 100 Hz zero-phase low-pass)
    and the project's choice (order 4, 1 kHz like the simulation): an oracle independent of
    the dataclasses' text.
    """
    options = ImportOptions()
    assert (options.cutoff_hz, options.order, options.publish_rate_hz) == (100.0, 4, 1000.0)
    assert (options.units, options.remove_offset) == ('m/s2', True)
    settings = ReplaySettings()
    assert (settings.playback_rate, settings.start_offset_s, settings.wait_for_subscribers,
            settings.fast, settings.loop) == (1.0, 0.0, 0, False, False)


def test_import_cli_defaults_are_the_dataclass_objects():
    args = _import_args()
    for dest, name in IMPORT_OPTIONS.items():
        assert getattr(args, dest) is getattr(ImportOptions, name), dest
    built = import_options(args)
    covered = set(IMPORT_OPTIONS.values()) | {'time_column', 'remove_offset', 'progress'}
    assert covered | NOT_OPTIONS == {f.name for f in dataclasses.fields(ImportOptions)}
    for f in dataclasses.fields(ImportOptions):
        assert getattr(built, f.name) is f.default, f.name


def test_conditioning_defaults_are_the_import_options():
    for name in ('cutoff_hz', 'order', 'publish_rate_hz'):
        assert getattr(Conditioning(50000.0), name) is getattr(ImportOptions, name), name


def test_replay_cli_defaults_are_the_spec_objects():
    args = build_parser().parse_args(['daq', 'replay', 'bag'])
    settings = replay_settings(args)
    for f in fields(ReplaySettings):
        assert getattr(args, f.name) is f.default, f.name
        assert getattr(settings, f.name) is f.default, f.name


@pytest.mark.ros
def test_replay_node_defaults_are_the_spec_objects(tmp_path):
    """The parameters the node declares and the settings it runs with are the spec's objects
    (only the bag is given).
    """
    from afv_data.bags import BagWriter
    from afv_data.bags.messages import imu_bytes
    from rclpy.parameter import Parameter

    from afv_interfaces.ros_parameters import current
    from afv_interfaces.testing import ros_context
    from afv_ride.nodes.daq_replay_node import DaqReplayNode
    with BagWriter(tmp_path / 'daq') as writer:
        writer.add_topic('/daq/seat/imu', 'sensor_msgs/msg/Imu')
        writer.write('/daq/seat/imu', 10**9, imu_bytes(10**9, 0.1, 'crew_seat'))
    with ros_context() as ctx:
        node = DaqReplayNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(writer.path))])
        try:
            in_force = current(node, ReplaySettings)
            for f in fields(ReplaySettings):
                assert node.get_parameter(f.name).value is f.default, f.name
                assert getattr(in_force, f.name) is f.default, f.name
            assert node.rate is ReplaySettings.playback_rate
        finally:
            node.close()
            node.destroy_node()
