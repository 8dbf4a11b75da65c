"""End-of-run figures and plot of a ride, in memory that does not grow with its duration.

``afv-ride ride`` reports the seat and head figures of the whole run and draws them. A
recorded run reads them back from its bag block by block
(:func:`afv_data.bags.reader.iter_series_blocks`: one pass, a chunk at a time), feeds the
figures through :class:`afv_dynamics.comfort.SignalFiguresAccumulator` (the same figures
as :func:`afv_ride.run.figures.run_figures` on the whole arrays) and keeps for the plot a
:class:`MinMaxEnvelope`: per bin of samples, the smallest and the largest sample with their
stamps, at most ``max_bins`` bins (about one per pixel of the plot's width), so that every
peak of the record is drawn however long it is.
"""
from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

from afv_data.bags.reader import IMU_TYPE, SeriesBlock, iter_series_blocks
from afv_dynamics.comfort import SignalFiguresAccumulator
from afv_interfaces import names
from afv_interfaces.errors import user_path

#: The plotted and reported outputs: label -> topic (as in the bag).
RIDE_OUTPUTS = {'seat': names.absolute(names.SEAT_IMU), 'head': names.absolute(names.HEAD_IMU)}
#: Bins of the plot envelope: about the pixels across the plot (9 in at 110 dpi).
PLOT_BINS = 1000


class SeriesSource(Protocol):
    """What a ride's collector gives: ``series(label) -> (stamps_ns, values)`` per output."""

    def series(self, where: str) -> tuple[np.ndarray, np.ndarray]: ...


