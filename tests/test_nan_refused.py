"""NaN is refused like infinity: in every numeric setting of every spec, every numeric option
of every ``afv-ride`` command, and the nodes' parameters.

NaN once meant "the preset's value" for the seat overrides, so ``--seat-x-m nan`` silently
ran the default run. An optional setting's "not given" is None now (an option left out, a
ROS parameter declared without a value); NaN is out of every range.
"""
from __future__ import annotations

import argparse
import importlib
import math

import pytest

from afv_interfaces.specs import Settings, SpecError, fields
from afv_ride.cli.main import build_parser, main

#: Every module that defines settings (a spec module missing here is caught below).
SPEC_MODULES = ('afv_interfaces.start_parameters', 'afv_terrain.run', 'afv_terrain.pacing',
                'afv_terrain.node_settings', 'afv_dynamics.settings',
                'afv_seat_opt.settings', 'afv_seat_opt.nodes.seat_optimiser_node',
                'afv_data.daq.replay_settings', 'afv_mobility.campaigns.spec',
                'afv_mobility.ride_limits.seat_settings', 'afv_ride.nodes.recorder_node',
                'afv_ride.nodes.live_view_node')


def _settings_classes() -> list[type[Settings]]:
    for module in SPEC_MODULES:
        importlib.import_module(module)
    found, todo = [], list(Settings.__subclasses__())
    while todo:
        cls = todo.pop()
        todo.extend(cls.__subclasses__())
        if cls.__module__.startswith('afv_') and cls not in found:
            found.append(cls)
    return sorted(found, key=lambda c: (c.__module__, c.__name__))


CLASSES = _settings_classes()
NUMERIC = [(cls, f) for cls in CLASSES for f in fields(cls) if f.kind in (float, int)]


def test_the_walk_finds_every_spec():
    names = {f'{c.__module__}.{c.__name__}' for c in CLASSES}
    assert {'afv_terrain.run.TerrainSettings', 'afv_dynamics.settings.ModelSettings',
            'afv_dynamics.settings.DynamicsNodeSettings',
            'afv_data.daq.replay_settings.ReplaySettings',
            'afv_seat_opt.settings.ComfortRequest', 'afv_mobility.campaigns.spec.Axes'} <= names
    assert {c.__module__ for c in CLASSES} == set(SPEC_MODULES)   # each module has specs
    assert any(f.optional for _, f in NUMERIC)       # the seat overrides among them


def _with_nan(f, default):
    if not f.sequence:
        return math.nan
    items = list(default) or [1] * (f.spec.length or f.spec.min_length or 1)
    items[0] = math.nan
    return tuple(items)


@pytest.mark.parametrize('cls, f', NUMERIC, ids=[f'{c.__name__}.{f.name}' for c, f in NUMERIC])
@pytest.mark.parametrize('value', ['nan', 'inf'])
def test_every_numeric_setting_refuses_nan_and_infinity(cls, f, value):
    bad = _with_nan(f, f.default)
    if value == 'inf':
        bad = math.inf if not f.sequence else tuple(math.inf if isinstance(v, float) and
                                                    math.isnan(v) else v for v in bad)
    with pytest.raises(SpecError) as refused:
        cls(**{f.name: bad})
    assert f.name in str(refused.value) and value in str(refused.value), refused.value


def _commands(parser, prefix=()):
    for action in parser._actions:             # argparse keeps its subparsers here only
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield (*prefix, name), sub
                yield from _commands(sub, (*prefix, name))


FLOAT_OPTIONS = sorted({(argv, action.option_strings[-1],
                         action.nargs if isinstance(action.nargs, int) else 1)
                        for argv, sub in _commands(build_parser()) for action in sub._actions
                        if action.type is float and action.option_strings})


# The options made from a spec (afv_interfaces.specs.add_options) are refused by the spec's
# own check, which names the range: the walk of the specs above covers them, and so do these.
def test_the_walk_finds_the_float_options():
    assert (('compare',), '--max-lag-s', 1) in FLOAT_OPTIONS
    assert (('freqresp',), '--fmin-hz', 1) in FLOAT_OPTIONS


@pytest.mark.parametrize('argv, option, count', FLOAT_OPTIONS,
                         ids=[f'{" ".join(a)} {o}' for a, o, _ in FLOAT_OPTIONS])
def test_every_float_option_refuses_nan(capsys, argv, option, count):
    with pytest.raises(SystemExit) as stop:
        main([*argv, option, *['nan'] * count])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and option in err, err
    assert "got 'nan'" in err or 'got nan' in err, err       # argparse's, or the spec's


@pytest.mark.parametrize('argv', [
    ['ride', '--seat-stiffness-n-per-m', 'nan'], ['ride', '--seat-x-m', 'nan'],
    ['simulate', '--speed-kmh', 'nan'], ['seat-opt', 'comfort', '--travel-limit-m', 'nan'],
    ['simulate', '--seat-damping-n-s-per-m', 'NaN'], ['ride-limit', '--seat-x-m', 'nan'],
])
def test_the_spec_options_refuse_nan(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    named = argv[-2] in err or argv[-2].lstrip('-').replace('-', '_') in err   # option/field
    assert len(err.splitlines()) == 1 and named and 'got nan' in err, err


@pytest.mark.ros
@pytest.mark.parametrize('parameter', ['seat_x_m', 'seat_stiffness_n_per_m', 'gap_factor'])
def test_the_dynamics_node_refuses_a_nan_parameter(parameter):
    import os
    import subprocess
    import sys
    from pathlib import Path
    exe = Path(sys.executable).parent / 'dynamics_node'
    done = subprocess.run([str(exe), '--ros-args', '-p', f'{parameter}:=.nan'],
                          capture_output=True, text=True, timeout=60,
                          env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST'))
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('dynamics_node: error: '), done.stderr
    assert parameter in lines[0] and 'nan' in lines[0], done.stderr


@pytest.mark.ros
def test_a_running_dynamics_node_refuses_nan_and_unsetting_a_seat_override():
    """``ros2 param set /dynamics seat_x_m nan`` is refused; a number (an integer too: the
    parameter is dynamically typed, as it is declared unset) is taken; unsetting is refused
    (rclpy would delete the parameter).
    """
    from rclpy.parameter import Parameter

    from afv_dynamics.nodes.dynamics_node import DynamicsNode
    from afv_interfaces.testing import ros_context
    with ros_context() as ctx:
        node = DynamicsNode(context=ctx)
        try:
            assert node.get_parameter('seat_stiffness_n_per_m').value is None     # preset's
            name = 'seat_stiffness_n_per_m'
            for value in (math.nan, math.inf, 'abc'):
                [result] = node.set_parameters([Parameter(name, value=value)])
                assert not result.successful and name in result.reason, (value, result)
            [unset] = node.set_parameters([Parameter(name, Parameter.Type.NOT_SET)])
            assert not unset.successful and 'cannot be unset' in unset.reason
            assert node.has_parameter(name)
            [taken] = node.set_parameters([Parameter(name, value=30000)])
            assert taken.successful
            assert node._model_settings({}).seat_stiffness_n_per_m == 30000.0
        finally:
            node.destroy_node()
