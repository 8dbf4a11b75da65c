"""CSV profiles: round trip against a known function, named errors for malformed files."""
import math

import numpy as np
import pytest

from afv_terrain.profiles import ProfileError, load_csv_profile, make_profile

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
    body = ''.join(f'{x:.17g},{z:.17g}\n' for x, z in zip(rows, known(rows), strict=True))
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
    with pytest.raises(ProfileError) as error:
        load_csv_profile(path)
    message = str(error.value)
    assert f'{path}:{line}:' in message
    assert repr(value) in message or value in message


@pytest.mark.parametrize('text', ['', 'distance,elevation\n', 'distance,elevation\n0,1\n'])
def test_fewer_than_two_rows(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(ProfileError, match='at least 2 data rows'):
        load_csv_profile(path)


def test_missing_file_and_empty_path(tmp_path):
    with pytest.raises(ProfileError, match='cannot read'):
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


# --- separators, header detection, column count -------------------------------------------
ROWS = [(0.0, 0.0), (0.5, 0.02), (1.25, -0.01), (2.0, 0.03)]


def _body(separator, rows=ROWS):
    return ''.join(f'{x!r}{separator}{z!r}\n' for x, z in rows)


@pytest.mark.parametrize('separator', [',', ';', '\t', ' ', '   ', ' \t ', ', ', ' ; '])
@pytest.mark.parametrize('header', ['', 'distance_m{sep}elevation_m\n', 'x (m) z (m)\n'])
def test_every_separator_keeps_every_row(tmp_path, separator, header):
    """Whatever the separator, with or without a header, all four rows are read: the first
    row is never taken for a header when it is numeric (the oracle: the rows written).
    """
    text = header.format(sep=separator) + _body(separator)
    profile = load_csv_profile(write(tmp_path, text))
    assert profile.distance.tolist() == [x for x, _ in ROWS]
    np.testing.assert_allclose(profile.elevation(profile.distance), [z for _, z in ROWS],
                               atol=1e-15)


def test_a_byte_order_mark_keeps_the_first_row(tmp_path):
    path = tmp_path / 'bom.csv'
    path.write_bytes(b'\xef\xbb\xbf' + _body(',').encode())
    assert load_csv_profile(path).distance.tolist() == [x for x, _ in ROWS]


@pytest.mark.parametrize('text, line, separators, got', [
    ('0,0,1\n1,0.1,1\n', 1, 'commas', 3),
    ('distance;elevation;slope\n0;0;1\n1;0.1;1\n', 2, 'semicolons', 3),
    ('0 0\n1 0.1 7\n', 2, 'whitespace', 3),
    ('0\t0\n1\n', 2, 'tabs', 1),
    ('0\n1\n2\n', 1, 'whitespace', 1),
    ('# comment\n\n0,0\n1 0.1\n', 4, 'commas', 1),
])
def test_wrong_column_count_names_file_line_and_what_was_expected(tmp_path, text, line,
                                                                  separators, got):
    path = write(tmp_path, text)
    with pytest.raises(ProfileError) as error:
        load_csv_profile(path)
    message = str(error.value)
    assert message.startswith(f'{path}:{line}: expected 2 columns (distance m, elevation m) '
                              f'separated by {separators}, got {got}: ')
    assert '\n' not in message


def test_a_long_bad_line_is_quoted_cut(tmp_path):
    path = write(tmp_path, '0,0\n' + ','.join(['1.0'] * 200) + '\n')
    with pytest.raises(ProfileError, match=f'{path}:2: expected 2 columns') as error:
        load_csv_profile(path)
    assert len(str(error.value)) < len(str(path)) + 200


def test_a_decimal_comma_is_named(tmp_path):
    path = write(tmp_path, '0;0,05\n1;0,1\n')
    with pytest.raises(ProfileError, match=r":1: elevation: expected a number \(decimal "
                                               r"point '\.', not ','\), got '0,05'"):
        load_csv_profile(path)


@pytest.mark.parametrize('text, line, words', [
    ('0;0\n1;nan\n', 2, 'finite'),
    ('0 0\n2 0.1\n2 0.2\n', 3, 'strictly increasing'),
    ('0\t0\n2\t0.1\n1\t0.2\n', 3, 'strictly increasing'),
    ('nan,0\n1,0\n', 1, 'finite'),
])
def test_bad_values_with_any_separator(tmp_path, text, line, words):
    path = write(tmp_path, text)
    with pytest.raises(ProfileError, match=f'{path}:{line}: .*{words}'):
        load_csv_profile(path)


@pytest.mark.parametrize('text, where', [('x y\n0 0\n', ':2'), ('0;0\n', ':1'), ('# only\n', '')])
def test_a_single_row_is_refused_with_its_line(tmp_path, text, where):
    path = write(tmp_path, text)
    with pytest.raises(ProfileError, match=f'^{path}{where}: expected at least 2 data rows'):
        load_csv_profile(path)