class MinMaxEnvelope:
    """The min/max envelope of a series fed in blocks, in at most ``max_bins`` bins.

    Sample ``i`` (counted from the first) falls in bin ``i // width``. ``width`` starts at 1
    and doubles (neighbouring bins merged in pairs) whenever more than ``max_bins`` bins
    would be needed, so memory is O(max_bins) whatever the length, and every bin keeps its
    exact smallest and largest sample and their stamps: the true minimum and maximum of
    the whole series are always among the points of :meth:`series`, and so are its first
    and last samples (the plot spans the whole run).
    """

    def __init__(self, max_bins: int = PLOT_BINS) -> None:
        if max_bins < 2:
            raise ValueError(f'max_bins must be >= 2, got {max_bins}')
        self.max_bins = int(max_bins)
        self.width = 1
        self.sample_count = 0
        self._low = np.zeros(0)
        self._low_ns = np.zeros(0, dtype=np.int64)
        self._high = np.zeros(0)
        self._high_ns = np.zeros(0, dtype=np.int64)
        self._ends_ns = np.zeros(2, dtype=np.int64)     # first and last sample
        self._ends = np.zeros(2)

    def update(self, stamps_ns: ArrayLike, values: ArrayLike) -> None:
        """Add consecutive samples (their stamps in ns and values, 1-D, same length)."""
        stamps = np.asarray(stamps_ns, dtype=np.int64).reshape(-1)
        x = np.asarray(values, dtype=float).reshape(-1)
        if stamps.size != x.size:
            raise ValueError(f'{stamps.size} stamps for {x.size} values')
        if x.size:
            if not self.sample_count:
                self._ends_ns[0], self._ends[0] = stamps[0], x[0]
            self._ends_ns[1], self._ends[1] = stamps[-1], x[-1]
        while x.size:
            # grow the bins first, so that this block's bins fit
            while -(-(self.sample_count + x.size) // self.width) > self.max_bins:
                self._merge_pairs()
            filled = self.sample_count % self.width
            if filled:          # the open bin: fill it up
                take = min(self.width - filled, x.size)
                self._join_last(stamps[:take], x[:take])
            else:
                take = x.size - x.size % self.width
                if take:
                    self._append_bins(stamps[:take], x[:take], self.width)
                else:           # fewer samples than a bin: a new, open bin
                    take = x.size
                    self._append_bins(stamps, x, take)
            self.sample_count += take
            stamps, x = stamps[take:], x[take:]

    def _append_bins(self, stamps: np.ndarray, x: np.ndarray, width: int) -> None:
        rows = x.reshape(-1, width)
        stamp_rows = stamps.reshape(-1, width)
        index = np.arange(rows.shape[0])
        low, high = rows.argmin(axis=1), rows.argmax(axis=1)
        self._low = np.concatenate((self._low, rows[index, low]))
        self._low_ns = np.concatenate((self._low_ns, stamp_rows[index, low]))
        self._high = np.concatenate((self._high, rows[index, high]))
        self._high_ns = np.concatenate((self._high_ns, stamp_rows[index, high]))

    def _join_last(self, stamps: np.ndarray, x: np.ndarray) -> None:
        low, high = int(x.argmin()), int(x.argmax())
        if x[low] < self._low[-1]:
            self._low[-1], self._low_ns[-1] = x[low], stamps[low]
        if x[high] > self._high[-1]:
            self._high[-1], self._high_ns[-1] = x[high], stamps[high]

    def _merge_pairs(self) -> None:
        count = self._low.size
        if count % 2:           # an odd last bin becomes the first half of a wider one
            pad = ((0, 1),)
            low = np.pad(self._low, pad, constant_values=np.inf)
            high = np.pad(self._high, pad, constant_values=-np.inf)
            low_ns, high_ns = np.pad(self._low_ns, pad), np.pad(self._high_ns, pad)
        else:
            low, high, low_ns, high_ns = self._low, self._high, self._low_ns, self._high_ns
        index = np.arange(low.size // 2)
        pick_low = low.reshape(-1, 2).argmin(axis=1)        # ties: the earlier bin
        pick_high = high.reshape(-1, 2).argmax(axis=1)
        self._low = low.reshape(-1, 2)[index, pick_low]
        self._low_ns = low_ns.reshape(-1, 2)[index, pick_low]
        self._high = high.reshape(-1, 2)[index, pick_high]
        self._high_ns = high_ns.reshape(-1, 2)[index, pick_high]
        self.width *= 2

    def series(self) -> tuple[np.ndarray, np.ndarray]:
        """``(stamps_ns, values)``: the first sample, each bin's minimum and maximum, the last
        sample, in time order, each sample once: at most ``2 * max_bins + 2`` points.
        """
        if not self.sample_count:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        stamps = np.concatenate((self._ends_ns[:1], self._low_ns, self._high_ns,
                                 self._ends_ns[1:]))
        values = np.concatenate((self._ends[:1], self._low, self._high, self._ends[1:]))
        order = np.lexsort((values, stamps))
        stamps, values = stamps[order], values[order]
        # one point per sample (a bin's min may be its max, or the first sample); samples
        # that share a stamp but differ in value are all kept
        keep = np.ones(stamps.size, dtype=bool)
        keep[1:] = (stamps[1:] != stamps[:-1]) | (values[1:] != values[:-1])
        return stamps[keep], values[keep]


@dataclass
class OutputSummary:
    """What the end of a run keeps of one output: its figures so far and its plot envelope."""

    figures: SignalFiguresAccumulator
    envelope: MinMaxEnvelope
    first_stamp_ns: int | None = None

    def update(self, stamps_ns: np.ndarray, values: np.ndarray) -> None:
        if not len(values):
            return
        self.figures.update(values)     # refuses non-finite values before anything changes
        self.envelope.update(stamps_ns, values)
        if self.first_stamp_ns is None:
            self.first_stamp_ns = int(stamps_ns[0])

    @property
    def sample_count(self) -> int:
        return self.figures.sample_count


@dataclass(frozen=True)
class RideSummary:
    """The end-of-run figures (``run_figures`` keys) and plot series of a ride."""

    figures: dict[str, dict]
    #: label -> (time s from the first seat sample, values): the plot envelope
    plot_series: dict[str, tuple[np.ndarray, np.ndarray]]
    sample_counts: dict[str, int]


def summarise_blocks(blocks: Iterable[tuple[str, np.ndarray, np.ndarray]],
                     sample_rate_hz: float, labels: Iterable[str] = tuple(RIDE_OUTPUTS),
                     max_bins: int = PLOT_BINS) -> RideSummary:
    """Figures and plot envelopes of ``(label, stamps_ns, values)`` blocks, in each label's
    order (labels may interleave). Outputs with fewer than 2 samples get no figures.
    """
    outputs = {label: OutputSummary(SignalFiguresAccumulator(sample_rate_hz, 'Wk'),
                                    MinMaxEnvelope(max_bins)) for label in labels}
    for label, stamps, values in blocks:
        outputs[label].update(stamps, values)
    counts = {label: out.sample_count for label, out in outputs.items()}
    if min(counts.values(), default=0) < 2:     # too little to report (an incomplete run)
        return RideSummary({}, {}, counts)
    origin = next(iter(outputs.values())).first_stamp_ns
    plot = {}
    for label, out in outputs.items():
        stamps, values = out.envelope.series()
        plot[label] = ((stamps - origin) * 1e-9, values)
    return RideSummary({label: out.figures.figures().to_dict() for label, out in outputs.items()},
                       plot, counts)


def bag_blocks(bag: str | Path, outputs: dict[str, str] = RIDE_OUTPUTS,
               ) -> Iterator[tuple[str, np.ndarray, np.ndarray]]:
    """``(label, stamps_ns, values)`` of the outputs' vertical accelerations in ``bag``."""
    label_of = {topic: label for label, topic in outputs.items()}
    block: SeriesBlock
    for block in iter_series_blocks(bag, list(label_of), 'linear_acceleration.z',
                                    msgtype=IMU_TYPE):
        yield label_of[block.topic], block.stamps_ns, block.values


def array_blocks(series: dict[str, tuple[np.ndarray, np.ndarray]], block: int = 8192,
                 ) -> Iterator[tuple[str, np.ndarray, np.ndarray]]:
    """``(label, stamps_ns, values)`` blocks of whole arrays already in memory."""
    for label, (stamps, values) in series.items():
        for start in range(0, len(values), block):
            yield label, stamps[start:start + block], values[start:start + block]


class BagCollector:
    """The seat and head accelerations of a recorded run, read from its bag when asked.

    Stands where :class:`afv_ride.graph.Collector` stands for a run without a bag;
    :meth:`blocks` streams them (what :func:`summarise_ride` uses), :meth:`series` reads
    one whole (short runs, tests).
    """

    def __init__(self, bag_path: str | Path, outputs: dict[str, str] = RIDE_OUTPUTS) -> None:
        self.bag_path = Path(bag_path)
        self.outputs = dict(outputs)

    def blocks(self) -> Iterator[tuple[str, np.ndarray, np.ndarray]]:
        return bag_blocks(self.bag_path, self.outputs)

    def series(self, where: str) -> tuple[np.ndarray, np.ndarray]:
        from afv_data.bags import read_series
        return read_series(self.bag_path, self.outputs[where], 'linear_acceleration.z',
                           msgtype=IMU_TYPE, stamps_ns=True)

    def sample_count(self, where: str) -> int:
        """Messages of ``where`` in the bag (from its summary, nothing decoded)."""
        from afv_data.bags import bag_info
        topic = bag_info(self.bag_path).topics.get(self.outputs[where])
        return 0 if topic is None else topic.message_count


def summarise_ride(collector: SeriesSource, sample_rate_hz: float,
                   max_bins: int = PLOT_BINS) -> RideSummary:
    """:class:`RideSummary` of a ride's collector: a :class:`BagCollector` is read block by
    block; any other (a run without a bag) gives ``series(label) -> (stamps_ns, values)``.
    """
    if isinstance(collector, BagCollector):
        blocks = collector.blocks()
    else:
        blocks = array_blocks({label: collector.series(label) for label in RIDE_OUTPUTS})
    return summarise_blocks(blocks, sample_rate_hz, max_bins=max_bins)


def plot_ride(path: str | Path, plot_series: dict[str, tuple[np.ndarray, np.ndarray]],
              title: str) -> None:
    """PNG of seat and head vertical acceleration vs time, from their envelopes."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 5.5))
    axes = fig.subplots(len(plot_series), 1, sharex=True, squeeze=False)
    for ax, (label, (time_s, values)) in zip(axes[:, 0], plot_series.items(), strict=True):
        ax.plot(time_s, values, lw=0.8)
        ax.set_ylabel(f'{label} accel. (m/s²)')
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel('time (s)')
    axes[0, 0].set_title(title)
    fig.tight_layout()
    with user_path(path, 'write the plot'):
        fig.savefig(path, dpi=110)
