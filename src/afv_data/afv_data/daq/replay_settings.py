"""Settings of a DAQ replay: the one source of their defaults, units and ranges (no rclpy).

The replay node declares them as ROS parameters (:func:`afv_interfaces.ros_parameters.
declare`) and ``afv-ride daq replay`` makes its options from them
(:func:`afv_interfaces.specs.add_options`), so a default or a range is written here only.
``bag_path`` and ``topics`` (a list or one string) stay the node's own.
"""
from __future__ import annotations

from dataclasses import dataclass

from afv_interfaces.specs import Settings, setting


@dataclass(frozen=True)
class ReplaySettings(Settings):
    playback_rate: float = setting(
        1.0, 'playback speed, x real time (1 = original timing); ignored with fast',
        minimum=0.01, maximum=1000.0)
    fast: bool = setting(False, 'as fast as possible on simulation time; publishes /clock',
                         read_only=True)
    start_offset_s: float = setting(
        0.0, "skip this much of the bag from its first message (at most the bag's duration, "
        'first to last message)', unit='s', minimum=0.0, maximum=1e9, read_only=True)
    loop: bool = setting(False, 'start again at the end of the bag (/clock and restamped '
                                'stamps keep increasing; recorded stamps repeat)')
    restamp: bool = setting(False, 're-base header stamps to the graph clock (play start + '
                                   'bag time / playback_rate; the /clock value in fast mode) '
                                   'instead of the recorded ones', read_only=True)
    wait_for_subscribers: int = setting(
        0, 'start only when every replayed topic has this many subscribers', minimum=0,
        maximum=100, read_only=True)
    skip_unknown_types: bool = setting(
        False, 'leave out (and name) the topics whose message type is not installed instead '
        'of refusing the bag', read_only=True)
    accept_partial: bool = setting(
        False, 'play a bag marked as partial (an interrupted import); refused otherwise',
        read_only=True)

    @classmethod
    def source_name(cls) -> str:
        return 'daq replay'
