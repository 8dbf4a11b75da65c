"""Suite-wide pytest hooks.

Where ROS 2 is not importable (the Python 3.12 run of ``scripts/test-py312.sh``: the Jazzy
wheels exist for CPython 3.11 only), a test module that needs rclpy or ROS messages is
reported as skipped with the missing module named, instead of failing collection; the
numerical core is tested there all the same. Where rclpy imports, these hooks do nothing.
The one shared fixture, ``guarded_init``, imports ROS modules inside itself for that reason.
"""
from __future__ import annotations

import importlib.util
import os

import pytest

from afv_interfaces.errors import ROS_MODULES  # the modules only the ROS 2 wheels provide

ROS_AVAILABLE = importlib.util.find_spec('rclpy') is not None


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    report = outcome.get_result()
    if ROS_AVAILABLE or not report.failed:
        return
    text = str(report.longrepr)
    missing = next((m for m in ROS_MODULES if f"No module named '{m}" in text), None)
    if missing is not None:
        report.outcome = 'skipped'
        report.longrepr = (str(collector.path), 0, f'Skipped: needs ROS 2 ({missing}), '
                           'not installable for this Python')


def pytest_configure(config):
    # pytest-xdist: every worker gets a ROS domain of its own (the run's ROS_DOMAIN_ID plus
    # 1 + its index), so that graphs of two workers never meet; subprocesses inherit it.
    worker = getattr(config, 'workerinput', None)
    if worker is not None:
        base = int(os.environ.get('ROS_DOMAIN_ID', '42'))
        os.environ['ROS_DOMAIN_ID'] = str(base + 1 + int(worker['workerid'].lstrip('gw')))
    config.addinivalue_line('markers', 'ros: needs ROS 2 at run time (rclpy, the node '
                                       'executables or colcon); skipped where it is missing')


def pytest_collection_modifyitems(config, items):
    if ROS_AVAILABLE:
        return
    skip = pytest.mark.skip(reason='needs ROS 2 (rclpy), not installable for this Python')
    for item in items:
        if 'ros' in item.keywords:
            item.add_marker(skip)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A test that imports a ROS module inside its body is skipped, not failed, without ROS."""
    outcome = yield
    report = outcome.get_result()
    if ROS_AVAILABLE or call.excinfo is None or not report.failed:
        return
    exc = call.excinfo.value
    if isinstance(exc, ModuleNotFoundError) and (exc.name or '').split('.')[0] in ROS_MODULES:
        report.outcome = 'skipped'
        report.longrepr = (str(item.path), item.location[1] or 0,
                           f'Skipped: needs ROS 2 ({exc.name}), not installable for this Python')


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
