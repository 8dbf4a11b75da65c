"""What a recorder has of the terrain's runs: the bag's completeness mark (pure Python, no rclpy).

The recorder feeds it the terrain's run status ('started' with the announced sample count,
'done' with the last sample's stamp) and the stamp of every wheel input and dynamics output
it has written. From that it knows

* whether every run it saw is recorded to its end (:meth:`RunTally.recorded`): the run's
  wheel inputs up to its 'done' stamp (or its announced count) and the dynamics outputs it
  follows up to that stamp;
* the bag's mark when it closes (:meth:`RunTally.mark`): ``complete`` (no run, or every run
  recorded to its end with all its announced samples: wheel inputs, and the outputs of a
  dynamics node that took part in it), ``incomplete`` (a run ended, samples of it are
  missing), ``interrupted`` (closed mid-run: a stop signal, with its name).
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field

from afv_data.bags.completeness import COMPLETE, INCOMPLETE, INTERRUPTED

_STAMP = {0: struct.Struct('>iI'), 1: struct.Struct('<iI')}


def header_stamp_ns(data: bytes) -> int | None:
    """The header stamp (ns) of a serialized message that starts with a std_msgs/Header
    (JointState, Imu, DiagnosticArray): CDR encapsulation (4 bytes), then sec, nanosec.
    None if ``data`` is too short or not plain CDR.
    """
    if len(data) < 12 or data[0] != 0 or data[1] not in _STAMP:
        return None
    sec, nanosec = _STAMP[data[1]].unpack_from(data, 4)
    return sec * 1_000_000_000 + nanosec


@dataclass
class Run:
    """One run of the terrain as the recorder saw it."""

    start_ns: int
    announced: int | None           # None: endless (or not said)
    written: int = 0                # wheel inputs of the run written
    done_ns: int | None = None      # the run's last stamp, once the terrain said 'done'
    followers: dict[str, int] = field(default_factory=dict)    # topic -> messages of the run

    @property
    def ended(self) -> bool:
        return self.done_ns is not None

    def contains(self, stamp_ns: int) -> bool:
        return self.start_ns <= stamp_ns and (self.done_ns is None or stamp_ns <= self.done_ns)

    @property
    def whole(self) -> bool:
        """Every announced wheel input of the run is written."""
        return self.announced is not None and self.written >= self.announced

    def all_outputs(self, expected: set[str]) -> bool:
        """Every followed topic that has messages of the run, and every ``expected`` one
        (a producer of it consumed the run), has all its samples.
        """
        return self.announced is not None and all(
            self.followers.get(topic, 0) >= self.announced
            for topic in set(self.followers) | expected)


class RunTally:
    """The runs of one terrain and the stamps written per followed topic (module docstring).

    ``followers``: topics whose messages carry the stamps of the wheel inputs (the dynamics
    node's seat and head accelerations); a run is recorded to its end once each of those
    the recorder records is written up to the run's last stamp.
    """

    def __init__(self) -> None:
        self.runs: list[Run] = []
        self.last_wheel_ns: int | None = None
        self.last_ns: dict[str, int] = {}
        #: Followed topics a consumer of the runs publishes (the dynamics node's, once the
        #: recorder has heard of it): a run without all their samples is not complete, even
        #: when none of them reached the bag.
        self.expected: set[str] = set()

    # --- what the recorder sees -------------------------------------------------------------
    def started(self, start_ns: int, announced: int | None) -> None:
        if self.runs and self.runs[-1].start_ns == start_ns:
            return      # the same status again (latched, or a second publisher)
        self.runs.append(Run(start_ns, announced))

    def done(self, last_ns: int) -> None:
        for run in reversed(self.runs):
            if run.start_ns <= last_ns:
                run.done_ns = last_ns
                return

    def _run_of(self, stamp_ns: int) -> Run | None:
        return next((run for run in reversed(self.runs) if run.contains(stamp_ns)), None)

    def wheel_input(self, stamp_ns: int) -> None:
        self.last_wheel_ns = stamp_ns
        run = self._run_of(stamp_ns)
        if run is not None:
            run.written += 1

    def follower(self, topic: str, stamp_ns: int) -> None:
        self.last_ns[topic] = max(stamp_ns, self.last_ns.get(topic, stamp_ns))
        run = self._run_of(stamp_ns)
        if run is not None:
            run.followers[topic] = run.followers.get(topic, 0) + 1

    # --- what it knows ------------------------------------------------------------------------
    @property
    def current(self) -> Run | None:
        return self.runs[-1] if self.runs else None

    def recorded(self, followers: list[str]) -> bool:
        """The last run has ended and is in the bag up to its end, its wheel inputs and
        ``followers`` (recorded topics stamped like them); False before any run.
        """
        run = self.current
        if run is None or not run.ended:
            return False
        end = run.done_ns
        if self.last_wheel_ns is None or (self.last_wheel_ns < end and not run.whole):
            return False
        return all(self.last_ns.get(topic, -1) >= end for topic in followers)

    def mark(self, stopped_by: str | None) -> dict[str, str]:
        """The bag's completeness keys (afv_data.bags.completeness) as it closes now."""
        written = sum(run.written for run in self.runs)
        announced = [run.announced for run in self.runs]
        values = {'samples_written': str(written)}
        if announced and None not in announced:
            values['samples_expected'] = str(sum(announced))
        run = self.current
        if run is not None and not run.ended and not run.whole:
            values['completeness'] = INTERRUPTED
            values['interrupted_by'] = stopped_by or 'close'
        elif any(r.announced is not None and not (r.whole and r.all_outputs(self.expected))
                 for r in self.runs):
            values['completeness'] = INCOMPLETE
        else:
            values['completeness'] = COMPLETE
        return values
