"""The Dask workers of a campaign: the same packages as here, and said when one is lost.

:func:`check_worker_packages` asks every worker, before any case is sent, which versions
of the packages a case's numbers depend on it can import (the project's own, numpy, scipy,
pyarrow, Dask's, Python), and refuses in one line naming the first worker and package that
differ. Dask's own :meth:`distributed.Client.get_versions` only *warns* on a mismatch and
does not look at the project at all: a worker without it would fail each task on unpickling
its case. :func:`reporting_lost_workers` prints a line on stderr for each worker the scheduler
removes unexpectedly (its tasks go to the others: the campaign goes on).
"""
from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator
from typing import TYPE_CHECKING, TextIO

from .spec import CampaignError

if TYPE_CHECKING:
    from distributed import Client

#: What a case's rows depend on (import names; the distribution is the same with '-').
PACKAGES = ('afv_interfaces', 'afv_dynamics', 'afv_terrain', 'afv_seat_opt', 'afv_mobility',
            'numpy', 'scipy', 'pyarrow', 'dask', 'distributed', 'cloudpickle')


def _probe():
    """The function the workers run: nested, so cloudpickle sends it by value (a worker
    without the project can still run it: it imports nothing of ours).
    """
    def package_versions(names):
        import importlib.metadata
        import importlib.util
        import platform

        found = {'python': platform.python_version()}
        for name in names:
            try:
                importable = importlib.util.find_spec(name) is not None
            except (ImportError, ValueError):
                importable = False
            if not importable:
                found[name] = 'not importable'
                continue
            try:
                found[name] = importlib.metadata.version(name.replace('_', '-'))
            except importlib.metadata.PackageNotFoundError:
                found[name] = 'no version'
        return found

    return package_versions


def package_versions() -> dict[str, str]:
    """This process's versions of :data:`PACKAGES` (and Python)."""
    return _probe()(PACKAGES)


def check_worker_packages(client: Client, address: str) -> int:
    """Refuse (:class:`CampaignError`, one line) a worker whose packages differ from ours;
    the number of workers checked.
    """
    here = package_versions()
    answers = client.run(_probe(), PACKAGES, on_error='return')
    for worker in sorted(answers):
        theirs = answers[worker]
        if isinstance(theirs, BaseException):
            raise CampaignError(f'--scheduler {address}: worker {worker} cannot report its '
                                f'packages ({type(theirs).__name__}: {theirs}); install '
                                "requirements.txt and the project's packages there")
        differ = [name for name in here if theirs.get(name) != here[name]]
        if differ:
            name = differ[0]
            more = f' (and {len(differ) - 1} more)' if len(differ) > 1 else ''
            raise CampaignError(
                f'--scheduler {address}: worker {worker} has {name} {theirs.get(name)}, '
                f'this machine {here[name]}{more}; nothing was run: install the same '
                "requirements.txt and the project's packages (scripts/setup.sh) there")
    return len(answers)


@contextlib.contextmanager
def reporting_lost_workers(client: Client, stream: TextIO | None = None) -> Iterator[None]:
    """While in the block, a line on ``stream`` (stderr) for each worker lost unexpectedly.

    Unsubscribed on leaving, before the client closes (else the scheduler's last event,
    the client's own removal, meets a closed comm and logs a traceback).
    """
    def on_event(event) -> None:
        _, message = event
        if (isinstance(message, dict) and message.get('action') == 'remove-worker'
                and not message.get('expected')):
            tasks = len(message.get('processing-tasks') or ())
            print(f"afv-ride sweep: lost worker {message.get('worker')} "
                  f'({tasks} batch(es) in progress there run again on the others)',
                  file=stream or sys.stderr, flush=True)

    client.subscribe_topic('all', on_event)
    try:
        yield
    finally:
        client.unsubscribe_topic('all')


__all__ = ['PACKAGES', 'check_worker_packages', 'package_versions', 'reporting_lost_workers']
