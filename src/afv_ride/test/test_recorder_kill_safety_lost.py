"""A recorder whose bag writer cannot keep a killed bag recoverable says so (log and status)."""
from __future__ import annotations

import pytest
import rclpy
from afv_data.bags import BagWriter
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from afv_interfaces import names
from afv_interfaces.qos import STATUS
from afv_interfaces.testing import executor_with, ros_context, spin_until
from afv_ride.nodes import recorder_node
from afv_ride.nodes.recorder_node import RecorderNode


class WriterWithoutChunks(BagWriter):
    """As with a rosbags version whose MCAP writer lacks ``bio``/``chunk``/``close_chunk``."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.small_chunks = False


def _record(tmp_path, ctx):
    recorder = RecorderNode(context=ctx, parameter_overrides=[
        Parameter('bag_path', value=str(tmp_path / 'bag'))])
    probe = rclpy.create_node('probe', context=ctx)
    statuses, logs = [], []
    probe.create_subscription(DiagnosticArray, names.DIAGNOSTICS, lambda m: statuses.extend(
        s for s in m.status if s.name == f'{recorder.get_name()}: bag'), STATUS)
    probe.create_subscription(
        Log, '/rosout',
        lambda m: logs.append(m) if m.name == recorder.get_logger().name else None,
        QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL))
    return recorder, probe, statuses, logs


@pytest.mark.parametrize('lost', [True, False], ids=['kill_safety_lost', 'kill_safe'])
def test_lost_kill_safety_is_logged_and_in_the_status(tmp_path, monkeypatch, lost):
    if lost:
        monkeypatch.setattr(recorder_node, 'BagWriter', WriterWithoutChunks)
    with ros_context() as ctx:
        recorder, probe, statuses, logs = _record(tmp_path, ctx)
        with executor_with(ctx, recorder, probe) as ex:
            # the recorder's status goes out each period: wait for two; its log lines reach
            # /rosout in order, so a marker logged now comes after any start-up warning
            assert spin_until(ex, lambda: len(statuses) >= 2, 20.0)
            recorder.get_logger().warning('test marker')
            assert spin_until(ex, lambda: any(m.msg == 'test marker' for m in logs), 10.0)
        recorder.close()
    warnings = [m for m in logs if 'kill safety' in m.msg]
    values = {kv.key: kv.value for kv in statuses[-1].values}
    if lost:
        assert len(warnings) == 1 and warnings[0].level == Log.WARN
        assert str(tmp_path / 'bag') in warnings[0].msg
        assert all(s.level == DiagnosticStatus.WARN for s in statuses)
        assert values['kill_safety'].startswith('kill safety lost')
    else:
        assert warnings == []
        assert all(s.level == DiagnosticStatus.OK for s in statuses)
        assert 'kill_safety' not in values
