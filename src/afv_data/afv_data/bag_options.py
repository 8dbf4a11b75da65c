"""Bag writing choices users see (``ride --bag-compression``, the recorder's
``chunk_compression``), in a module light enough for the CLI's option parsers.
"""
import os
from datetime import UTC, datetime

#: How :class:`afv_data.bags.BagWriter` stores MCAP chunks ('none': as they are).
CHUNK_COMPRESSIONS = ('zstd', 'none')
DEFAULT_CHUNK_COMPRESSION = 'zstd'

#: Where a run's bag goes when no path is given (``ride`` without ``--record``, the
#: recorder's ``bag_path: ''``).
DEFAULT_BAG_DIR = os.path.join('bags', 'runs')


def fresh_bag_path(namespace: str = '/', now: datetime | None = None) -> str:
    """A bag directory that does not exist yet: ``bags/runs/ride_<UTC time>``, with the
    namespace (``ride_<UTC time>_vehicle_1`` for ``/vehicle_1``) so that the graphs of two
    vehicles started in the same second do not collide, and ``_2``, ``_3``, ... if taken.
    """
    stamp = (now or datetime.now(UTC)).strftime('%Y%m%dT%H%M%SZ')
    suffix = '_'.join(part for part in namespace.split('/') if part)
    base = os.path.join(DEFAULT_BAG_DIR, f'ride_{stamp}' + (f'_{suffix}' if suffix else ''))
    path, n = base, 1
    while os.path.lexists(path):
        n += 1
        path = f'{base}_{n}'
    return path
