"""The topic and service tables of afv_interfaces.names are docs/ARCHITECTURE.md's (both ways).

The document's tables are parsed as Markdown (| cells |) and compared field by field with
the specs: a topic or service in one and not in the other, or any difference in its type,
QoS, units, frame or publishers, fails. Also: every name is relative but /clock and
/diagnostics; every QoS key has a profile.
"""
import re
from pathlib import Path

import pytest

from afv_interfaces import names

ARCHITECTURE = Path(__file__).resolve().parents[3] / 'docs' / 'ARCHITECTURE.md'
GLOBAL_TOPICS = {'/clock', '/diagnostics'}


def markdown_table(text: str, header: str) -> list[dict[str, str]]:
    """The rows of the table whose header line starts with ``header``, as dicts by column."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header))
    columns = [c.strip() for c in lines[start].strip().strip('|').split('|')]
    assert re.fullmatch(r'\|(-+\|)+', lines[start + 1].strip()), lines[start + 1]
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith('|'):
            break
        cells = [c.strip() for c in line.strip().strip('|').split(' | ')]
        assert len(cells) == len(columns), line
        rows.append(dict(zip(columns, cells, strict=True)))
    return rows


def _code(cell: str) -> str:
    return '' if cell == '-' else cell.strip('`')


def documented_topics(text: str) -> dict[str, names.TopicSpec]:
    out = {}
    for row in markdown_table(text, '| topic | type | QoS | units | frame | publisher |'):
        name = _code(row['topic'])
        assert name not in out, f'{name} twice in the table'
        out[name] = names.TopicSpec(
            name, row['type'], row['QoS'], '' if row['units'] == '-' else row['units'],
            _code(row['frame']), tuple(p.strip() for p in row['publisher'].split(',')),
            description='')
    return out


def documented_services(text: str) -> dict[str, tuple[str, str]]:
    return {_code(row['service']): (row['type'], row['server'])
            for row in markdown_table(text, '| service | type | server |')}


def _fields(spec: names.TopicSpec) -> tuple:
    return spec.type, spec.qos, spec.units, spec.frame, spec.publishers


def test_architecture_topic_table_is_the_spec_table():
    documented = documented_topics(ARCHITECTURE.read_text())
    table = {spec.name: spec for spec in names.TOPICS}
    assert sorted(set(table) - set(documented)) == [], 'in names.TOPICS, not in ARCHITECTURE'
    assert sorted(set(documented) - set(table)) == [], 'in ARCHITECTURE, not in names.TOPICS'
    for name, spec in table.items():
        assert _fields(documented[name]) == _fields(spec), name
    assert list(documented) == list(table)      # same order: one can be read beside the other


def test_architecture_service_table_is_the_spec_table():
    documented = documented_services(ARCHITECTURE.read_text())
    assert documented == {s.name: (s.type, s.server) for s in names.SERVICES}


def test_the_check_sees_a_difference():
    text = ARCHITECTURE.read_text()
    changed = text.replace('| `dynamics/state` | sensor_msgs/msg/JointState | simulation_chain',
                           '| `dynamics/state` | sensor_msgs/msg/JointState | status', 1)
    assert changed != text
    documented = documented_topics(changed)
    assert _fields(documented['dynamics/state']) != _fields(names.topic('dynamics/state'))
    missing = text.replace('| `daq/status` |', '| `daq/state` |', 1)
    assert 'daq/status' not in documented_topics(missing)


def test_names_are_relative_but_the_global_ones():
    for spec in names.TOPICS:
        assert spec.name.startswith('/') == (spec.name in GLOBAL_TOPICS), spec.name
        assert spec.absolute == '/' + spec.name.lstrip('/')
        assert set(spec.publishers) <= set(names.NODE_NAMES)
    for service in names.SERVICES:
        assert not service.name.startswith('/') and service.server in names.NODE_NAMES
    assert names.WHEEL_INPUTS == 'terrain/wheel_inputs' and names.CLOCK == '/clock'
    assert names.topic('/terrain/wheel_inputs') is names.topic('terrain/wheel_inputs')
    with pytest.raises(KeyError, match='not a topic of the graph'):
        names.topic('/no/such/topic')


def test_node_names_have_no_node_suffix():
    assert names.NODE_NAMES == ('terrain', 'dynamics', 'recorder', 'daq_replay',
                                'seat_optimiser', 'live_view')
    assert not any(name.endswith('_node') for name in names.NODE_NAMES)


def test_a_spec_refuses_an_unknown_qos_or_publisher():
    with pytest.raises(ValueError, match='qos'):
        names.TopicSpec('a/b', 'std_msgs/msg/String', 'fast', '', '', ('terrain',), '')
    with pytest.raises(ValueError, match='publishers'):
        names.TopicSpec('a/b', 'std_msgs/msg/String', 'status', '', '', ('terrain_node',), '')


@pytest.mark.ros
def test_every_qos_key_has_its_profile():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    from afv_interfaces import qos
    assert set(qos.PROFILES) == set(names.QOS_KEYS)
    assert qos.qos_for(names.SEAT_IMU) is qos.SIMULATION_CHAIN
    assert qos.qos_for(names.topic(names.SEAT_PARAMETERS)) is qos.LATCHED
    assert qos.LATCHED.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert all(p.reliability == ReliabilityPolicy.RELIABLE for p in qos.PROFILES.values())
    assert qos.SIMULATION_CHAIN.depth == 5000 and qos.qos_for('/clock') is qos.CLOCK_QOS
