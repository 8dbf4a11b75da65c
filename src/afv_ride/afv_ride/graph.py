"""The ride graph composed in one process: terrain -> dynamics -> recorder (+ DAQ replay).

:class:`Graph` (or :func:`run_graph`, one run through it) has three explicit stages. Set-up:
one rclpy context (its ROS domain is ``ROS_DOMAIN_ID``'s, rcl's default 0 when unset), the
nodes and one executor. Run: the graph first spins until every consumer has matched its
publishers (evidence: matched subscriptions, with a deadline), then lets the terrain stream,
then spins until the run is complete. Teardown, always (a context manager): executor, nodes
(the recorder closes its bag), context, signal handlers.

Clocks. In ``fast`` mode the terrain node owns /clock and the other nodes run on simulation
time. Flow control: the terrain never publishes more than ``max_backlog`` samples ahead of
the end of the chain (the head accelerations the recorder has written, or the collector has
received), so the reliable queues never overflow and no sample is lost. In ``realtime`` mode
the terrain stamps with the node clock (the system clock) and paces itself so that samples
go out when that clock reaches their stamps (:mod:`afv_terrain.pacing`).

With ``replay_bag`` the DAQ replay node plays a seat-accelerometer recording beside the
simulation (real-time mode only), restamped on the node clock from its first message; the
recorder keeps both streams. They start at different instants (the replay once the recorder
subscribes, the terrain once the whole graph is connected), so a comparison lines up their
first samples before correlating (``afv-ride ride --compare-with``,
:func:`afv_data.compare.compare_sources` with ``stamps='start'``).

Namespaces: ``Graph(namespace='/vehicle_1')`` runs every node under it (``--ros-args -r
__ns:=/vehicle_1`` in the graph's own context) and remaps the global topics /clock and
/diagnostics into it, so two graphs in one process see nothing of each other.

A run is complete when the dynamics node has stepped, and the recorder (or the collector)
has received, every sample the terrain announced. A run whose consumers stop making
progress after the terrain is done (samples lost on the way) ends as incomplete: the
result says what is missing (:attr:`GraphRun.incomplete`) instead of passing the part seen
off as the run. In realtime mode the result carries the dynamics node's lag behind the
wall clock (:attr:`GraphRun.lag`).
"""
from __future__ import annotations

import signal
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu

from afv_dynamics.nodes.dynamics_node import DynamicsNode
from afv_dynamics.settings import ModelSettings
from afv_interfaces import names
from afv_interfaces.errors import AfvRideError, InputError
from afv_interfaces.executables import StopRequest
from afv_interfaces.messages import stamp_to_ns
from afv_interfaces.namespaces import check_namespace
from afv_interfaces.qos import SIMULATION_CHAIN
from afv_interfaces.ros_parameters import to_parameters
from afv_interfaces.runner import localhost_only
from afv_ride.run.spec import RunSpec
from afv_terrain.nodes.terrain_node import TerrainNode
from afv_terrain.pacing import MODES
from afv_terrain.run import TerrainSettings

if TYPE_CHECKING:  # the live view (a WebSocket server) is imported only for --live
    from afv_ride.live import LiveServer

RECORDED_TOPICS = (names.WHEEL_INPUTS, names.SEAT_IMU, names.HEAD_IMU,
                   names.BODY_ACCELERATIONS, names.STATE, names.COMFORT,
                   names.DIAGNOSTICS, names.TERRAIN_STATUS, names.CLOCK)


#: 'events': rclpy's EventsExecutor (C++ event queue, several times the throughput of the
#: wait-set executors here); 'single': the classic SingleThreadedExecutor.
EXECUTORS = {'events': EventsExecutor, 'single': SingleThreadedExecutor}


#: After the terrain is done, consumers making no progress for this long (steady s) and
#: this many executor spins have lost samples: the run ends as incomplete.
STALL_S = 3.0
STALL_SPINS = 100


