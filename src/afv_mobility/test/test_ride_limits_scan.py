"""The speed scan, the criteria and the half-round profile (no model involved)."""
import numpy as np
import pytest
from afv_mobility.ride_limits import (
    AT_LOWEST,
    CROSSED,
    NOT_REACHED,
    Criterion,
    RideLimitError,
    SpeedScan,
    find_limit,
    parse_criterion,
)

from afv_terrain.profiles import HalfRound, ProfileError


class Counting:
    def __init__(self, function):
        self.function, self.speeds = function, []

    def __call__(self, speed):
        self.speeds.append(speed)
        return self.function(speed)


def test_the_first_crossing_of_a_non_monotonic_criterion_is_found():
    """Two humps above the limit (at 20 and 60 km/h) and a dip between: the first counts."""
    def value(v):
        return 4.0 + 3.0 * np.exp(-((v - 20.0) / 4.0) ** 2) + 3.0 * np.exp(-((v - 60.0) / 4.0) ** 2)
    # Crossing of 6 on the rising side of the first hump: v = 20 - 4 sqrt(ln 1.5).
    exact = 20.0 - 4.0 * np.sqrt(np.log(1.5))
    evaluate = Counting(value)
    result = find_limit(evaluate, Criterion('absorbed-power', 6.0), SpeedScan(5, 80, 5))
    assert result.reached and result.outcome == CROSSED
    assert abs(result.ride_limiting_speed_kmh - exact) <= 0.1
    low, high = result.bracket_kmh
    assert high - low <= 0.1 and low <= exact <= high
    assert result.value_at_limit == pytest.approx(6.0, abs=0.02)
    assert list(result.speed_kmh) == list(np.arange(5.0, 80.1, 5.0))
    # Grid, then bisection from a 5 km/h bracket to <= 0.1 km/h (6 halvings), then the limit.
    assert len(evaluate.speeds) == 16 + 6 + 1
    assert result.refinement_speed_kmh == tuple(evaluate.speeds[16:22])


def test_never_reached_and_already_reached_say_so():
    criterion = Criterion('aw', 0.8)
    low = find_limit(lambda v: 0.01 * v, criterion, SpeedScan(10, 60, 10))
    assert not low.reached and low.outcome == NOT_REACHED
    assert low.ride_limiting_speed_kmh is None and low.value_at_limit is None
    assert '60 km/h' in low.reason and '0.6' in low.reason
    high = find_limit(lambda v: 1.0, criterion, SpeedScan(10, 60, 10))
    assert not high.reached and high.outcome == AT_LOWEST and 'lowest' in high.reason
    as_dict = high.to_dict()
    assert as_dict['reached'] is False and as_dict['ride_limiting_speed_kmh'] is None
    assert as_dict['scan']['speed_kmh'] == [10, 20, 30, 40, 50, 60]


def test_the_grid_always_ends_at_the_highest_speed():
    assert SpeedScan(5, 12, 5).speeds().tolist() == [5, 10, 12]
    assert SpeedScan(0.5, 1.5, 0.1).speeds().size == 11


@pytest.mark.parametrize('scan, message', [
    (SpeedScan(0, 80, 5), 'lowest_kmh: expected 0 < speed <= 150 km/h, got 0'),
    (SpeedScan(5, 200, 5), 'highest_kmh'),
    (SpeedScan(50, 20, 5), 'above the lowest'),
    (SpeedScan(5, 80, 0), 'step_kmh: expected a number > 0'),
    (SpeedScan(1, 150, 0.01), 'more than'),
])
def test_bad_scans_are_refused(scan, message):
    with pytest.raises(RideLimitError, match=message):
        scan.validate()


def test_criteria_parse_with_defaults_and_refuse_nonsense():
    assert parse_criterion('absorbed-power') == Criterion('absorbed-power', 6.0)
    assert parse_criterion('aw:0.8') == Criterion('aw', 0.8)
    assert parse_criterion('peak-g') == Criterion('peak-g', 2.5)
    assert parse_criterion('peak-g:3').terrain == 'obstacle'
    for text, message in (('power:6', 'NAME one of'), ('aw:x', 'must be a number'),
                          ('aw:-1', 'limit > 0'), ('aw:nan', 'limit > 0')):
        with pytest.raises(RideLimitError, match=message):
            parse_criterion(text)
    with pytest.raises(ValueError):      # the CLI turns ValueErrors into one line, exit 2
        Criterion('absorbed-power', 0.0)


def test_a_non_finite_criterion_is_an_error_not_a_limit():
    with pytest.raises(RideLimitError, match='not finite at 10 km/h'):
        find_limit(lambda v: float('nan'), Criterion(), SpeedScan(10, 20, 5))


def test_half_round_profile():
    h, start = 0.25, 1.0
    road = HalfRound(h, start=start)
    x = np.array([0.0, start, start + h / 2, start + h, start + 2 * h, 5.0])
    np.testing.assert_allclose(road.elevation(x),
                               [0.0, 0.0, np.sqrt(h * h - (h / 2) ** 2), h, 0.0, 0.0],
                               atol=1e-15)
    # Slope consistent with the elevation (central differences inside the open interval).
    inner = np.linspace(start + 0.01, start + 2 * h - 0.01, 101)
    dx = 1e-7
    numeric = (road.elevation(inner + dx) - road.elevation(inner - dx)) / (2 * dx)
    np.testing.assert_allclose(road.slope(inner), numeric, rtol=1e-6, atol=1e-8)
    assert road.slope(np.array([start, start + 2 * h, 0.0])).tolist() == [0.0, 0.0, 0.0]
    assert road.length == start + 2 * h and road.bounded
    with pytest.raises(ProfileError, match='height'):
        HalfRound(0.0)
