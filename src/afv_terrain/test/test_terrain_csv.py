"""CSV profiles: round trip against a known function, named errors for malformed files."""
import math

import numpy as np
import pytest

from afv_terrain.profiles import ProfileError, ProfileFileError, load_csv_profile, make_profile

AMPLITUDE, WAVELENGTH = 0.05, 3.0


def known(x):
    return AMPLITUDE * np.sin(2 * math.pi * x / WAVELENGTH)


def known_slope(x):
    return AMPLITUDE * 2 * math.pi / WAVELENGTH * np.cos(2 * math.pi * x / WAVELENGTH)


def write(tmp_path, text, name='profile.csv'):
    path = tmp_path / name
    path.write_text(text, encoding='utf-8')
    return path


@pytest.mark.parametrize('header', ['distance_m,elevation_m\n', ''])
def test_round_trip(tmp_path, header):
    rows = np.arange(0.0, 12.0 + 1e-9, 0.05)
    body = ''.join(f'{x:.17g},{z:.17g}\n' for x, z in zip(rows, known(rows)))
    path = write(tmp_path, '# measured\n' + header + '\n' + body)
    profile = make_profile('csv', path=str(path))
    x = np.linspace(0.2, 11.8, 777)                  # mostly between the rows
    np.testing.assert_allclose(profile.elevation(x), known(x), atol=1e-6)
    np.testing.assert_allclose(profile.slope(x), known_slope(x), atol=1e-4)
    assert profile.length == pytest.approx(12.0)
    # flat before the first and after the last row
    np.testing.assert_allclose(profile.elevation([-5.0, 20.0]), known(np.array([0.0, 12.0])),
                               atol=1e-15)
    assert profile.slope([-5.0, 20.0]).tolist() == [0.0, 0.0]


def test_two_rows_are_a_straight_line(tmp_path):
    profile = load_csv_profile(write(tmp_path, '0,0\n2,0.1\n'))
    assert profile.elevation([1.0])[0] == pytest.approx(0.05)
    assert profile.slope([1.0])[0] == pytest.approx(0.05)


@pytest.mark.parametrize('text, line, value', [
    ('distance,elevation\n0,0\n1,abc\n', 3, 'abc'),
    ('0,0\n1,nan\n', 2, 'nan'),
    ('0,0\ninf,0.1\n', 2, 'inf'),
    ('0,0\n2,0.1\n1.5,0.2\n', 3, '1.5'),
    ('0,0\n2,0.1\n2,0.2\n', 3, '2'),
    ('0,0\n1\n', 2, '1'),
])
def test_malformed_rows_name_file_line_and_value(tmp_path, text, line, value):
    path = write(tmp_path, text)
    with pytest.raises(ProfileFileError) as error:
        load_csv_profile(path)
    message = str(error.value)
    assert f'{path}:{line}:' in message
    assert repr(value) in message or value in message


@pytest.mark.parametrize('text', ['', 'distance,elevation\n', 'distance,elevation\n0,1\n'])
def test_fewer_than_two_rows(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(ProfileFileError, match='at least 2 data rows'):
        load_csv_profile(path)


def test_missing_file_and_empty_path(tmp_path):
    with pytest.raises(ProfileFileError, match='cannot read'):
        load_csv_profile(tmp_path / 'absent.csv')
    with pytest.raises(ProfileError, match='path'):
        make_profile('csv', path='')


def test_factory_names_and_options():
    with pytest.raises(ProfileError, match='expected one of'):
        make_profile('cobbles')
    with pytest.raises(ProfileError, match='unknown option'):
        make_profile('sinusoid', seed=1)
    bump = make_profile('bump', amplitude=0.2, wavelength=1.0, start=3.0)
    assert bump.elevation([3.5, 2.9, 4.1]).tolist() == pytest.approx([0.2, 0.0, 0.0])
    assert bump.length == pytest.approx(4.0)
