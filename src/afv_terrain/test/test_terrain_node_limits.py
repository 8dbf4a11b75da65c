"""The terrain node's parameter ranges are the run settings' specs (afv_terrain.run.LIMITS is
their view): the node and TerrainSettings (what the CLI validates with) accept and refuse the
same values.
"""
import math

import pytest
from rclpy.parameter import Parameter

from afv_interfaces.testing import ros_context
from afv_terrain.nodes.terrain_node import TerrainNode
from afv_terrain.run import LIMITS, SettingError, TerrainSettings


def _core_accepts(field, value) -> bool:
    try:
        TerrainSettings(**{field: value})
    except SettingError:
        return False
    return True


def _probes(limits):
    step = 1 if limits.integer else 1e-3 * max(1.0, abs(limits.high))
    return [limits.low - step, limits.low, limits.high, limits.high + step]


@pytest.mark.ros
def test_descriptors_and_core_agree_on_every_limit():
    with ros_context() as ctx:
        # A long start delay: nothing streams, only the parameters are exercised.
        node = TerrainNode(context=ctx, parameter_overrides=[
            Parameter('start_delay_s', value=60.0)])
        try:
            for field, limits in LIMITS.items():
                descriptor = node.describe_parameter(field)
                ranges = (descriptor.integer_range if limits.integer
                          else descriptor.floating_point_range)
                assert len(ranges) == 1, field
                # rclpy ranges are inclusive: an open end is the next number above it
                low = (math.nextafter(limits.low, math.inf) if limits.low_open
                       and not limits.integer else limits.low)
                assert (ranges[0].from_value, ranges[0].to_value) == (low, limits.high)
                for value in _probes(limits):
                    value = int(value) if limits.integer else float(value)
                    result, = node.set_parameters([Parameter(field, value=value)])
                    assert result.successful == _core_accepts(field, value), (field, value,
                                                                             result.reason)
                    node.set_parameters([Parameter(field, value=getattr(TerrainSettings(),
                                                                        field))])
        finally:
            node.destroy_node()
