"""Flow control across processes: the consumers' side of the contract (pure Python, no rclpy).

In fast mode nothing but its consumers can pace the terrain: it publishes as fast as it can,
and a reliable KEEP_LAST history drops what a slower reader has not taken. So every
consumer of the wheel inputs that must lose nothing (the dynamics node, the recorder)
acknowledges its progress on ``terrain/wheel_inputs/acknowledged``
(:data:`afv_interfaces.names.WHEEL_INPUTS_ACKNOWLEDGED`, std_msgs/msg/Header, QoS
``acknowledgement``): ``frame_id`` = the consumer node's fully qualified name, ``stamp`` = the
stamp of the last wheel input it has processed (the dynamics node: stepped and published
its outputs; the recorder: written to the bag). A consumer announces itself with a first
acknowledgement when it starts (stamp 0: nothing yet), then acknowledges every
:data:`ACK_EVERY_SAMPLES` samples and, on a steady timer of :data:`ACK_PERIOD_S`, whatever
it processed since (so the end of a run is acknowledged too, and a lost ack is repeated).

The terrain (:class:`afv_terrain.pacing.Acknowledgements`) keeps at most its
``flow_window`` samples ahead of the slowest consumer it waits for; the window is well
below the KEEP_LAST depth of the simulation chain (5000), so no queue overflows.
"""
from __future__ import annotations

#: A consumer acknowledges after this many samples ...
ACK_EVERY_SAMPLES = 50
#: ... and on a steady timer of this period, when it has processed anything since.
ACK_PERIOD_S = 0.1
#: The terrain's default window: samples it may publish beyond the slowest acknowledgement.
DEFAULT_FLOW_WINDOW = 1000


class Acknowledger:
    """When a consumer acknowledges: after ``every`` samples, or on its timer if anything is new.

    ``processed(stamp_ns)`` after each sample; it returns the stamp to acknowledge now (or
    None). ``due()`` on the timer: the stamp to acknowledge if it moved since the last ack.
    ``pending()``: the first announcement (stamp 0) before anything was processed.
    """

    def __init__(self, every: int = ACK_EVERY_SAMPLES) -> None:
        self.every = max(1, int(every))
        self.last_ns: int | None = None       # last processed stamp
        self.acked_ns: int | None = None      # last acknowledged stamp
        self._since = 0

    def processed(self, stamp_ns: int) -> int | None:
        self.last_ns = stamp_ns
        self._since += 1
        if self._since >= self.every:
            return self._ack()
        return None

    def due(self) -> int | None:
        if self.last_ns is not None and self.last_ns != self.acked_ns:
            return self._ack()
        return None

    def _ack(self) -> int:
        self._since = 0
        self.acked_ns = self.last_ns
        return self.last_ns
