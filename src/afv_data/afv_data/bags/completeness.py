"""Whether a bag holds all the data it was meant to: its ``completeness`` mark (no rclpy).

A writer that knows how many messages a bag should hold (``afv-ride daq import``)
keeps three custom-data keys in ``metadata.yaml``:

* ``completeness``: :data:`COMPLETE`; :data:`INTERRUPTED` (stopped by SIGINT/SIGTERM,
  closed cleanly, ``interrupted_by`` names the signal); or :data:`UNFINISHED`, the
  value while writing, so a bag whose writer was killed and then repaired with
  ``afv-ride daq recover`` still says it is not whole;
* ``samples_written`` and ``samples_expected``: messages on the bag's ``topic``.

The ride recorder (``recorder_node``, the composed graph's) keeps the same keys for the
terrain's runs (:mod:`afv_ride.nodes.run_tally`): ``complete``, ``interrupted``, ``unfinished``
while writing, and :data:`INCOMPLETE` for a run that ended with wheel inputs missing (a
real-time run the machine could not keep up with); ``topic`` is the wheel inputs'.

Bags without the key (``ros2 bag record``, older recorder bags and imports) make no
claim and count as complete. :func:`require_complete` is the check every reader
of recordings (replay, compare, ``ride --compare-with``) makes before using one.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ruamel.yaml import YAML, YAMLError

from afv_data.bags.errors import BagError

if TYPE_CHECKING:  # the readers check marks without loading the writer's type store
    from afv_data.bags.writer import BagWriter

COMPLETENESS_KEY = 'completeness'
COMPLETE = 'complete'
INTERRUPTED = 'interrupted'
UNFINISHED = 'unfinished'
INCOMPLETE = 'incomplete'


class BagIncompleteError(BagError):
    """The bag is marked as holding only part of its data (and partial data was not accepted)."""


@dataclass(frozen=True)
class Completeness:
    """What a bag's metadata says about its completeness."""

    path: Path
    state: str | None               # None: the bag makes no claim
    samples_written: int | None
    samples_expected: int | None
    interrupted_by: str | None = None
    kind: str = 'recording'         # 'import' for afv-ride daq import bags

    @property
    def complete(self) -> bool:
        return self.state in (None, COMPLETE)

    def describe(self) -> str:
        """E.g. ``bag B is an interrupted import (3013 of 23500 samples, SIGINT)``."""
        written = '?' if self.samples_written is None else self.samples_written
        expected = '?' if self.samples_expected is None else self.samples_expected
        counts = f'{written} of {expected} samples'
        if self.state == INTERRUPTED:
            by = f', stopped by {self.interrupted_by}' if self.interrupted_by else ''
            return f'bag {self.path} is an interrupted {self.kind} ({counts}{by})'
        if self.state == UNFINISHED:
            return (f'bag {self.path} is an unfinished {self.kind} (its writer stopped before '
                    f'the end; {counts})')
        if self.state == INCOMPLETE:
            return (f'bag {self.path} is an incomplete {self.kind} (samples were lost on the '
                    f'way; {counts})')
        if self.state == COMPLETE or self.state is None:
            return f'bag {self.path} is complete'
        return (f'bag {self.path} says {COMPLETENESS_KEY}: {self.state!r} ({counts}; expected '
                f'{COMPLETE!r})')


def _count(text: str | None) -> int | None:
    try:
        return int(str(text))
    except (TypeError, ValueError):
        return None


def bag_completeness(bag: str | Path) -> Completeness | None:
    """The mark of ``bag``; None if ``bag`` is not a bag directory with a ``metadata.yaml``
    (a text file, or a killed bag that the readers refuse and ``daq recover`` repairs).
    """
    path = Path(bag)
    meta = path / 'metadata.yaml'
    if not meta.is_file():
        return None
    try:
        info = YAML(typ='safe').load(meta.read_text('utf8'))['rosbag2_bagfile_information']
        custom = {str(k): str(v) for k, v in (info.get('custom_data') or {}).items()}
    except (YAMLError, KeyError, TypeError, AttributeError, OSError, UnicodeDecodeError) as exc:
        raise BagError(f'bag {path}: metadata.yaml is not rosbag2 metadata: {exc}') from None
    state = custom.get(COMPLETENESS_KEY) or None
    kind = 'import' if custom.get('importer') else 'recording'
    written = _count(custom.get('samples_written'))
    if state is not None and written is None:     # e.g. unfinished: count what the bag holds
        topic = custom.get('topic')
        counts = {}
        for entry in info.get('topics_with_message_count') or []:
            try:
                counts[entry['topic_metadata']['name']] = int(entry['message_count'])
            except (KeyError, TypeError, ValueError):
                continue
        written = counts.get(topic) if topic else sum(counts.values())
    return Completeness(path, state, written, _count(custom.get('samples_expected')),
                        custom.get('interrupted_by') or None, kind)


def require_complete(bag: str | Path, accept_partial: bool = False, *,
                     override: str = 'pass --accept-partial') -> Completeness | None:
    """Refuse ``bag`` if it is marked as partial, unless ``accept_partial``.

    Returns the mark (None for a path that is not a readable bag directory: the caller's
    reader reports that). Raises :class:`BagIncompleteError`, e.g. ``bag B is an
    interrupted import (3013 of 23500 samples, stopped by SIGINT); pass --accept-partial
    to use it anyway`` (``override``: how the caller's user says so, e.g. a parameter).
    """
    mark = bag_completeness(bag)
    if mark is not None and not mark.complete and not accept_partial:
        raise BagIncompleteError(f'{mark.describe()}; {override} to use it anyway')
    return mark


def mark_complete(writer: BagWriter, samples_written: int) -> None:
    """Mark the open :class:`~afv_data.bags.writer.BagWriter` as holding everything."""
    writer.set_custom_data('samples_written', str(int(samples_written)))
    writer.set_custom_data(COMPLETENESS_KEY, COMPLETE)


def mark_interrupted(writer: BagWriter, samples_written: int, interrupted_by: str) -> None:
    """Mark the open writer as stopped early, with the messages it really holds."""
    writer.set_custom_data('samples_written', str(int(samples_written)))
    writer.set_custom_data('interrupted_by', str(interrupted_by))
    writer.set_custom_data(COMPLETENESS_KEY, INTERRUPTED)
