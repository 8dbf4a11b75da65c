"""Fixtures shared by the afv_ride tests.

ROS modules are imported inside them: this file is also loaded by the Python 3.12 run,
where rclpy does not exist.
"""
import pytest


@pytest.fixture
def guarded_init(monkeypatch):
    """rclpy.init that refuses to start DDS unless it stays on the loopback.

    The caller's environment asks for the whole subnet, without the loopback profile: the
    replay command must set DDS up itself before rclpy starts (checked here, so that a
    regression fails the test instead of leaving the loopback). ``seen``: one entry per
    rclpy.init, whether DDS was on the loopback then.
    """
    import rclpy

    from afv_interfaces.executables import PROFILE_VARIABLE, dds_is_loopback
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET')
    monkeypatch.delenv(PROFILE_VARIABLE, raising=False)
    assert not dds_is_loopback()
    seen = []
    real_init = rclpy.init

    def init(*args, **kwargs):
        seen.append(dds_is_loopback())
        if not seen[-1]:
            raise RuntimeError('rclpy.init with DDS beyond the loopback')
        return real_init(*args, **kwargs)
    monkeypatch.setattr(rclpy, 'init', init)
    return seen
