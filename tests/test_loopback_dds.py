"""DDS stays on the loopback: no socket bound beyond it, no packet out of an interface.

The project's Fast DDS profile (``afv_interfaces/fastdds_loopback.xml``, applied by
``afv_interfaces.executables.localhost_only``) must leave every UDP/TCP socket of a running
graph bound to 127.0.0.1 (the kernel's socket table, /proc/PID/net/*, matched with the
process's socket inodes), and a graph run inside a network namespace of its own, beside a
dummy interface with a TEST-NET address, must not move that interface's transmit
counters. The control run (a user's own profile and ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``,
the documented way to a networked graph) shows that the counters do see DDS traffic.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from afv_interfaces.executables import dds_is_loopback, loopback_profile, uses_loopback_profile
from afv_interfaces.testing import (
    LoggedProcess,
    bound_sockets,
    executor_with,
    ros_context,
    spin_until,
)

pytestmark = pytest.mark.ros

VENV_BIN = Path(sys.executable).parent


def _env(**extra) -> dict[str, str]:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1',
               MPLBACKEND='Agg')
    env.pop('FASTRTPS_DEFAULT_PROFILES_FILE', None)        # as on a fresh shell
    env.update(extra)
    return env


def test_ride_graph_and_a_node_bind_only_the_loopback(tmp_path):
    """``afv-ride ride`` streaming, a node in its own process and this test's context."""
    ride = LoggedProcess([VENV_BIN / 'afv-ride', 'ride', '--realtime', '--duration-s', '30',
                          '--verbose', '--no-record'], env=_env())
    node = LoggedProcess([VENV_BIN / 'seat_optimiser_node'], env=_env())
    with ride, node, ros_context() as ctx:
        import rclpy
        probe = rclpy.create_node('loopback_probe', context=ctx)
        with executor_with(ctx, probe) as ex:
            # the optimiser seen from here: discovery across processes works on the profile
            seen = spin_until(ex, lambda: 'seat_optimiser' in {
                n for n, _ in probe.get_node_names_and_namespaces()}, timeout=90.0)
            assert seen, node.text
            assert ride.wait_for_line(r'\[terrain\]: streaming', timeout=90.0), ride.text
            sockets = {'afv-ride ride': bound_sockets(ride.pid),
                       'seat_optimiser_node': bound_sockets(node.pid),
                       'test process': bound_sockets(os.getpid())}
        for proc in (ride, node):
            proc.signal(signal.SIGINT)
        assert ride.wait(timeout=60.0) == 130, ride.text
        assert node.wait(timeout=60.0) == 0, node.text
    for who, found in sockets.items():
        assert any(s.protocol.startswith('udp') for s in found), (who, found)  # DDS is there
        outside = [s for s in found if not s.loopback]
        assert not outside, f'{who} holds sockets beyond the loopback: {outside}'


def test_environment_keeps_a_users_own_profile(monkeypatch, tmp_path):
    from afv_interfaces.executables import localhost_only
    own = tmp_path / 'networked.xml'
    own.write_text('<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"/>')
    monkeypatch.setenv('FASTRTPS_DEFAULT_PROFILES_FILE', str(own))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET')
    localhost_only()
    assert os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(own)
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
    assert not dds_is_loopback()
    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE')          # own profile, no range:
    localhost_only()
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    monkeypatch.delenv('FASTRTPS_DEFAULT_PROFILES_FILE')         # nothing set: ours
    monkeypatch.setenv('ROS_LOCALHOST_ONLY', '1')
    localhost_only()
    assert uses_loopback_profile() and dds_is_loopback()
    assert os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] == loopback_profile()
    # rmw's LOCALHOST mode would add its own 0.0.0.0 locator over the profile
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT'
    assert 'ROS_LOCALHOST_ONLY' not in os.environ


