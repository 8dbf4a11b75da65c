"""Where a numeric field lies in a message's CDR bytes, from the type store's definition.

The end-of-run figures read one field (e.g. ``linear_acceleration.z``) and the header
stamp of every Imu message of a ride; rosbags' ``deserialize_cdr`` builds the whole
message for that (~5 µs each, most of the read-back of a long ride). The field's place
follows from the message definition and CDR's rules (each primitive aligned to its size,
counted from the end of the 4-byte encapsulation header; a string is a uint32 length,
NUL included, then its bytes), so :func:`field_layout` derives it from
``Typestore.fielddefs`` (public API), and :func:`gather` reads it from a block of
messages with numpy:

* a field before any variable-length member: a fixed offset;
* a field after exactly one string (``header.frame_id``): the string's length is read from
  each message, and the field sits at a fixed distance from the aligned end of that
  string, provided nothing between them needs a coarser alignment than the first member
  after the string (then the padding after the string decides all of it);
* anything else (a second string or a sequence before it, big-endian data, a field
  that is not a number): no layout, and the caller deserialises.

Tests compare :func:`gather` with ``deserialize_cdr`` for every field of the message
types read this way.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys.store import Typestore

#: numpy types of the CDR primitives (little-endian)
PRIMITIVES = {'bool': '<u1', 'byte': '<u1', 'char': '<u1', 'octet': '<u1', 'int8': '<i1',
              'uint8': '<u1', 'int16': '<i2', 'uint16': '<u2', 'int32': '<i4',
              'uint32': '<u4', 'int64': '<i8', 'uint64': '<u8', 'float32': '<f4',
              'float64': '<f8'}
#: representation identifiers (big-endian u16) of little-endian plain CDR: ROS 2's, and
#: XCDR1 as Fast DDS sends it
LITTLE_ENDIAN_IDS = (0x0001, 0x0003)
_ENCAPSULATION = 4
_PART = re.compile(r'^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$')


@dataclass(frozen=True)
class FieldLayout:
    """A numeric field's place: ``offset`` bytes into the message (from its first byte)
    or, with ``string_at``, after the string whose length is at byte ``string_at``.

    After the string, the next member is aligned to ``align``; ``offset`` counts from there.
    """

    dtype: str
    offset: int
    string_at: int | None = None
    align: int = 1


class _Variable(Exception):
    """A member of variable length that is not a single string."""


def members(store: Typestore, msgtype: str, prefix: str = ''):
    """``(path, kind)`` of every member in CDR order; kind a numpy dtype, 'string', or
    'variable' (a sequence: nothing after it has a fixed place).
    """
    for name, (node, arg) in store.fielddefs[msgtype][1]:
        path = prefix + name
        yield from _member(store, path, node, arg)


def _member(store: Typestore, path: str, node: int, arg):
    if node == Nodetype.BASE:
        kind = arg[0]
        yield path, PRIMITIVES.get(kind, 'string' if kind in ('string', 'wstring') else
                                   'variable')
    elif node == Nodetype.NAME:
        yield from members(store, arg, path + '.')
    elif node == Nodetype.ARRAY:
        (sub_node, sub_arg), length = arg
        for i in range(length):
            yield from _member(store, f'{path}[{i}]', sub_node, sub_arg)
    else:                       # a sequence: its length decides everything after it
        yield path, 'variable'


def _aligned(pos: int, size: int) -> int:
    return -(-pos // size) * size


def field_layout(store: Typestore, msgtype: str, field: str) -> FieldLayout | None:
    """Where ``field`` (dotted, ``name[index]`` for array elements) lies in ``msgtype``'s
    little-endian CDR, or None if it has no fixed place (see the module docstring).
    """
    if msgtype not in store.fielddefs or not all(_PART.match(p) for p in field.split('.')):
        return None
    pos = 0                     # counted from the end of the encapsulation header
    string_at: int | None = None
    align = 1
    for path, kind in members(store, msgtype):
        if kind == 'variable' or (kind == 'string' and string_at is not None):
            return None         # everything after it has no fixed place
        if kind == 'string':
            if path == field:
                return None
            string_at = _aligned(pos, 4)
            pos, align = 0, 0   # from the string's end; the next member sets the alignment
            continue
        size = np.dtype(kind).itemsize
        if string_at is not None:
            if align == 0:
                align = size
            elif size > align:
                return None     # its padding depends on the string's length
        pos = _aligned(pos, size)
        if path == field:
            if string_at is None:
                return FieldLayout(kind, _ENCAPSULATION + pos)
            return FieldLayout(kind, pos, _ENCAPSULATION + string_at, align)
        pos += size
    return None


def gather(raws: list[bytes], layouts: list[FieldLayout]) -> list[np.ndarray] | None:
    """Each layout's field of every message of ``raws``, or None if a message is not
    little-endian CDR or too short for one of them (the caller deserialises).

    The messages are joined once; when they all have one length and their strings one
    length too (the usual block: one frame id), each field is a column of that table.
    """
    n = len(raws)
    lengths = np.fromiter(map(len, raws), dtype=np.int64, count=n)
    if n == 0 or np.any(lengths < _ENCAPSULATION):
        return None
    buffer = np.frombuffer(b''.join(raws), dtype=np.uint8)
    same = bool(np.all(lengths == lengths[0]))
    table = buffer.reshape(n, int(lengths[0])) if same else None
    starts = None if same else np.concatenate(([0], np.cumsum(lengths)[:-1]))

    def column(at: np.ndarray | int, dtype: str) -> np.ndarray:
        size = np.dtype(dtype).itemsize
        if table is not None and np.ndim(at) == 0:
            return table[:, int(at):int(at) + size].copy().view(dtype).reshape(-1)
        first = (np.arange(n) * int(lengths[0]) if table is not None else starts) + at
        return buffer[first[:, None] + np.arange(size)].copy().view(dtype).reshape(-1)

    identifier = column(0, '>u2')
    if not np.all(np.isin(identifier, LITTLE_ENDIAN_IDS)):
        return None
    out = []
    for layout in layouts:
        at: np.ndarray | int = layout.offset
        if layout.string_at is not None:
            if np.any(lengths < layout.string_at + 4):
                return None
            length = column(layout.string_at, '<u4').astype(np.int64)
            end = layout.string_at - _ENCAPSULATION + 4 + length    # from the header's end
            at = layout.offset + _ENCAPSULATION + -(-end // layout.align) * layout.align
            if np.all(at == at[0]):
                at = int(at[0])
        if np.any(at + np.dtype(layout.dtype).itemsize > lengths):
            return None
        out.append(column(at, layout.dtype))
    return out
