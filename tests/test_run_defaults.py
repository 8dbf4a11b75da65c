"""One source for every run default: the settings specs, the CLI, the nodes and RunSpec.

The run defaults (preset 'plausible', 40 km/h, the paper track, 6 s, 1 kHz, ...) are written
once, in :class:`afv_terrain.run.TerrainSettings` and :class:`afv_dynamics.settings.
ModelSettings`. Here every default is followed to where users meet it: the ``afv-ride
simulate``/``ride`` option, the run the CLI builds, ``RunSpec()``, the parameter the terrain
or dynamics node declares and the settings it runs with, and the overrides the composed
graph hands the nodes. Each is the very object the spec holds (``is``), so a second copy
of a default anywhere on the way fails here.
"""

import pytest

from afv_dynamics.settings import DynamicsNodeSettings, ModelSettings
from afv_interfaces.specs import fields
from afv_ride.cli.main import build_parser
from afv_ride.cli.run_options import DERIVED_TERRAIN, spec_from_args
from afv_ride.run.spec import RunSpec
from afv_terrain.run import TerrainSettings

RUN_FIELDS = [(cls, f) for cls in (TerrainSettings, ModelSettings) for f in fields(cls)
              if f.name not in DERIVED_TERRAIN]


def _same(value, default) -> bool:
    """``value`` is ``default`` itself (None: a ROS parameter declared without a value)."""
    return value is default


def test_the_run_defaults_are_the_papers_case():
    """The values themselves, against the paper (section 2.2) and the project's choice of
    model: an oracle independent of the specs' text.
    """
    spec = RunSpec()
    assert (spec.preset, spec.profile, spec.speed_kmh, spec.duration_s,
            spec.sample_rate_hz) == ('plausible', 'paper-track', 40.0, 6.0, 1000.0)
    assert (spec.terrain.amplitude_m, spec.terrain.wavelength_m) == (0.15, 4.0)


@pytest.mark.parametrize('command', ['simulate', 'ride'])
def test_cli_and_core_defaults_are_the_spec_objects(command):
    args = build_parser().parse_args([command])
    spec = spec_from_args(args)
    part = {TerrainSettings: spec.terrain, ModelSettings: spec.model}
    for cls, f in RUN_FIELDS:
        assert getattr(args, f.name) is f.default, (command, f.name)
        assert getattr(part[cls], f.name) is f.default, (command, f.name)
        assert getattr(getattr(RunSpec(), 'terrain' if cls is TerrainSettings else 'model'),
                       f.name) is f.default, f.name
    assert spec.given == frozenset()        # nothing typed: no profile-option check fires


@pytest.mark.ros
def test_node_defaults_are_the_spec_objects():
    """The parameter each node declares, read back through the node, and the settings the
    node runs with are the spec's objects; so are the overrides the composed graph passes.
    """
    from rclpy.parameter import Parameter

    from afv_dynamics.nodes.dynamics_node import DynamicsNode
    from afv_interfaces.ros_parameters import current
    from afv_interfaces.testing import ros_context
    from afv_ride.graph import _dynamics_overrides, _terrain_overrides
    from afv_terrain.nodes.terrain_node import TerrainNode
    with ros_context() as ctx:
        # A long start delay: the terrain streams nothing, only its parameters are read.
        terrain = TerrainNode(context=ctx, parameter_overrides=[
            Parameter('start_delay_s', value=60.0)])
        dynamics = DynamicsNode(context=ctx)
        try:
            nodes = {TerrainSettings: terrain, ModelSettings: dynamics,
                     DynamicsNodeSettings: dynamics}
            for cls, node in nodes.items():
                in_force = current(node, cls)
                for f in fields(cls):
                    declared = node.get_parameter(f.name).value
                    assert _same(declared, f.default), (cls.__name__, f.name, declared)
                    assert getattr(in_force, f.name) is f.default, (cls.__name__, f.name)
        finally:
            terrain.destroy_node()
            dynamics.destroy_node()
    overrides = {p.name: p.value for p in _terrain_overrides(RunSpec(), 'fast')
                 + _dynamics_overrides(RunSpec(), sim_time=True)}
    for _, f in RUN_FIELDS:
        # None is no override: the parameter stays unset
        assert _same(overrides.get(f.name), f.default), f.name
        assert (f.name in overrides) is (f.default is not None), f.name


def test_the_optimiser_shares_the_run_defaults():
    """The seat optimiser's road and model (``afv-ride seat-opt``, the seat_optimiser node)
    default to the run's own objects, and its paper track is the terrain's.
    """
    from afv_seat_opt import paper
    from afv_seat_opt.settings import InvariantRunSettings, default_of
    from afv_terrain.profiles import closed_form

    assert default_of(InvariantRunSettings, 'preset') is default_of(ModelSettings, 'preset')
    assert default_of(InvariantRunSettings, 'speed_kmh') is default_of(TerrainSettings,
                                                                        'speed_kmh')
    assert default_of(InvariantRunSettings, 'road_class') is default_of(TerrainSettings,
                                                                         'road_class')
    assert default_of(InvariantRunSettings, 'sample_rate_hz') is default_of(TerrainSettings,
                                                                             'sample_rate_hz')
    assert paper.PAPER_TRACK_AMPLITUDE is closed_form.PAPER_AMPLITUDE is default_of(
        TerrainSettings, 'amplitude_m')
    assert paper.PAPER_TRACK_WAVELENGTH is closed_form.PAPER_WAVELENGTH is default_of(
        TerrainSettings, 'wavelength_m')
    assert paper.PAPER_TRACK_SPEED_KMH is default_of(TerrainSettings, 'speed_kmh')


def test_the_other_commands_share_the_run_defaults():
    """modes, freqresp, ride-limit and sweep campaigns: the same preset, input mode and speed
    objects as the run (no second 'plausible', 'full' or 40 km/h on the way).
    """
    import inspect

    from afv_mobility.campaigns.spec import Axes
    from afv_mobility.ride_limits import SpeedScan, VehicleSpec

    from afv_dynamics.model import load_preset
    preset = fields(ModelSettings)[0]
    assert preset.name == 'preset'
    mode = [f for f in fields(ModelSettings) if f.name == 'input_mode'][0]
    parser = build_parser()
    for command in ('modes', 'freqresp', 'ride-limit'):
        assert parser.parse_args([command]).preset is preset.default, command
    for command in ('freqresp', 'ride-limit'):
        assert parser.parse_args([command]).input_mode is mode.default, command
    assert parser.parse_args(['ride-limit']).lowest_kmh is SpeedScan.lowest_kmh
    assert inspect.signature(load_preset).parameters['name_or_path'].default is preset.default
    vehicle = VehicleSpec()
    assert vehicle.preset is preset.default and vehicle.input_mode is mode.default
    axes = Axes()
    speed = [f for f in fields(TerrainSettings) if f.name == 'speed_kmh'][0]
    assert axes.speed_kmh[0] is speed.default and axes.preset[0] is preset.default
    assert axes.input_mode[0] is mode.default
