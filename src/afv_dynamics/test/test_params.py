"""Parameter files: presets load; bad files give errors naming the file and the key."""
import math

import pytest
import yaml

from afv_dynamics.model.params import (ParameterFileError, load_params, load_preset,
                                       preset_path)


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
     'positive'),
    (lambda t: t['occupant']['masses'].__setitem__('head', 0.0), 'occupant.masses.head',
     'positive'),
    (lambda t: t['vehicle'].__setitem__('pitch_inertia', float('nan')), 'vehicle.pitch_inertia',
     'finite'),
    (lambda t: t['vehicle']['wheels']['track'].__setitem__('stiffness', 'stiff'),
     'vehicle.wheels.track.stiffness', 'number'),
    (lambda t: t['vehicle']['wheels'].__setitem__('positions', [1.0, 2.0]),
     'vehicle.wheels.positions', '7 signed distances'),
    (lambda t: t['vehicle']['wheels']['suspension'].__setitem__('damping', [1.0] * 6),
     'vehicle.wheels.suspension.damping', 'expected 7 values'),
    (lambda t: t['vehicle']['wheels']['suspension'].__setitem__('damping', [1.0] * 6 + [-2.0]),
     'vehicle.wheels.suspension.damping[6]', 'positive'),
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
                                                 'expected a positive number, got -5.0'):
        params.with_seat(damping=-5.0)
    with pytest.raises(ParameterFileError, match='seat_x'):
        params.with_seat(x=float('inf'))
