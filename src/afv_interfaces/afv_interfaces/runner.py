"""One ``main()`` shape for every node of the project (Jazzy style).

DDS stays on the loopback (:func:`afv_interfaces.executables.localhost_only`, before rclpy
starts). Stop signals: rclpy's own handlers are not installed (they shut the context down
from the signal, under a callback that may be publishing); SIGINT and SIGTERM only ask the
spin loop to stop, and the node is cleaned up with its context valid
(:mod:`afv_interfaces.executables`): :func:`spin_node`, which ``afv-ride daq replay`` uses
too. A node that cannot start (a refused parameter, a bad
file, a malformed ROS argument: an :class:`~afv_interfaces.errors.InputError` or rclpy's
refusal of a parameter) prints one line naming the reason and exits 2. Any other exception
(out of the node's construction, a callback or its clean-up) is a bug: one line naming it and
the file that holds its traceback (:func:`afv_interfaces.errors.internal_error`), exit 1.

Start parameters: every node the runner starts declares ``strict_parameters``, and the
start parameters of its command line and parameter files that it does not take (a typo,
another node's key in a section for this node, a key of no node of the graph in a ``/**``
section, a ``/**`` key of the wrong type for the node it belongs to) are logged as
warnings, one per key with the nearest known name, or refused with ``strict_parameters``
(one line, exit 2) before the node is built: :mod:`afv_interfaces.start_parameters`.
"""
from __future__ import annotations

import argparse
import contextlib
import re
import sys
import time
from collections.abc import Callable

import rclpy
from rclpy.duration import Duration
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from afv_interfaces.errors import InputError, internal_error
from afv_interfaces.executables import StopRequest, localhost_only, signal_name, stop_signals
from afv_interfaces.ros_parameters import declare, declared_types
from afv_interfaces.start_parameters import (
    StartParameterError,
    StartParameterSettings,
    findings,
    given_parameters,
)

__all__ = ['check_start_parameters', 'declare_start_parameters', 'events_executor',
           'localhost_only', 'node_cli', 'ros_args_error', 'run_node', 'spin_node']



def _ros_args_error_classes() -> tuple[type[RuntimeError], type[RuntimeError]]:
    """The classes of rcl's refusals of a command line, checked here at import.

    A private API, on purpose: ``rclpy.utilities.remove_ros_args`` and ``rclpy.init`` raise
    these two classes of rclpy's C extension, which no public module re-exports (Jazzy's
    ``rclpy.exceptions`` has neither), and a node must tell a malformed rule or file
    (RCLInvalidROSArgsError) from an argument rcl does not know (UnknownROSArgsError) to
    name it in one line. rclpy is pinned in requirements.txt (ros-jazzy-rclpy); should a
    release move them, every node fails at import with this message, not at a user's typo,
    and ``src/afv_interfaces/test/test_runner_errors.py`` checks the wording of both.
    """
    from rclpy.impl.implementation_singleton import rclpy_implementation
    found = tuple(getattr(rclpy_implementation, name, None)
                  for name in ('RCLInvalidROSArgsError', 'UnknownROSArgsError'))
    if not all(isinstance(cls, type) and issubclass(cls, RuntimeError) for cls in found):
        raise ImportError('afv_interfaces.runner needs rclpy_implementation.RCLInvalidROSArgsError '
                          'and UnknownROSArgsError (RuntimeError subclasses), as in the rclpy '
                          'pinned in requirements.txt; the installed rclpy lacks them')
    return found


#: rcl's refusals of a command line: a malformed rule or file (RCLInvalidROSArgsError), an
#: argument it does not know after --ros-args (UnknownROSArgsError).
ROS_ARGS_ERRORS = _ros_args_error_classes()
UNKNOWN_ROS_ARGS = ROS_ARGS_ERRORS[1]

_HINTS = {
    'parameter override rule': "expected -p NAME:=VALUE with a YAML value, e.g. "
                               "-p mode:=realtime, -p topics:=['/a','/b']",
    'params file': 'expected --params-file FILE.yaml, a readable ROS parameter file',
    'remap rule': 'expected -r FROM:=TO',
    'log level': 'expected --log-level debug|info|warn|error|fatal',
}