class GraphError(AfvRideError, RuntimeError):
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

    def callback(self, where: str) -> Callable[[Imu], None]:
        def on_imu(msg: Imu) -> None:
            self.stamps_ns[where].append(stamp_to_ns(msg.header.stamp))
            self.values[where].append(msg.linear_acceleration.z)
        return on_imu

    def series(self, where: str) -> tuple[np.ndarray, np.ndarray]:
        return (np.array(self.stamps_ns[where], dtype=np.int64),
                np.array(self.values[where], dtype=float))

    def sample_count(self, where: str) -> int:
        return len(self.values[where])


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
    #: the bag holds the dynamics node's final status (None: no bag); False: it did not
    #: reach the recorder in time, the bag's last comfort figures are the running ones
    final_status_recorded: bool | None = None
    namespace: str = '/'           # the graph's ROS namespace

    @property
    def complete(self) -> bool:
        return self.incomplete is None and not self.interrupted

    @property
    def real_time_factor(self) -> float:
        return self.sim_duration_s / self.wall_s if self.wall_s > 0 else float('inf')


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
    # Every run setting, by its own name (the terrain node declares them from the same spec).
    overrides = to_parameters(TerrainSettings, spec.terrain_settings().to_dict())
    overrides += [Parameter('mode', value=mode),
                  # a poll period now: the graph's start gate waits for the evidence
                  Parameter('start_delay_s', value=START_POLL_S)]
    if mode == 'fast':
        # Ticks as often as the executor allows; flow control sets the pace.
        overrides += [Parameter('fast_period_s', value=0.0), Parameter('fast_batch', value=100)]
    return overrides


def _dynamics_overrides(spec: RunSpec, sim_time: bool) -> list[Parameter]:
    overrides = to_parameters(ModelSettings, spec.model.to_dict())
    return overrides + [Parameter('idle_reset_s', value=0.0),
                        Parameter('use_sim_time', value=sim_time)]


#: The terrain's start timer period: how often it checks the graph's start gate (steady s).
START_POLL_S = 0.02
#: While the run goes on: how often the recorder looks for /clock until it records it (s).
DISCOVERY_S = 0.05
#: Set-up: how long the graph waits for every publisher to be matched by its consumers
#: (evidence: matched subscriptions) before it gives up (steady s).
READY_TIMEOUT_S = 30.0
#: End: how long the graph waits for the dynamics node's final status to reach the bag.
FINAL_STATUS_TIMEOUT_S = 10.0
#: Topics that are global by ROS convention (names.py); a namespaced graph remaps them into
#: its namespace, so that two graphs in one process share neither a clock nor diagnostics.
GLOBAL_TOPICS = (names.CLOCK, names.DIAGNOSTICS)


class GraphSettingError(InputError):
    """A setting of the composed graph (mode, executor, ...) is not usable."""


