"""The terrain node's own parameters (how it streams), beside the run's (:mod:`.run`).

Plain Python: :class:`TerrainNodeSettings` is the spec the node declares its parameters
from (:func:`afv_interfaces.ros_parameters.declare`); the run itself (profile, speed, ...)
is :class:`afv_terrain.run.TerrainSettings`, and the throttle's three settings are
:class:`afv_terrain.pacing.Throttle`'s own specs.
"""
from __future__ import annotations

from dataclasses import dataclass

from afv_interfaces.flow import DEFAULT_FLOW_WINDOW
from afv_interfaces.specs import fields, same_setting, setting
from afv_terrain.pacing import Pacing, Throttle
from afv_terrain.run import TerrainSettingsBase


@dataclass(frozen=True)
class TerrainNodeSettings(TerrainSettingsBase):
    """How the terrain node streams a run (its parameters of the same names)."""

    mode: str = same_setting(Pacing, 'mode')
    start_delay_s: float = setting(0.5, 'Steady-clock wait before the first sample, so '
                                   'subscribers match', unit='s', minimum=0.0, maximum=60.0)
    realtime_batch: int = same_setting(Throttle, 'realtime_batch')
    fast_batch: int = same_setting(Throttle, 'fast_batch')
    fast_period_s: float = same_setting(Throttle, 'fast_period_s')
    exit_when_done: bool = setting(False, 'main() returns when the run is complete')
    min_subscribers: int = setting(
        0, 'Start streaming only once this many subscriptions match the wheel inputs (after '
        'start_delay_s), so no process of the graph misses the first samples; fast mode: and '
        'this many consumers have announced themselves on the acknowledgement topic (a '
        'subscriber that never acknowledges, e.g. ros2 topic echo, is not one)',
        minimum=0, maximum=100)
    flow_window: int = setting(
        DEFAULT_FLOW_WINDOW, 'Fast mode: samples the stream may run ahead of the slowest '
        'acknowledging consumer (well below the KEEP_LAST depth 5000 of the chain)',
        unit='samples', minimum=1, maximum=4000)

    def throttle(self) -> Throttle:
        return Throttle(**{f.name: getattr(self, f.name) for f in fields(Throttle)})


#: The throttle's parameters: a change applies at the next tick, without a restart.
THROTTLE_PARAMETERS = tuple(f.name for f in fields(Throttle))
