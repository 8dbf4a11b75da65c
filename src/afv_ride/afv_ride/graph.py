"""The ride graph composed in one process: terrain -> dynamics -> recorder (+ DAQ replay).

All nodes share one rclpy context and one executor. In ``fast`` mode the terrain
node owns /clock and the other nodes run on simulation time; in-process flow control
keeps the terrain at most ``max_backlog`` samples ahead of the dynamics node, so the
reliable queues never overflow and no sample is lost. In ``realtime`` mode the
terrain paces itself on the steady clock.

With ``replay_bag`` the DAQ replay node plays a seat-accelerometer recording beside
the simulation (real-time mode only: both streams are stamped on the same wall
clock, the replay with ``restamp``), the recorder keeps both, and the caller can
compare them at the end (:func:`afv_ride.compare.compare_sources`).

A run is complete when the dynamics node has stepped, and the recorder (or the collector)
has received, every sample the terrain announced. A run whose consumers stop making
progress after the terrain is done (samples lost on the way) ends as incomplete: the
result says what is missing (:attr:`GraphRun.incomplete`) instead of passing the part seen
off as the run. In realtime mode the result carries the dynamics node's lag behind the
wall clock (:attr:`GraphRun.lag`).
"""
from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu

from afv_dynamics import topics
from afv_dynamics.executables import StopRequest
from afv_dynamics.nodes.dynamics_node import DynamicsNode
from afv_dynamics.nodes.messages import stamp_to_ns
from afv_dynamics.nodes.runner import localhost_only
from afv_ride.runs import TERRAIN_FIELDS, RunSpec
from afv_terrain.nodes.terrain_node import TerrainNode

RECORDED_TOPICS = (topics.WHEEL_INPUTS, topics.SEAT_IMU, topics.HEAD_IMU,
                   topics.BODY_ACCELERATIONS, topics.STATE, topics.COMFORT,
                   topics.DYNAMICS_DIAGNOSTICS, topics.TERRAIN_STATUS, topics.CLOCK)


#: 'events': rclpy's EventsExecutor (C++ event queue, several times the throughput of the
#: wait-set executors here); 'single': the classic SingleThreadedExecutor.
EXECUTORS = {'events': EventsExecutor, 'single': SingleThreadedExecutor}


#: After the terrain is done, consumers making no progress for this long (steady s) and
#: this many executor spins have lost samples: the run ends as incomplete.
STALL_S = 3.0
STALL_SPINS = 100


class GraphError(RuntimeError):
    """The graph did not complete its run."""


def incomplete_reason(expected: int, stepped: int, runs: int, received: dict[str, int]
                      ) -> str | None:
    """What is missing from a run of ``expected`` samples (None: nothing).

    ``stepped``: samples the dynamics node integrated in its current run; ``runs``: runs it
    started (more than one means the model restarted from rest part-way); ``received``:
    messages per topic the recorder or collector got.
    """
    missing = []
    if stepped < expected:
        missing.append(f'the dynamics node stepped {stepped} of {expected} samples')
    if runs > 1:
        missing.append(f'the dynamics node restarted its run {runs - 1} time(s) part-way')
    missing += [f'{topic}: {count} of {expected} messages received'
                for topic, count in received.items() if count < expected]
    return '; '.join(missing) or None


@dataclass
class Collector:
    """Seat and head accelerations as the dynamics node publishes them."""

    stamps_ns: dict[str, list[int]] = field(default_factory=lambda: {'seat': [], 'head': []})
    values: dict[str, list[float]] = field(default_factory=lambda: {'seat': [], 'head': []})
    latency_s: list[float] = field(default_factory=list)

    def callback(self, where: str):
        def on_imu(msg: Imu) -> None:
            self.stamps_ns[where].append(stamp_to_ns(msg.header.stamp))
            self.values[where].append(msg.linear_acceleration.z)
        return on_imu

    @classmethod
    def from_bag(cls, bag_path) -> Collector:
        """The seat and head accelerations recorded in a bag."""
        from afv_ride.bags import read_series
        collector = cls()
        for where, topic in (('seat', topics.SEAT_IMU), ('head', topics.HEAD_IMU)):
            stamps, values = read_series(bag_path, topic, 'linear_acceleration.z',
                                         msgtype='sensor_msgs/msg/Imu', stamps_ns=True)
            collector.stamps_ns[where] = stamps.tolist()
            collector.values[where] = values.tolist()
        return collector

    def series(self, where: str) -> tuple[np.ndarray, np.ndarray]:
        return (np.array(self.stamps_ns[where], dtype=np.int64),
                np.array(self.values[where], dtype=float))


