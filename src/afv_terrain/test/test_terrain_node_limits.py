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


def _bounds(f):
    """(low, high, low is open, integer) of a numeric setting's spec."""
    s = f.spec
    low = s.above if s.above is not None else s.minimum
    return low, s.maximum, s.above is not None, f.kind is int


def _probes(f):
    low, high, _, integer = _bounds(f)
    step = 1 if integer else 1e-3 * max(1.0, abs(high))
    return [low - step, low, high, high + step]


@pytest.mark.ros
def test_descriptors_and_core_agree_on_every_limit():
    with ros_context() as ctx:
        # A long start delay: nothing streams, only the parameters are exercised.
        node = TerrainNode(context=ctx, parameter_overrides=[
            Parameter('start_delay_s', value=60.0)])
        try:
            for field, spec_field in LIMITS.items():
                low, high, low_open, integer = _bounds(spec_field)
                descriptor = node.describe_parameter(field)
                ranges = (descriptor.integer_range if integer
                          else descriptor.floating_point_range)
                assert len(ranges) == 1, field
                # rclpy ranges are inclusive: an open end is the next number above it
                low = math.nextafter(low, math.inf) if low_open and not integer else low
                assert (ranges[0].from_value, ranges[0].to_value) == (low, high)
                for value in _probes(spec_field):
                    value = int(value) if integer else float(value)
                    result, = node.set_parameters([Parameter(field, value=value)])
                    assert result.successful == _core_accepts(field, value), (field, value,
                                                                             result.reason)
                    node.set_parameters([Parameter(field, value=getattr(TerrainSettings(),
                                                                        field))])
        finally:
            node.destroy_node()