def ros_args_error(prog: str, exc: Exception) -> str:
    """The message of rcl for a refused ROS argument, as one line naming the argument.

    rcl's text is parsed (it has no structured form); what does not match is shown as it
    is, after 'bad ROS arguments:'.
    """
    if isinstance(exc, UNKNOWN_ROS_ARGS):
        unknown = ' '.join(re.findall(r"'([^']*)'", str(exc))) or str(exc)
        return (f'{prog}: error: unknown ROS argument(s) after --ros-args: {unknown}; '
                'expected -p NAME:=VALUE, --params-file FILE, -r FROM:=TO, --log-level LEVEL')
    text = re.sub(r',? at /\S+:\d+', '', str(exc)).strip()
    text = text.removeprefix('Failed to parse ROS arguments: ')
    found = re.match(r"Couldn't parse (?P<what>[^:']+): '(?P<arg>.*)'\.(?: Error: (?P<why>.*))?$",
                     text)
    if found is None:
        return f'{prog}: error: bad ROS arguments: {text}'
    what, why = found['what'], (found['why'] or '').strip()
    reason = '' if why in ('', 'error not set') else f' ({why})'
    hint = _HINTS.get(what, 'see the ROS 2 command-line arguments')
    return (f"{prog}: error: bad ROS argument '{found['arg']}': cannot parse the {what}"
            f'{reason}; {hint}')


def node_cli(args: list[str] | None, description: str | None, prog: str) -> list[str]:
    """Command line of a node executable: ``--help`` explains it, ROS args pass through.

    Returns the argv to hand to ``rclpy.init`` (and keeps DDS on the loopback). A malformed
    ROS argument ends the program with one line on stderr and status 2.
    """
    from rclpy.utilities import remove_ros_args
    localhost_only()
    argv = list(sys.argv if args is None else args)
    parser = argparse.ArgumentParser(
        prog=prog, description=description, formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='Parameters are set the ROS way: --ros-args -p NAME:=VALUE [-p ...] or '
               '--params-file FILE.yaml. DDS discovery stays on the loopback.')
    try:
        own = remove_ros_args(args=argv)[1:]
    except ROS_ARGS_ERRORS as exc:
        print(ros_args_error(prog, exc), file=sys.stderr)
        raise SystemExit(2) from None
    parser.parse_args(own)
    return argv


def events_executor() -> Executor:
    """The EventsExecutor of rclpy, the executor of the graph's executables: several times the
    message rate of the SingleThreadedExecutor (a 1 kHz timer: ~40 us of CPU per tick against
    ~500 us, measured on the project's 2-core machine); across processes the slowest consumer
    sets the fast-mode pace. Deferred import: only executables need rclpy.experimental.
    """
    from rclpy.experimental import EventsExecutor
    # It calls faulthandler.enable(), which needs a real stderr file (not so under capture).
    saved = sys.stderr
    try:
        sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):
        sys.stderr = sys.__stderr__
    try:
        return EventsExecutor()
    finally:
        sys.stderr = saved


def run_node(factory: Callable[[], Node], args: list[str] | None = None,
             executor: Callable[[], Executor] = SingleThreadedExecutor,
             until: Callable[[Node], bool] | None = None, linger_s: float = 0.0,
             exit_code: Callable[[Node], int] | None = None) -> int:
    """A node executable's main: its command line, then :func:`spin_node` with the start
    parameters checked (``strict_parameters``) before the node is built.

    A stop signal is a normal end (0), however many arrive and whenever; while the command
    line is read (set-up) the first one ends the program
    (:func:`~afv_interfaces.executables.entry`).
    """
    prog = getattr(factory, 'executable', factory.__name__)
    with stop_signals():                 # a signal while the command line is read: set-up
        args = node_cli(args, getattr(sys.modules.get(factory.__module__), '__doc__', None),
                        prog)

        def build() -> Node:
            checked = check_start_parameters(prog, args)     # before the node does anything
            node = factory()
            try:
                declare_start_parameters(node, args, checked)
            except BaseException:        # refused: the node goes as in a clean-up
                for step in (getattr(node, 'close', None), node.destroy_node):
                    if callable(step):
                        with contextlib.suppress(Exception):   # the refusal is the news
                            step()
                raise
            return node
        return spin_node(build, prog, args, executor=executor, until=until,
                         linger_s=linger_s, exit_code=exit_code)