@dataclass
class GraphRun:
    """What a completed graph run reports."""

    samples: int                   # samples the figures are of (the run's, when complete)
    sim_duration_s: float
    wall_s: float
    bag_path: str | None
    collector: Collector
    counters: dict[str, Any]
    comfort: dict[str, Any]
    recorded: dict[str, int]
    interrupted: bool = False      # stopped by SIGINT/SIGTERM before the run was complete
    incomplete: str | None = None  # what is missing when the run ended short (None: complete)
    completeness: dict[str, Any] = field(default_factory=dict)   # the dynamics node's view
    lag: dict[str, Any] = field(default_factory=dict)            # real-time lag (LagSummary)
    live: dict[str, int] = field(default_factory=dict)   # messages sent to viewers, per topic

    @property
    def complete(self) -> bool:
        return self.incomplete is None and not self.interrupted

    @property
    def real_time_factor(self) -> float:
        return self.sim_duration_s / self.wall_s if self.wall_s > 0 else float('inf')


def _stop_on_signals() -> tuple[StopRequest, object]:
    """SIGINT/SIGTERM set an event instead of raising inside a callback, so that a stopped
    run still closes its bag; returns the event and a function restoring the handlers.

    The process's stop signals (:class:`afv_dynamics.executables.StopRequest`): once a
    signal stopped the run, the ones that follow do not interrupt the caller either (the
    ``afv-ride ride`` message saying where the bag is).
    """
    stop = StopRequest()
    return stop, stop.release


def _wait_for_viewer(ex, bridge, stop: StopRequest) -> None:
    """Spin until a live viewer is subscribed to a channel (or a stop signal came)."""
    bridge.discover()
    while not stop.is_set() and not bridge.viewer_ready():
        ex.spin_once(timeout_sec=0.05)


def _make_executor(name: str, ctx: Context):
    if name == 'events':
        # EventsExecutor calls faulthandler.enable(), which needs a real stderr file;
        # give it the process's own when stderr is redirected (pytest capture, pipes).
        saved, sys.stderr = sys.stderr, sys.__stderr__
        try:
            return EventsExecutor(context=ctx)
        finally:
            sys.stderr = saved
    return EXECUTORS[name](context=ctx)


def _terrain_overrides(spec: RunSpec, mode: str) -> list[Parameter]:
    overrides = [Parameter('profile', value=spec.profile),
                 Parameter('speed_kmh', value=float(spec.speed_kmh)),
                 Parameter('duration_s', value=float(spec.duration_s)),
                 Parameter('sample_rate_hz', value=float(spec.sample_rate_hz)),
                 Parameter('model_preset', value=spec.preset),
                 Parameter('mode', value=mode), Parameter('start_delay_s', value=0.3)]
    for key, value in spec.profile_options.items():
        overrides.append(Parameter(TERRAIN_FIELDS[key], value=value))
    if mode == 'fast':
        # Ticks as often as the executor allows; flow control sets the pace.
        overrides += [Parameter('fast_period_s', value=0.0), Parameter('fast_batch', value=100)]
    return overrides


def _dynamics_overrides(spec: RunSpec, sim_time: bool) -> list[Parameter]:
    overrides = [Parameter('model_preset', value=spec.preset),
                 Parameter('input_mode', value=spec.input_mode),
                 Parameter('idle_reset_s', value=0.0),
                 Parameter('use_sim_time', value=sim_time)]
    for name in ('seat_x', 'seat_stiffness', 'seat_damping'):
        value = getattr(spec, name)
        if value is not None:
            overrides.append(Parameter(name, value=float(value)))
    return overrides


