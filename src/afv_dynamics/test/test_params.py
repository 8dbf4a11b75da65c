"""Parameter files: presets load; bad files give errors naming the file and the key."""
import math

import pytest
import yaml

from afv_dynamics.model.params import (
    SEAT_DAMPING_MAX,
    SEAT_STIFFNESS_MAX,
    ParameterFileError,
    load_params,
    load_preset,
    preset_path,
)


def test_presets_hold_the_papers_tables():
    paper = load_preset('paper')
    # Table 3 as printed (paper-values.yaml), ERRATA 8 for the swap.
    assert paper.vehicle.suspension[0].stiffness == 14483.0
    assert paper.vehicle.suspension[0].damping == 298188.0
    plausible = load_preset('plausible')
    assert plausible.vehicle.suspension[3].stiffness == 298188.0
    assert plausible.vehicle.suspension[3].damping == 14483.0
    assert paper.vehicle.wheel_positions == (2.5, 1.7, 0.8, 0.0, -0.8, -1.6, -2.7)
    assert math.isclose(paper.occupant.total_mass, 60.67)
    assert paper.occupant == plausible.occupant


def _write(tmp_path, tree):
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump(tree))
    return path


def _tree():
    return yaml.safe_load(preset_path('plausible').read_text())


@pytest.mark.parametrize('mutate, key, expected', [
    (lambda t: t['vehicle'].pop('chassis_mass'), 'vehicle.chassis_mass', 'missing key'),
    (lambda t: t['vehicle']['seat'].__setitem__('stiffness', -1.0), 'vehicle.seat.stiffness',
     '> 0'),
    (lambda t: t['occupant']['masses'].__setitem__('head', 0.0), 'occupant.masses.head',
     '> 0'),
    (lambda t: t['vehicle'].__setitem__('pitch_inertia', float('nan')), 'vehicle.pitch_inertia',
     'finite'),
    (lambda t: t['vehicle']['wheels']['track'].__setitem__('stiffness', 'stiff'),
     'vehicle.wheels.track.stiffness', 'number'),
    (lambda t: t['vehicle']['wheels'].__setitem__('positions', [1.0, 2.0]),
     'vehicle.wheels.positions', '7 signed distances'),
    (lambda t: t['vehicle']['wheels']['suspension'].__setitem__('damping', [1.0] * 6),
     'vehicle.wheels.suspension.damping', 'expected 7 values'),
    (lambda t: t['vehicle']['wheels']['suspension'].__setitem__('damping', [1.0] * 6 + [-2.0]),
     'vehicle.wheels.suspension.damping[6]', '> 0'),
])
def test_bad_values_name_file_and_key(tmp_path, mutate, key, expected):
    tree = _tree()
    mutate(tree)
    path = _write(tmp_path, tree)
    with pytest.raises(ParameterFileError) as err:
        load_params(path)
    assert str(path) in str(err.value)
    assert key in str(err.value)
    assert expected in str(err.value)


def test_unreadable_and_invalid_files(tmp_path):
    with pytest.raises(ParameterFileError, match='cannot read'):
        load_params(tmp_path / 'nope.yaml')
    bad = tmp_path / 'broken.yaml'
    bad.write_text('vehicle: [1, 2\n')
    with pytest.raises(ParameterFileError, match='not valid YAML'):
        load_params(bad)
    with pytest.raises(ParameterFileError, match='unknown preset'):
        load_preset('papr')


def test_seat_override_is_validated():
    params = load_preset('paper')
    moved = params.with_seat(stiffness=50000.0, damping=1000.0, x=1.2)
    assert (moved.vehicle.seat.stiffness, moved.vehicle.seat.damping, moved.vehicle.seat_x) == (
        50000.0, 1000.0, 1.2)
    with pytest.raises(ParameterFileError, match=r'override: seat_damping \(Cp, N s/m\): '
                                                 r'expected 0 < Cp <= 1e\+07 N s/m, got -5$'):
        params.with_seat(damping=-5.0)
    with pytest.raises(ParameterFileError, match='seat_x'):
        params.with_seat(x=float('inf'))


