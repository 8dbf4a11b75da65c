"""The recorder's default selection (recording_scope) and the one default bag name."""
from datetime import UTC, datetime

import pytest
from afv_data.bag_options import DEFAULT_BAG_DIR, fresh_bag_path

from afv_ride.nodes.recording_scope import (
    OWN_STATUSES,
    WHOLE,
    default_scope,
    foreign_publishers,
    in_namespace,
    own_statuses,
)

V1 = '/vehicle_1'


def _no_publishers_asked():
    raise AssertionError('publishers asked for a topic decided by its name')


@pytest.mark.parametrize('name, namespace, expected', [
    ('/vehicle_1/dynamics/seat/imu', V1, True), ('/vehicle_1', V1, True),
    ('/vehicle_1/a/b/c', V1, True), ('/vehicle_10/dynamics/seat/imu', V1, False),
    ('/vehicle_2/dynamics/seat/imu', V1, False), ('/clock', V1, False),
    ('/fleet/vehicle_1/x', '/fleet', True), ('/anything', '/', True), ('/x', '/vehicle_1/', False),
])
def test_in_namespace(name, namespace, expected):
    assert in_namespace(name, namespace) is expected


def test_topics_of_the_namespace_are_recorded_without_asking_for_publishers():
    assert default_scope('/vehicle_1/terrain/wheel_inputs', V1, _no_publishers_asked) == WHOLE
    assert default_scope('/diagnostics', V1, _no_publishers_asked) == OWN_STATUSES
    assert default_scope('/rosout', V1, _no_publishers_asked) is None
    assert default_scope('/parameter_events', '/', _no_publishers_asked) is None


def test_root_namespace_records_every_topic_as_before():
    for topic in ('/vehicle_2/dynamics/seat/imu', '/clock', '/diagnostics', '/tf'):
        assert default_scope(topic, '/', _no_publishers_asked) == WHOLE


def test_a_global_topic_is_recorded_while_only_the_namespace_publishes_it():
    own, other = (V1, 'terrain'), ('/vehicle_2', 'terrain')
    assert default_scope('/clock', V1, lambda: [own]) == WHOLE
    assert default_scope('/clock', V1, lambda: [('/vehicle_1/sub', 'x'), own]) == WHOLE
    assert default_scope('/clock', V1, lambda: [other]) is None
    assert default_scope('/clock', V1, lambda: [own, other]) is None
    assert default_scope('/clock', V1, lambda: [('/', 'terrain')]) is None
    assert default_scope('/clock', V1, lambda: []) is None
    # another vehicle's own topic: its publishers are that vehicle's
    assert default_scope('/vehicle_2/terrain/wheel_inputs', V1, lambda: [other]) is None
    assert foreign_publishers([own, other, ('/', 'talker')], V1) == ['/talker',
                                                                     '/vehicle_2/terrain']


def test_own_statuses_by_fully_qualified_hardware_id():
    ids = ['/vehicle_1/dynamics', '/vehicle_2/dynamics', 'dynamics', '/dynamics',
           '/vehicle_1/sub/recorder', '/vehicle_10/dynamics', '']
    assert own_statuses(ids, V1) == [True, False, False, False, True, False, False]


def test_one_default_bag_name_for_ride_and_the_recorder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    now = datetime(2026, 12, 24, 2, 3, 4, tzinfo=UTC)
    assert fresh_bag_path('/', now) == f'{DEFAULT_BAG_DIR}/ride_20261224T020304Z'
    assert fresh_bag_path('/fleet/vehicle_1', now) == (
        f'{DEFAULT_BAG_DIR}/ride_20261224T020304Z_fleet_vehicle_1')
    (tmp_path / DEFAULT_BAG_DIR / 'ride_20261224T020304Z').mkdir(parents=True)
    assert fresh_bag_path('/', now) == f'{DEFAULT_BAG_DIR}/ride_20261224T020304Z_2'


def test_ride_names_its_default_bag_as_the_recorder_does(tmp_path, monkeypatch):
    from argparse import Namespace

    from afv_ride.cli import ride
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(ride, 'fresh_bag_path', lambda ns: f'fresh{ns}')
    assert str(ride._bag_path(Namespace(no_record=False, record=None), '/v1')) == 'fresh/v1'
    assert str(ride._bag_path(Namespace(no_record=False, record='mine'), '/v1')) == 'mine'