def spin_node(factory: Callable[[], Node], prog: str, args: list[str] | None = None, *,
              executor: Callable[[], Executor] = SingleThreadedExecutor,
              until: Callable[[Node], bool] | None = None, linger_s: float = 0.0,
              exit_code: Callable[[Node], int] | None = None,
              on_stop: Callable[[Node], None] | None = None) -> int:
    """Init rclpy (DDS on the loopback, rclpy's signal handlers not installed), build the
    node, spin it until SIGINT/SIGTERM (or ``until(node)``), clean up; returns the status.

    From the start of the call a signal is only recorded (a
    :class:`~afv_interfaces.executables.StopRequest`): the loop stops between two
    callbacks, so that no signal lands between a publish and what the callback does next.
    A node that cannot start (a parameter refused at declaration, a bad file: an
    InputError) prints one line ``PROG: error: reason`` and returns 2, without a traceback;
    any other exception is a bug: one line naming it and its traceback file, status 1.
    After ``until`` is met the node keeps spinning until every subscriber matched to its
    publishers has acknowledged all it published (its last reliable messages got out), at
    most ``linger_s`` seconds; after a signal, only if ``on_stop(node)`` is given (called
    first: it stops what the node publishes). ``exit_code(node)`` gives the status of the
    run (default 0); a stop signal is a normal end (0). A node with a ``stopped_by``
    attribute is told the signal's name.
    """
    with StopRequest() as stop:
        if stop.is_set():                # stopped before rclpy started: nothing to do
            return 0
        localhost_only()
        try:
            rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        except ROS_ARGS_ERRORS as exc:
            print(ros_args_error(prog, exc), file=sys.stderr)
            return 2
        return _spin_node(factory, prog, stop, executor, until, linger_s, exit_code, on_stop)


def _spin_node(factory, prog, stop, executor, until, linger_s, exit_code, on_stop) -> int:
    context = rclpy.get_default_context()

    def running() -> bool:
        return not stop.is_set() and context.ok()

    node = None
    status = 0
    ex = None
    try:
        if not running():            # stopped while rclpy started: build nothing
            return 0
        node = factory()
        ex = executor()
        ex.add_node(node)
        _spin(ex, node, running, lambda: until is not None and until(node), linger_s)
        if stop.is_set():
            if hasattr(node, 'stopped_by'):
                node.stopped_by = signal_name(stop.signal_number)    # e.g. a bag's mark
            if on_stop is not None:
                on_stop(node)
                _linger(ex, node, context.ok, linger_s)
        if exit_code is not None:
            status = exit_code(node)
    except ExternalShutdownException:
        pass
    except (ParameterException, InvalidParameterValueException, InvalidParameterTypeException,
            InputError) as exc:
        # a start parameter refused by rclpy or a spec, or an input the node checked
        print(f'{prog}: error: {parameter_error_text(exc)}', file=sys.stderr)
        status = 2
    except Exception as exc:
        # RCLError and the like once the context is gone (shut down from outside the
        # process's loop): part of a normal end. With the context valid, a bug.
        if context.ok():
            print(internal_error(prog, exc), file=sys.stderr)
            status = 1
    finally:
        status = _clean_up(node, ex, context, prog, status)
    return status


def _spin(ex: Executor, node: Node, running: Callable[[], bool],
          finished: Callable[[], bool], linger_s: float) -> None:
    """Spin while ``running()`` until ``finished()``, then linger (:func:`_linger`)."""
    while running() and not finished():
        ex.spin_once(timeout_sec=0.1)
    if running():
        _linger(ex, node, running, linger_s)


def _linger(ex: Executor, node: Node, running: Callable[[], bool], linger_s: float) -> None:
    """Spin while ``running()`` until every subscriber matched to the node's publishers has
    acknowledged all they published (the evidence that the last reliable messages got out:
    the node may then go), at most ``linger_s`` s (steady clock: a reader that never
    acknowledges does not hold the process).
    """
    end = time.monotonic() + linger_s
    while running() and time.monotonic() < end and not _all_acked(node):
        ex.spin_once(timeout_sec=0.05)


def _all_acked(node: Node) -> bool:
    no_wait = Duration(seconds=0)
    return all(publisher.wait_for_all_acked(no_wait) for publisher in node.publishers)