@pytest.mark.parametrize('x', [1000.0, -1000.0, 2.5 + 1e-9, -2.7 - 1e-9, float('nan')])
def test_seat_x_off_the_hull_is_refused(x):
    """The seat sits on the hull: between the rear (-2.7 m) and front (+2.5 m) road wheels of
    the preset (the wheel positions of Table 3).
    """
    params = load_preset('plausible')
    with pytest.raises(ParameterFileError, match=r'override: seat_x \(Xp, m\): expected a seat '
                                                 r'position on the hull, -2\.7 <= Xp <= 2\.5 m'):
        params.with_seat(x=x)
    with pytest.raises(ParameterFileError, match=r'^--seat-x: expected'):
        params.with_seat(x=x, labels={'seat_x': '--seat-x'})


@pytest.mark.parametrize('x', [2.5, -2.7, 0.0, 1.7])
def test_seat_x_on_the_hull_is_taken(x):
    assert load_preset('paper').with_seat(x=x).vehicle.seat_x == x


@pytest.mark.parametrize('keyword, value, text', [
    ('stiffness', SEAT_STIFFNESS_MAX * 1.01, r'seat_stiffness \(Kp, N/m\): expected 0 < Kp <= '
     r'1e\+08 N/m, got 1\.01e\+08'),
    ('stiffness', 0.0, 'got 0$'),
    ('damping', SEAT_DAMPING_MAX * 2, r'expected 0 < Cp <= 1e\+07 N s/m, got 2e\+07'),
    ('damping', float('inf'), 'got inf'),
    ('stiffness', '5', "expected a number, .*got '5'"),
])
def test_seat_suspension_overrides_have_a_range(keyword, value, text):
    with pytest.raises(ParameterFileError, match=text):
        load_preset('plausible').with_seat(**{keyword: value})


def test_the_presets_seat_is_on_the_hull_and_a_file_seat_off_it_is_refused(tmp_path):
    tree = _tree()
    tree['vehicle']['seat']['x'] = 9.0
    path = _write(tmp_path, tree)
    with pytest.raises(ParameterFileError, match=f'^{path}: vehicle.seat.x: expected a seat '
                                                 r'position on the hull, -2\.7 <= Xp <= 2\.5 m'):
        load_params(path)


@pytest.mark.parametrize('mutate, key, closest', [
    (lambda t: t['vehicle'].__setitem__('chassis_masss', 3), 'vehicle.chassis_masss',
     'vehicle.chassis_mass'),
    (lambda t: t['vehicle']['seat'].__setitem__('stifness', 1.0), 'vehicle.seat.stifness',
     'vehicle.seat.stiffness'),
    (lambda t: t['occupant']['masses'].__setitem__('heads', 4.0), 'occupant.masses.heads',
     'occupant.masses.head'),
    (lambda t: t['vehicle']['wheels']['track'].__setitem__('dampng', 1.0),
     'vehicle.wheels.track.dampng', 'vehicle.wheels.track.damping'),
    (lambda t: t.__setitem__('vehicles', {}), 'vehicles', 'vehicle'),
])
def test_unknown_keys_are_refused_naming_file_key_and_closest(tmp_path, mutate, key, closest):
    """A misspelt key beside the right one (or instead of it) is refused, not ignored."""
    tree = _tree()
    mutate(tree)
    path = _write(tmp_path, tree)
    with pytest.raises(ParameterFileError) as err:
        load_params(path)
    assert str(err.value) == f"{path}: unknown key '{key}'; did you mean '{closest}'?"


def test_an_unknown_key_far_from_any_lists_the_known_ones(tmp_path):
    tree = _tree()
    tree['vehicle']['colour'] = 'green'
    path = _write(tmp_path, tree)
    with pytest.raises(ParameterFileError, match=r"unknown key 'vehicle\.colour'; expected one of "
                                                 'chassis_mass, pitch_inertia, seat, wheels, '
                                                 'gravity$'):
        load_params(path)


def test_the_schema_is_exactly_the_presets_keys():
    """Every key the presets hold is known, and every known key is in the presets (a key
    read but missing from the schema would be refused in every file).
    """
    from afv_dynamics.model.params import OPTIONAL_KEYS, SCHEMA

    def keys(tree, prefix=''):
        out = set()
        for key, value in tree.items():
            out.add(prefix + key)
            if isinstance(value, dict):
                out |= keys(value, f'{prefix}{key}.')
        return out

    for name in ('paper', 'plausible'):
        tree = yaml.safe_load(preset_path(name).read_text())
        assert keys(tree) == keys(SCHEMA) - OPTIONAL_KEYS, name
