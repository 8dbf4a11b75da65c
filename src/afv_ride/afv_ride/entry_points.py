"""Console scripts of afv_ride: stop signals are taken before the heavy modules load.

A stop signal before a program has taken over ends ``afv-ride`` with status 130 (what a
shell reports for Ctrl-C) and a node with status 0, without a traceback.
"""
from afv_interfaces.executables import entry


def afv_ride() -> int:
    return entry('afv_ride.cli.main', interrupted=130)


def recorder_node() -> int:
    return entry('afv_ride.nodes.recorder_node')


def daq_replay_node() -> int:
    return entry('afv_ride.nodes.daq_replay_node')


def live_view() -> int:
    return entry('afv_ride.nodes.live_view_node')