# --- interface counters in a network namespace ---------------------------------------------
NAMESPACE_RUN = r'''
set -eu
ip link set lo up
# d0: a dummy interface, or one end of a veth pair where the dummy module is missing
# (IPv6 off on it: the kernel's own autoconfiguration, DAD and MLD, would transmit)
if ip link add d0 type dummy 2>/dev/null; then
    echo 1 > /proc/sys/net/ipv6/conf/d0/disable_ipv6
else
    ip link add d0 type veth peer name d0peer
    echo 1 > /proc/sys/net/ipv6/conf/d0/disable_ipv6
    echo 1 > /proc/sys/net/ipv6/conf/d0peer/disable_ipv6
    ip link set d0peer up
fi
ip addr add 192.0.2.1/24 dev d0
ip link set d0 up
counters() {   # transmit counters of this namespace (/sys shows the host's)
    awk -F'[: ]+' '/^ *d0:/ {d0b = $11; d0p = $12} /^ *lo:/ {lop = $12}
        END {printf "{\"d0_bytes\": %d, \"d0_packets\": %d, \"lo_packets\": %d}", d0b, d0p, lop}' \
        /proc/net/dev
}
before=$(counters)
"$BIN/seat_optimiser_node" 2>"$OUT/optimiser.err" &
optimiser=$!
deadline=$((SECONDS + 120))     # the optimiser up (its log line) before the ride starts
until grep -q 'ready:' "$OUT/optimiser.err"; do
    [ $SECONDS -lt $deadline ] && kill -0 $optimiser || { echo "optimiser not ready"; exit 3; }
    sleep 0.05
done
ride=0
"$BIN/afv-ride" ride --duration-s 1 --no-record >"$OUT/ride.out" 2>"$OUT/ride.err" || ride=$?
kill -INT $optimiser
optimiser_status=0
wait $optimiser || optimiser_status=$?
after=$(counters)
echo "{\"before\": $before, \"after\": $after, \"ride\": $ride,"\
     "\"optimiser\": $optimiser_status}"
'''


def _namespace_run(tmp_path: Path, env: dict[str, str]) -> dict:
    if shutil.which('unshare') is None or shutil.which('ip') is None:
        pytest.skip('unshare or ip (iproute2) not installed')
    probe = subprocess.run(['unshare', '-n', 'bash', '-c', 'ip link add d0 type dummy || '
                            'ip link add d0 type veth peer name d0peer'],
                           capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip('cannot make a network namespace with a dummy or veth interface here '
                    f'(needs root): {probe.stderr.strip()}')
    out = tmp_path / 'out'
    out.mkdir()
    run = subprocess.run(['unshare', '-n', 'bash', '-c', NAMESPACE_RUN], capture_output=True,
                         text=True, timeout=240, env=dict(env, BIN=str(VENV_BIN), OUT=str(out)))
    logs = '\n'.join(f'--- {p.name}\n{p.read_text()}' for p in sorted(out.iterdir()))
    assert run.returncode == 0, f'{run.stdout}\n{run.stderr}\n{logs}'
    result = json.loads(run.stdout.strip().splitlines()[-1])
    assert result['ride'] == 0 and result['optimiser'] == 0, (result, logs)
    return result


def test_no_packet_leaves_the_network_interface(tmp_path):
    result = _namespace_run(tmp_path, _env())
    before, after = result['before'], result['after']
    assert after['lo_packets'] > before['lo_packets'], result       # DDS talked on lo
    assert (after['d0_packets'], after['d0_bytes']) == (before['d0_packets'],
                                                        before['d0_bytes']), result


def test_control_a_networked_graph_does_move_the_counters(tmp_path):
    """The same run with a user's own (empty) profile and SUBNET: DDS multicast goes out
    of d0, so the counters would have seen a leak (into a namespace of its own: the
    dummy interface drops what it sends, nothing reaches a network).
    """
    own = tmp_path / 'networked.xml'
    own.write_text('<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"/>')
    result = _namespace_run(tmp_path, _env(FASTRTPS_DEFAULT_PROFILES_FILE=str(own),
                                           ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET'))
    assert result['after']['d0_packets'] > result['before']['d0_packets'], result