def run_graph(spec: RunSpec, bag_path: str | None = None, mode: str = 'fast',
              timeout_s: float | None = None, max_backlog: int = 200,
              run_metadata: str = '{}', executor: str = 'events',
              replay_bag: str | None = None, extra_nodes=None,
              log_level: str = 'warn', replay_accept_partial: bool = False,
              live=None, live_wait: bool = False,
              terrain_parameters: dict | None = None) -> GraphRun:
    """Ride ``spec`` through the composed graph; record every topic to ``bag_path``.

    ``terrain_parameters``: more terrain node parameters, e.g. ``{'realtime_batch': 10}``
    (bench/bench_graph.py sweeps the real-time tick size with it).

    ``replay_accept_partial``: play ``replay_bag`` even if it is marked as partial (an
    interrupted import; see :mod:`afv_ride.bags.completeness`).

    ``extra_nodes(ctx)`` may return more nodes to spin in the same executor (probes).

    ``live``: an :class:`afv_ride.live.LiveServer` (started and stopped by the caller) that
    serves every topic of the graph while it runs (:mod:`afv_ride.nodes.live_view_node`);
    with ``live_wait`` the terrain starts only once a viewer has subscribed to a channel.
    """
    if mode not in ('fast', 'realtime'):
        raise ValueError(f"mode: expected 'fast' or 'realtime', got {mode!r}")
    if replay_bag is not None and (mode != 'realtime' or bag_path is None):
        raise ValueError('replay_bag: a live comparison with a recording runs in realtime mode '
                         'and needs a bag to record both streams')
    if executor not in EXECUTORS:
        raise ValueError(f'executor: expected one of {", ".join(EXECUTORS)}, got {executor!r}')
    spec.validate()     # the whole run, before any node or bag exists (what the nodes check)
    localhost_only()
    stop, restore_signals = _stop_on_signals()
    ctx = Context()
    rclpy.init(args=['--ros-args', '--log-level', log_level], context=ctx,
               domain_id=int(os.environ.get('ROS_DOMAIN_ID', '0')))
    nodes: list = []
    try:
        sim_time = mode == 'fast'
        dynamics = DynamicsNode(context=ctx, parameter_overrides=_dynamics_overrides(
            spec, sim_time))
        nodes.append(dynamics)
        recorder = None
        if bag_path is not None:
            from afv_ride.nodes.recorder_node import RecorderNode
            recorded_topics = list(RECORDED_TOPICS) + ([topics.DAQ_IMU, topics.DAQ_STATUS]
                                                       if replay_bag is not None else [])
            recorder = RecorderNode(context=ctx, parameter_overrides=[
                Parameter('bag_path', value=str(bag_path)),
                Parameter('topics', value=recorded_topics),
                Parameter('use_sim_time', value=sim_time),
                Parameter('run_metadata', value=run_metadata)])
            nodes.append(recorder)
        collector = None
        if recorder is None:    # otherwise the figures are read back from the bag
            collector = Collector()
            probe = rclpy.create_node('ride_collector', context=ctx)
            nodes.append(probe)
            probe.create_subscription(Imu, topics.SEAT_IMU, collector.callback('seat'),
                                      topics.SIMULATION_CHAIN)
            probe.create_subscription(Imu, topics.HEAD_IMU, collector.callback('head'),
                                      topics.SIMULATION_CHAIN)
        replay = None
        if replay_bag is not None:
            from afv_ride.nodes.daq_replay_node import DaqReplayNode
            replay = DaqReplayNode(context=ctx, parameter_overrides=[
                Parameter('bag_path', value=str(replay_bag)), Parameter('rate', value=1.0),
                Parameter('restamp', value=True), Parameter('wait_for_subscribers', value=1),
                Parameter('accept_partial', value=bool(replay_accept_partial))])
            nodes.append(replay)
        if extra_nodes is not None:
            nodes.extend(extra_nodes(ctx))
        bridge = None
        if live is not None:
            from afv_ride.nodes.live_view_node import LiveViewNode
            bridge = LiveViewNode(server=live, context=ctx)
            nodes.append(bridge)
            if recorder is not None:    # one delivery per message: the recorder's
                bridge.take_from(recorder, recorded_topics)
        ex = _make_executor(executor, ctx)
        for node in nodes:
            ex.add_node(node)
        if bridge is not None and live_wait:
            _wait_for_viewer(ex, bridge, stop)
        terrain = TerrainNode(context=ctx, parameter_overrides=_terrain_overrides(spec, mode) + [
            Parameter(name, value=value) for name, value in (terrain_parameters or {}).items()])
        nodes.append(terrain)
        ex.add_node(terrain)
        expected = terrain.run.sample_count
        if expected is None:
            raise ValueError('duration: an endless road needs a duration > 0 s for a ride run')
        # In one process the graph knows the run; the terrain's 'started' status says the
        # same, but a status delivered after the first samples must not leave it unknown.
        dynamics.announce_run(expected, mode)
        if mode == 'fast':
            # Keep the terrain a bounded number of samples ahead of every consumer.
            def credit() -> int:
                if recorder is not None:
                    consumed = recorder.message_counts.get(topics.HEAD_IMU, 0)
                else:
                    consumed = len(collector.values['head'])
                return max_backlog - (terrain.samples_published - consumed)
            terrain.flow_control = credit
        if recorder is not None:   # discover every publisher before the first sample
            recorder._discover()
        if bridge is not None:     # and serve them
            bridge.discover()
        limit = timeout_s if timeout_s is not None else 60.0 + 20.0 * spec.duration_s
        start = time.monotonic()
        first_sample = None        # wall time when the terrain started streaming

        def received() -> dict[str, int]:
            if recorder is None:
                return {topics.HEAD_IMU: len(collector.values['head'])}
            counts = recorder.message_counts
            return {t: counts.get(t, 0)
                    for t in (topics.WHEEL_INPUTS, topics.SEAT_IMU, topics.HEAD_IMU)}

        def producers_done() -> bool:
            return terrain.done and (replay is None or replay.done)

        def complete() -> bool:
            return producers_done() and all(n >= expected for n in received().values())

        progress, last_progress, idle_spins = None, time.monotonic(), 0
        while not complete() and not stop.is_set():
            if time.monotonic() - start > limit:
                raise GraphError(
                    f'ride graph: run not complete after {limit:.0f} s: terrain published '
                    f'{terrain.samples_published}/{expected}, dynamics stepped '
                    f'{dynamics.stream.counters.samples}')
            ex.spin_once(timeout_sec=0.05)
            if first_sample is None and terrain.samples_published:
                first_sample = time.monotonic()
            seen = (dynamics.stream.counters.samples, tuple(received().values()))
            if seen != progress:
                progress, last_progress, idle_spins = seen, time.monotonic(), 0
            elif producers_done():
                idle_spins += 1
                # Both bounds: a loaded machine that starves this loop is not a stall.
                if idle_spins >= STALL_SPINS and time.monotonic() - last_progress > STALL_S:
                    break       # samples were lost: incomplete_reason() says which
        wall = time.monotonic() - (first_sample or start)
        if stop.is_set():
            expected = dynamics.stream.counters.samples
        dynamics._publish_status(final=True)
        settle = time.monotonic() + 0.2          # let the final status reach the recorder
        while time.monotonic() < settle:
            ex.spin_once(timeout_sec=0.02)
        counters = dynamics.stream.counters.as_dict()
        comfort = dynamics.stream.comfort()
        completeness = dynamics.completeness()
        lag = dynamics.lag_summary().as_dict()
        incomplete = None if stop.is_set() else incomplete_reason(
            expected, completeness.samples_seen, dynamics.stream.counters.runs, received())
        if replay is not None and replay.error:
            raise GraphError(f'DAQ replay failed: {replay.error}')
        recorded = {}
        if recorder is not None:
            recorder.close()
            recorded = recorder.message_counts
            collector = Collector.from_bag(recorder.bag_path)
        ex.shutdown()
        samples = expected
        if incomplete is not None:      # the figures are of what reached the collector
            samples = len(collector.values['seat'])
        return GraphRun(samples=samples,
                        sim_duration_s=max(samples - 1, 0) / spec.sample_rate_hz,
                        wall_s=max(wall, 1e-9),
                        bag_path=None if recorder is None else str(recorder.bag_path),
                        collector=collector, counters=counters, comfort=comfort,
                        recorded=recorded, interrupted=stop.is_set(), incomplete=incomplete,
                        completeness=completeness.as_dict(), lag=lag,
                        live={} if bridge is None else dict(bridge.forwarded))
    finally:
        for node in nodes:
            node.destroy_node()
        ctx.try_shutdown()
        restore_signals()