def parameter_error_text(exc: Exception) -> str:
    """The refusal of a start parameter by rclpy as 'NAME: reason' (others as they are).

    rclpy words it "Invalid parameter value (V) for parameter. Reason: R: NAME"; the reason
    of a spec's check already names the parameter first.
    """
    text, _, name = str(exc).rpartition(': ')    # ParameterException: 'message: name'
    if not isinstance(exc, ParameterException) or not text:
        return str(exc)
    if isinstance(exc, InvalidParameterValueException):
        text = text.partition('Reason: ')[2] or text
    found = re.match(r"Trying to set parameter '[^']*' to '(?P<value>.*)' of type "
                     r"'(?P<given>\w+)', expecting type '(?:Type\.)?(?P<expected>\w+)'$", text)
    if isinstance(exc, InvalidParameterTypeException) and found:
        hints = {('DOUBLE', 'INTEGER'): f"; write {found['value']}.0 for a double",
                 ('STRING', found['given']): '; quote it for a text'}
        text = (f"expected a {found['expected']} value, got '{found['value']}' "
                f"({found['given']}){hints.get((found['expected'], found['given']), '')}")
    return text if text.startswith(f'{name}:') else f'{name}: {text}'


def check_start_parameters(prog: str, argv: list[str]) -> list[str] | None:
    """Check the start parameters of executable ``prog`` in ``argv`` before its node is built.

    The node's own parameters are those of the contract's table (its declarations, kept
    current by ``tests/test_parameter_table.py``), so a refusal comes before the node has
    done anything (created a bag, opened a port). A probe node of the same name gives the
    full name after remapping (``-r __ns:=/vehicle_1``) and reads ``strict_parameters``.
    Returns the findings, each logged once as a warning under the node's name; under
    ``strict_parameters`` raises :class:`StartParameterError` naming them all in one line.
    None: ``prog`` is in no table (checked on the node itself once built).
    """
    from afv_interfaces.parameter_table import EXECUTABLES, PARAMETERS
    name = EXECUTABLES.get(prog)
    if name is None:
        return None
    probe = rclpy.create_node(name)
    try:
        strict = declare(probe, StartParameterSettings).strict_parameters
        return _report(probe, argv, PARAMETERS[name], strict)
    finally:
        probe.destroy_node()


def declare_start_parameters(node: Node, argv: list[str], checked: list[str] | None) -> None:
    """Declare ``strict_parameters`` on ``node`` (from its spec); if its start parameters
    were not checked before it was built (``checked`` None), check them now, against what
    it declares.
    """
    strict = declare(node, StartParameterSettings).strict_parameters
    if checked is None:
        _report(node, argv, declared_types(node), strict)


def _report(node: Node, argv: list[str], own: dict[str, str], strict: bool) -> list[str]:
    """The findings about ``argv`` for ``node`` (declaring ``own``): logged, or raised."""
    from afv_interfaces.names import NODE_NAMES
    from afv_interfaces.parameter_table import PARAMETERS
    given, notes = given_parameters(argv, node.get_fully_qualified_name(),
                                    [*NODE_NAMES, *PARAMETERS])
    found = notes + findings(given, own, PARAMETERS, node.get_name())
    if found and strict:
        raise StartParameterError('; '.join(found) + ' (strict_parameters is set: start '
                                  'parameters that no node takes are refused)')
    for text in found:
        node.get_logger().warning(f'{text}; ignored')
    return found


def _clean_up(node, ex, context, prog: str, status: int) -> int:
    """Executor, node and context, in that order; errors of a context already shut down
    from outside are part of a normal end. Returns ``status``, or 1 after reporting the
    first error of a clean-up with the context valid (a bug).
    """
    steps = []
    if ex is not None:
        steps.append(ex.shutdown)
    if node is not None:
        close = getattr(node, 'close', None)
        if callable(close):
            steps.append(close)
        steps.append(node.destroy_node)
    error = None
    for step in steps:
        try:
            step()
        except Exception as exc:
            if context.ok() and error is None:
                error = exc
    rclpy.try_shutdown()
    if error is None:
        return status
    print(internal_error(prog, error), file=sys.stderr)
    return 1
