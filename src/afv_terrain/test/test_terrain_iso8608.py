"""ISO 8608 random roads against the standard's PSD, its closed-form r.m.s. and the table."""
import numpy as np
import pytest
from scipy.signal import welch

from afv_terrain.profiles import Iso8608Road, ProfileError, make_profile, road_class_by_letter

GD_C = 256e-6               # m^3, class C geometric mean (ISO 8608, iso/README.md section 2)
N0, N1, N2 = 0.1, 0.011, 2.83
DX = 0.05                   # m, spatial sampling of the checks


@pytest.fixture(scope='module')
def road_c():
    return Iso8608Road('C', seed=7, length=1000.0)


def test_class_table_is_the_geometric_mean_series():
    for k, letter in enumerate('ABCDEFGH'):
        assert road_class_by_letter(letter).displacement_psd_n0 == pytest.approx(16e-6 * 4 ** k)
    assert road_class_by_letter('c').displacement_psd_n0 == pytest.approx(GD_C)


def test_welch_psd_follows_gd(road_c):
    x = np.arange(0.0, road_c.length, DX)
    n, psd = welch(road_c.elevation(x), fs=1.0 / DX, nperseg=4096)   # one-sided, m^2/(c/m)
    band = (n >= 0.05) & (n <= 2.5)
    target = GD_C * (n[band] / N0) ** -2.0
    ratio = np.median(psd[band] / target)
    assert 0.8 <= ratio <= 1.2


def test_rms_matches_closed_form_and_table(road_c):
    x = np.arange(0.0, road_c.length, DX)          # exactly one period of the road
    sigma = np.std(road_c.elevation(x))
    closed_form = np.sqrt(GD_C * N0 ** 2 * (1.0 / N1 - 1.0 / N2))
    assert sigma == pytest.approx(closed_form, rel=0.02)
    assert sigma == pytest.approx(15.23e-3, rel=0.02)    # iso8608_classes.csv, class C


def test_ifft_path_matches_the_direct_sum_of_sinusoids(road_c):
    x = np.random.default_rng(0).uniform(-20.0, 1020.0, 200)
    np.testing.assert_allclose(road_c.elevation(x), road_c.sum_of_sinusoids(x), atol=1e-7)
    slope_scale = np.abs(road_c.sum_of_sinusoids(x, derivative=True)).max()
    np.testing.assert_allclose(road_c.slope(x), road_c.sum_of_sinusoids(x, derivative=True),
                               atol=1e-4 * slope_scale)


def test_slope_is_the_spatial_derivative(road_c):
    x = np.linspace(0.0, 50.0, 501)
    h = 1e-5
    difference = (road_c.elevation(x + h) - road_c.elevation(x - h)) / (2 * h)
    np.testing.assert_allclose(road_c.slope(x), difference, atol=1e-6)


def test_seed_reproducibility():
    x = np.arange(0.0, 200.0, DX)
    first = make_profile('iso8608', road_class='C', seed=11, length=200.0).elevation(x)
    again = make_profile('iso8608', road_class='C', seed=11, length=200.0).elevation(x)
    other = make_profile('iso8608', road_class='C', seed=12, length=200.0).elevation(x)
    np.testing.assert_array_equal(first, again)
    assert abs(np.corrcoef(first, other)[0, 1]) < 0.5


@pytest.mark.parametrize('options, message', [
    ({'road_class': 'Z'}, 'road_class'),
    ({'seed': -1}, 'seed'),
    ({'seed': 1.5}, 'seed'),
    ({'length': 50.0}, 'length'),
    ({'band': (2.0, 1.0)}, 'band'),
])
def test_bad_options(options, message):
    with pytest.raises(ProfileError, match=message):
        make_profile('iso8608', **options)