class Graph:
    """The ride graph composed in one process: :meth:`set_up`, :meth:`run`, :meth:`teardown`.

    Use it as a context manager, so that teardown (executor, nodes, bag, context, signal
    handlers) happens whatever ends the run, an error or Ctrl-C included::

        with Graph(spec, bag_path='bags/runs/a', namespace='/vehicle_1') as graph:
            result = graph.run()

    Arguments as :func:`run_graph`. ``namespace``: every node of the graph (and the global
    topics ``/clock`` and ``/diagnostics``, remapped) lives under it; ``'/vehicle_1'`` records
    ``/vehicle_1/dynamics/seat/imu``. One graph runs once.
    """

    def __init__(self, spec: RunSpec, bag_path: str | None = None, mode: str = 'fast',
                 timeout_s: float | None = None, max_backlog: int = 200,
                 run_metadata: str = '{}', executor: str = 'events',
                 replay_bag: str | None = None,
                 extra_nodes: Callable[[Context], Iterable[Node]] | None = None,
                 log_level: str = 'warn', replay_accept_partial: bool = False,
                 live: LiveServer | None = None, live_wait: bool = False,
                 terrain_parameters: dict | None = None, namespace: str | None = None,
                 ready_timeout_s: float = READY_TIMEOUT_S,
                 recorder_parameters: dict | None = None) -> None:
        if mode not in MODES:
            raise GraphSettingError(f'mode: expected one of {", ".join(MODES)}, got {mode!r}')
        if replay_bag is not None and (mode != 'realtime' or bag_path is None):
            raise GraphSettingError(
                'replay_bag: a live comparison with a recording runs in realtime mode and '
                'needs a bag to record both streams')
        if executor not in EXECUTORS:
            raise GraphSettingError(
                f'executor: expected one of {", ".join(EXECUTORS)}, got {executor!r}')
        self.namespace = check_namespace(namespace)
        spec.validate()     # the whole run, before any node or bag exists (what the nodes check)
        self.spec, self.bag_path, self.mode = spec, bag_path, mode
        self.timeout_s = timeout_s if timeout_s is not None else 60.0 + 20.0 * spec.duration_s
        self.ready_timeout_s = ready_timeout_s
        self.max_backlog, self.run_metadata = max_backlog, run_metadata
        self.executor_name, self.log_level = executor, log_level
        self.replay_bag, self.replay_accept_partial = replay_bag, replay_accept_partial
        self.extra_nodes, self.live, self.live_wait = extra_nodes, live, live_wait
        self.terrain_parameters = dict(terrain_parameters or {})
        self.recorder_parameters = dict(recorder_parameters or {})
        self.context: Context | None = None
        self.executor = None
        self.nodes: list = []
        self.dynamics = self.terrain = self.recorder = self.replay = self.bridge = None
        self.collector: Collector | None = None
        self._probe_subscriptions: list = []
        self._stop: StopRequest | None = None
        self._ready = False         # every consumer is matched: the terrain may start
        self._ran = False

    # --- names ---------------------------------------------------------------------------
    def topic(self, name: str) -> str:
        """The resolved name of graph topic ``name`` in this graph (what its bag records)."""
        if name in GLOBAL_TOPICS and self.namespace != '/':
            return self.namespace + name
        return names.absolute(name, self.namespace)

    def _ros_arguments(self) -> list[str]:
        args = ['--ros-args', '--log-level', self.log_level]
        if self.namespace != '/':
            args += ['-r', f'__ns:={self.namespace}']
            for name in GLOBAL_TOPICS:
                args += ['-r', f'{name}:={self.topic(name)}']
        return args

    @property
    def recorded_topics(self) -> list[str]:
        """The resolved topics the recorder records."""
        wanted = list(RECORDED_TOPICS) + ([names.DAQ_IMU, names.DAQ_STATUS]
                                          if self.replay_bag is not None else [])
        return [self.topic(t) for t in wanted]

    # --- context manager -----------------------------------------------------------------
    def __enter__(self) -> Graph:
        self.set_up()
        return self

    def __exit__(self, *_exc_info: object) -> None:
        self.teardown()

    # --- set-up --------------------------------------------------------------------------
    def set_up(self) -> None:
        """Context, nodes and executor; the terrain waits for :meth:`run` to start streaming.

        The recorder is made last, so that a node refusing to start leaves no bag behind.
        On any error the part set up is torn down before the error is raised.
        """
        if self.context is not None:
            raise GraphSettingError('set_up: this graph is set up already')
        try:
            self._set_up()
        except BaseException:
            self.teardown()
            raise

    def _set_up(self) -> None:
        localhost_only()
        self._stop = StopRequest()      # SIGINT/SIGTERM: a stop between two callbacks
        self.context = ctx = Context()
        # The ROS domain is ROS_DOMAIN_ID's, as for any ROS process (rcl: 0 when unset).
        rclpy.init(args=self._ros_arguments(), context=ctx)
        spec, sim_time = self.spec, self.mode == 'fast'
        self.dynamics = self._add(DynamicsNode(
            context=ctx, parameter_overrides=_dynamics_overrides(spec, sim_time)))
        if self.bag_path is None:   # otherwise the figures are read back from the bag
            self.collector = Collector()
            probe = self._add(rclpy.create_node('ride_collector', context=ctx))
            self._probe_subscriptions = [
                probe.create_subscription(Imu, topic, self.collector.callback(where),
                                          SIMULATION_CHAIN)
                for where, topic in (('seat', names.SEAT_IMU), ('head', names.HEAD_IMU))]
        if self.replay_bag is not None:
            from afv_ride.nodes.daq_replay_node import DaqReplayNode
            self.replay = self._add(DaqReplayNode(context=ctx, parameter_overrides=[
                Parameter('bag_path', value=str(self.replay_bag)),
                Parameter('playback_rate', value=1.0),
                Parameter('restamp', value=True), Parameter('wait_for_subscribers', value=1),
                Parameter('accept_partial', value=bool(self.replay_accept_partial))]))
        if self.extra_nodes is not None:
            for node in self.extra_nodes(ctx):
                self._add(node)
        # The wheel inputs' consumers: the dynamics node, and the recorder when there is one.
        consumers = 1 + (self.bag_path is not None)
        self.terrain = self._add(TerrainNode(
            context=ctx,
            flow_control=self._credit if self.mode == 'fast' else None,
            start_when=lambda: self._ready, acknowledged=False,
            parameter_overrides=_terrain_overrides(spec, self.mode) + [
                Parameter('min_subscribers', value=consumers)] + [
                Parameter(name, value=value)
                for name, value in self.terrain_parameters.items()]))
        if self.terrain.run.sample_count is None:
            raise GraphSettingError(
                'duration: an endless road needs a duration > 0 s for a ride run')
        if self.bag_path is not None:
            from afv_ride.nodes.recorder_node import RecorderNode
            self.recorder = self._add(RecorderNode(context=ctx, parameter_overrides=[
                Parameter('bag_path', value=str(self.bag_path)),
                Parameter('topics', value=self.recorded_topics),
                Parameter('use_sim_time', value=sim_time),
                Parameter('run_metadata', value=self.run_metadata)] + [
                Parameter(name, value=value)
                for name, value in self.recorder_parameters.items()]))
        if self.live is not None:
            from afv_ride.nodes.live_view_node import LiveViewNode
            self.bridge = self._add(LiveViewNode(server=self.live, context=ctx))
            if self.recorder is not None:    # one delivery per message: the recorder's
                self.bridge.take_from(self.recorder, self.recorded_topics)
        self.executor = _make_executor(self.executor_name, ctx)
        for node in self.nodes:
            self.executor.add_node(node)

    def _add(self, node):
        self.nodes.append(node)
        return node

    # --- evidence --------------------------------------------------------------------------
    def _consumed(self) -> int:
        """Samples through the whole chain: head accelerations recorded (or collected)."""
        if self.recorder is not None:
            return self.recorder.message_counts.get(self.topic(names.HEAD_IMU), 0)
        return len(self.collector.values['head'])

    def _credit(self) -> int:
        """Fast mode: the terrain stays at most ``max_backlog`` samples ahead of the chain."""
        return self.max_backlog - (self.terrain.samples_published - self._consumed())

    def _unmatched(self) -> list[str]:
        """The graph's topics whose consumers have not matched a publisher yet.

        /clock is left out: the terrain advertises it when it starts streaming (fast mode).
        The wheel inputs' own consumers are the terrain's ``min_subscribers``.
        """
        if self.recorder is None:
            return [topic for topic, sub in zip((names.SEAT_IMU, names.HEAD_IMU),
                                                self._probe_subscriptions, strict=True)
                    if sub.get_publisher_count() < 1]
        clock = self.topic(names.CLOCK)
        wanted = [topic for topic in self.recorded_topics if topic != clock]
        if not set(wanted) <= set(self.recorder.recorded_topics):
            self.recorder.discover()    # no data flows yet: a few spins only
        return [topic for topic in wanted if self.recorder.matched_publishers(topic) < 1]

    def _received(self) -> dict[str, int]:
        if self.recorder is None:
            return {self.topic(names.HEAD_IMU): len(self.collector.values['head'])}
        counts = self.recorder.message_counts
        return {self.topic(t): counts.get(self.topic(t), 0)
                for t in (names.WHEEL_INPUTS, names.SEAT_IMU, names.HEAD_IMU)}

    def _clock_unrecorded(self) -> bool:
        return (self.recorder is not None and self.mode == 'fast'
                and self.topic(names.CLOCK) not in self.recorder.recorded_topics)

    def _producers_done(self) -> bool:
        return self.terrain.done and (self.replay is None or self.replay.done)

    def _spin(self) -> None:
        self.executor.spin_once(timeout_sec=0.05)

    # --- the run -------------------------------------------------------------------------
    def run(self) -> GraphRun:
        """Ride the spec once: wait for the graph to be connected, stream, collect the result.

        Raises GraphError when the graph does not connect or complete in time, or the DAQ
        replay fails; a run stopped by SIGINT/SIGTERM returns with ``interrupted``.
        """
        if self.context is None:
            raise GraphSettingError('run: set the graph up first (set_up() or a with block)')
        if self._ran:
            raise GraphSettingError('run: a graph runs once; make a new Graph for another run')
        self._ran = True
        stop, dynamics, terrain = self._stop, self.dynamics, self.terrain
        if self.bridge is not None and self.live_wait:
            self._wait_for_viewer()
        self._wait_until_connected()
        expected = terrain.run.sample_count
        # In one process the graph knows the run; the terrain's 'started' status says the
        # same, but a status delivered after the first samples must not leave it unknown.
        dynamics.announce_run(expected, self.mode)
        self._ready = True          # the terrain streams at its next start tick
        start = time.monotonic()
        first_sample = self._stream(expected, start)
        wall = time.monotonic() - (first_sample or start)
        if stop.is_set():
            expected = dynamics.stream.counters.samples
        final_recorded = self._publish_final_status()
        counters = dynamics.stream.counters.as_dict()
        comfort = dynamics.stream.comfort()
        completeness = dynamics.completeness()
        lag = dynamics.lag_summary().as_dict()
        incomplete = None if stop.is_set() else incomplete_reason(
            expected, completeness.samples_seen, dynamics.stream.counters.runs, self._received())
        if self.replay is not None and self.replay.error:
            raise GraphError(f'DAQ replay failed: {self.replay.error}')
        recorded, collector = {}, self.collector
        if self.recorder is not None:
            if stop.is_set():       # the bag's completeness mark names the signal
                self.recorder.stopped_by = signal.Signals(stop.signal_number).name
            self.recorder.close()
            recorded = self.recorder.message_counts
            # nothing is read back here: the end-of-run figures stream the bag block by
            # block (afv_data.end_of_run), so memory does not grow with the ride
            from afv_data.end_of_run import BagCollector
            collector = BagCollector(self.recorder.bag_path, {
                'seat': self.topic(names.SEAT_IMU), 'head': self.topic(names.HEAD_IMU)})
        samples = expected
        if incomplete is not None:      # the figures are of what reached the collector
            samples = collector.sample_count('seat')
        return GraphRun(samples=samples,
                        sim_duration_s=max(samples - 1, 0) / self.spec.sample_rate_hz,
                        wall_s=max(wall, 1e-9),
                        bag_path=None if self.recorder is None else str(self.recorder.bag_path),
                        collector=collector, counters=counters, comfort=comfort,
                        recorded=recorded, interrupted=stop.is_set(), incomplete=incomplete,
                        completeness=completeness.as_dict(), lag=lag,
                        live={} if self.bridge is None else dict(self.bridge.forwarded),
                        final_status_recorded=final_recorded, namespace=self.namespace)

    def _stream(self, expected: int, start: float) -> float | None:
        """Spin while the run streams, until every consumer has ``expected`` samples, a stop
        signal, or a stall once the producers are done (samples lost); the wall time when
        the terrain started streaming (None if it never did).
        """
        stop, dynamics, terrain = self._stop, self.dynamics, self.terrain
        first_sample = None         # wall time when the terrain started streaming

        def complete() -> bool:
            return self._producers_done() and all(
                n >= expected for n in self._received().values())

        progress, last_progress, idle_spins = None, time.monotonic(), 0
        last_discovery = 0.0
        while not complete() and not stop.is_set():
            if time.monotonic() - start > self.timeout_s:
                raise GraphError(
                    f'ride graph: run not complete after {self.timeout_s:.0f} s: terrain '
                    f'published {terrain.samples_published}/{expected}, dynamics stepped '
                    f'{dynamics.stream.counters.samples}')
            self._spin()
            if first_sample is None and terrain.samples_published:
                first_sample = time.monotonic()
            if first_sample is not None and self._clock_unrecorded() and \
                    time.monotonic() - last_discovery > DISCOVERY_S:
                last_discovery = time.monotonic()
                self.recorder.discover()    # /clock, advertised by the fast-mode terrain
                if self.bridge is not None and not self._clock_unrecorded():
                    # Serve /clock from the recorder now, not at the viewer's next discovery
                    # period: a short fast ride could end before it, on wall-clock times.
                    self.bridge.discover()
            seen = (dynamics.stream.counters.samples, tuple(self._received().values()))
            if seen != progress:
                progress, last_progress, idle_spins = seen, time.monotonic(), 0
            elif self._producers_done():
                idle_spins += 1
                # Both bounds: a loaded machine that starves this loop is not a stall.
                if idle_spins >= STALL_SPINS and time.monotonic() - last_progress > STALL_S:
                    break       # samples were lost: incomplete_reason() says which
        return first_sample

    def _wait_for_viewer(self) -> None:
        """Spin until a live viewer is subscribed to a channel (or a stop signal came)."""
        self.bridge.discover()
        while not self._stop.is_set() and not self.bridge.viewer_ready():
            self._spin()

    def _wait_until_connected(self) -> None:
        """Spin until every consumer has matched its publishers (evidence, with a deadline),
        so that no node of the graph misses the first samples.
        """
        deadline = time.monotonic() + self.ready_timeout_s
        while not self._stop.is_set():
            unmatched = self._unmatched()
            if self.replay is not None and self.replay.error:
                raise GraphError(f'DAQ replay failed: {self.replay.error}')
            if not unmatched:
                break
            if time.monotonic() > deadline:
                raise GraphError(
                    f'ride graph: not connected after {self.ready_timeout_s:.0f} s: no '
                    f'publisher matched on {", ".join(unmatched)}')
            self._spin()
        if self.bridge is not None:     # and serve them
            self.bridge.discover()

    def _publish_final_status(self) -> bool | None:
        """The dynamics node's final status; True once the bag holds it (evidence: the
        recorder's counts on the comfort topic and /diagnostics grew), False if it did not
        arrive within FINAL_STATUS_TIMEOUT_S, None without a recorder.
        """
        recorder = self.recorder
        if recorder is None:
            self.dynamics.publish_final_status()
            return None
        watched = [self.topic(names.DIAGNOSTICS)]
        if self.dynamics.stream.comfort():      # comfort figures go out with the status
            watched.append(self.topic(names.COMFORT))
        before = {t: recorder.message_counts.get(t, 0) for t in watched}
        self.dynamics.publish_final_status()
        deadline = time.monotonic() + FINAL_STATUS_TIMEOUT_S
        while True:
            counts = recorder.message_counts
            if all(counts.get(t, 0) > n for t, n in before.items()):
                return True
            if time.monotonic() > deadline:
                return False
            self._spin()

    # --- teardown ------------------------------------------------------------------------
    def teardown(self) -> None:
        """Executor, nodes (the recorder closes its bag), context and signal handlers; always
        safe to call, also after a failed set-up, and more than once.
        """
        executor, self.executor = self.executor, None
        nodes, self.nodes = self.nodes, []
        try:
            if executor is not None:
                executor.shutdown()
        finally:
            try:
                for node in nodes:
                    node.destroy_node()
            finally:
                if self.context is not None:
                    self.context.try_shutdown()
                if self._stop is not None:
                    self._stop.release()
                    self._stop = None


def run_graph(spec: RunSpec, bag_path: str | None = None, **options: Any) -> GraphRun:
    """Ride ``spec`` through the composed graph (:class:`Graph`, whose keyword arguments
    ``options`` are, with their defaults); record every topic to ``bag_path``.

    ``terrain_parameters``: more terrain node parameters, e.g. ``{'realtime_batch': 10}``
    (bench/bench_graph.py sweeps the real-time tick size with it); ``recorder_parameters``
    the same for the recorder, e.g. ``{'chunk_compression': 'none'}``.

    ``replay_accept_partial``: play ``replay_bag`` even if it is marked as partial (an
    interrupted import; see :mod:`afv_data.bags.completeness`).

    ``extra_nodes(ctx)`` may return more nodes to spin in the same executor (probes).

    ``live``: an :class:`afv_ride.live.LiveServer` (started and stopped by the caller) that
    serves every topic of the graph while it runs (:mod:`afv_ride.nodes.live_view_node`);
    with ``live_wait`` the terrain starts only once a viewer has subscribed to a channel.

    ``namespace``: run every node under it (e.g. ``/vehicle_2``), see :class:`Graph`.
    """
    with Graph(spec, bag_path, **options) as graph:
        return graph.run()
