"""What an import needs only after its first pass, loaded in a background thread meanwhile.

scipy.signal (the conditioning's filters: ~0.5 s to import with scipy 1.17, which parses its
functions' docstrings at import) and the bag writer's ROS 2 Jazzy type store are first used
once the whole file has been read and checked (pass 1: pyarrow's parser, which releases the
GIL). A fresh ``afv-ride daq import`` starts loading them at once in a second thread, so that
on a machine with a free core the wait for them overlaps the read instead of preceding it.
"""
from __future__ import annotations

import threading


def _load() -> None:
    try:
        import scipy.signal  # noqa: F401

        from afv_data.bags.writer import jazzy_typestore
        jazzy_typestore()
    except Exception:       # noqa: BLE001 - the import raises it again where it is used
        pass


def start_preload() -> threading.Thread:
    """Start loading; ``join()`` the thread before the process ends (an import that is
    refused early then still exits cleanly, not with an import half done in a thread).
    """
    thread = threading.Thread(target=_load, name='afv-daq-preload')
    thread.start()
    return thread
