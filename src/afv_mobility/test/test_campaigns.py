"""Campaigns: the grid, the campaign file's errors, the rows against the core, resuming."""
import itertools
import math

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml
from afv_mobility.campaigns import (
    SERIAL,
    CampaignError,
    ResultStore,
    campaign_from_mapping,
    load_campaign,
    run_campaign,
)
from afv_mobility.ride_limits import (
    ObstacleCase,
    RandomRoad,
    RandomRoadCase,
    SpeedScan,
    VehicleSpec,
    obstacle_record,
    random_road_figures,
    ride_limit,
)
from afv_mobility.ride_limits.vehicle import load_preset

SMALL = {
    'name': 'small',
    'axes': {'speed_kmh': [20, 40], 'road_class': ['D'], 'rms_elevation_m': [0.05],
             'obstacle_height_m': [0.15], 'seat_stiffness': [25000, 80000],
             'seat_damping': [900]},
    'limits': {'step_kmh': 10},
    'run': {'batch_size': 3, 'points': 400},
}


def write(tmp_path, document, name='campaign.yaml'):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(document), encoding='utf-8')
    return path


def test_grid_is_the_product_of_the_axes_in_order():
    campaign = campaign_from_mapping({'axes': {
        'speed_kmh': [10, 30, 50], 'road_class': ['C', 'E'], 'obstacle_height_m': [0.1],
        'preset': ['plausible', 'paper'], 'seat_stiffness': [3e4, 6e4], 'seat_x': [0.5],
        'input_mode': ['full', 'paper']}})
    cases = campaign.cases()
    expected = list(itertools.product(
        ['plausible', 'paper'], ['full', 'paper'], [3e4, 6e4], [None], [0.5],
        ['C', 'E', 0.1], [10.0, 30.0, 50.0]))
    assert campaign.size() == len(cases) == 2 * 2 * 2 * 3 * 3
    got = [(c.vehicle.preset, c.vehicle.input_mode, c.vehicle.seat_stiffness,
            c.vehicle.seat_damping, c.vehicle.seat_x,
            c.road.road_class if c.road is not None else c.obstacle_height_m, c.speed_kmh)
           for c in cases]
    assert got == expected
    assert all(c.limit is None for c in cases)          # no limits section: no limits
    keys = [c.key() for c in cases]
    assert len(set(keys)) == len(keys)
    # A key is a function of the case only: the same grid built again has the same keys.
    again = campaign_from_mapping({'axes': dict(campaign.axes.to_dict())}).cases()
    assert [c.key() for c in again] == keys


def test_limits_section_gives_each_terrain_its_criterion():
    document = {'axes': {'speed_kmh': 30, 'road_class': 'D', 'obstacle_height_m': 0.2},
                'limits': {'obstacle': None, 'step_kmh': 2.5}}
    road, obstacle = campaign_from_mapping(document).cases()
    assert isinstance(road.limit, RandomRoadCase)
    assert road.limit.criterion.text == 'absorbed-power:6'
    assert road.limit.scan == SpeedScan(5.0, 80.0, 2.5, 0.1)
    assert obstacle.limit is None                        # obstacle: null = none asked


@pytest.mark.parametrize('document, message', [
    ({'axes': {'sped_kmh': [10], 'road_class': ['D']}},
     "axes: unknown setting(s) 'sped_kmh' (did you mean 'speed_kmh'?)"),
    ({'axis': {}}, "unknown section(s) 'axis' (did you mean 'axes'?)"),
    ({'name': 'x'}, 'axes: missing'),
    ({'axes': {'speed_kmh': [10]}}, 'axes: expected at least one terrain'),
    ({'axes': {'speed_kmh': [-5], 'road_class': ['D']}}, 'axes: speed_kmh: expected a list'),
    ({'axes': {'speed_kmh': [10], 'road_class': ['Z']}},
     'axes: road_class: expected a list of different values, each one of A, B, C'),
    ({'axes': {'speed_kmh': [10, 10], 'road_class': ['D']}}, 'repeated values'),
    ({'axes': {'road_class': ['D'], 'input_mode': ['fast']}}, 'axes: input_mode: expected'),
    ({'axes': {'road_class': ['D'], 'preset': ['nosuch.yaml']}}, 'nosuch.yaml'),
    ({'axes': {'road_class': ['D']}, 'limits': {'random_terrain': 'peak-g'}},
     'limits: random_terrain: peak-g applies to obstacle terrain'),
    ({'axes': {'road_class': ['D']}, 'limits': {'obstacle': 'speed:3'}},
     'limits: obstacle: expected NAME[:LIMIT]'),
    ({'axes': {'road_class': ['D']}, 'limits': {'lowest_kmh': 50, 'highest_kmh': 40}},
     'limits: highest_kmh: expected a highest speed above the lowest'),
    ({'axes': {'road_class': ['D']}, 'run': {'batch_sise': 5}},
     "run: unknown setting(s) 'batch_sise' (did you mean 'batch_size'?)"),
    ({'axes': {'road_class': ['D']}, 'run': {'batch_size': 0}}, 'run: batch_size: expected'),
])
def test_campaign_errors_are_one_line_naming_the_key(tmp_path, document, message):
    path = write(tmp_path, document)
    with pytest.raises(CampaignError) as err:
        load_campaign(path)
    text = str(err.value)
    assert text.startswith(f'{path}: ') and message in text and '\n' not in text
    assert isinstance(err.value, ValueError)


def test_unreadable_files(tmp_path):
    with pytest.raises(CampaignError, match='no such campaign file'):
        load_campaign(tmp_path / 'missing.yaml')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('axes: [1, 2\n', encoding='utf-8')
    with pytest.raises(CampaignError, match=r'bad.yaml: not valid YAML at line \d'):
        load_campaign(bad)


def test_rows_are_the_core_figures_of_their_own_case(tmp_path):
    """Each row equals the core run on a case built independently from the row's values."""
    table = run_campaign(load_campaign(write(tmp_path, SMALL)), tmp_path / 'out',
                         SERIAL).table
    rows = table.to_pylist()
    assert len(rows) == 2 * 3 * 2
    default_seat = load_preset('plausible').vehicle
    for row in rows:
        assert row['seat_damping_n_s_m'] == 900.0 and row['seat_x_m'] == default_seat.seat_x
        vehicle = VehicleSpec(seat_stiffness=row['seat_stiffness_n_m'], seat_damping=900.0)
        scan = SpeedScan(5.0, 80.0, 10.0, 0.1)
        if row['terrain'] == 'random':
            road = (RandomRoad.from_class(row['road_class']) if row['road_class']
                    else RandomRoad.from_rms(0.05))
            figures = random_road_figures(vehicle, road, row['speed_kmh'], 400)
            assert row['absorbed_power_w'] == figures.absorbed_power_w
            assert row['weighted_rms_m_s2'] == figures.weighted_rms_m_s2
            assert row['vdv_m_s1_75'] is None and row['lowpass_peak_g'] is None
            assert row['peak_m_s2'] is None
            limit = ride_limit(RandomRoadCase(vehicle=vehicle, road=road, scan=scan,
                                              points=400))
        else:
            record = obstacle_record(vehicle.displacement_system(), 0.15,
                                     row['speed_kmh'] / 3.6)
            assert row['lowpass_peak_m_s2'] == record.peak_m_s2          # the criterion's
            assert row['lowpass_peak_g'] == pytest.approx(record.peak_m_s2 / 9.80665,
                                                          rel=1e-15)
            assert row['peak_m_s2'] == float(np.max(np.abs(record.acceleration)))
            assert row['vdv_m_s1_75'] > 0 and row['absorbed_power_w'] > 0
            limit = ride_limit(ObstacleCase(vehicle=vehicle, height_m=0.15, scan=scan))
        assert row['limit_outcome'] == limit.outcome
        assert row['ride_limiting_speed_kmh'] == limit.ride_limiting_speed_kmh
    # A stiffer seat transmits more: the figures move with the seat axis (not one vehicle).
    soft, stiff = (r for r in rows[:1] + rows[6:7])
    assert stiff['weighted_rms_m_s2'] > soft['weighted_rms_m_s2']


def test_figures_and_limit_oracle_on_an_obstacle():
    """VDV and a_w of an obstacle row against a record computed here (Wk by the core)."""
    from afv_dynamics.comfort import apply_weighting
    document = {'axes': {'speed_kmh': [30], 'obstacle_height_m': [0.1]}}
    [case] = campaign_from_mapping(document).cases()
    from afv_mobility.campaigns import case_row
    row = case_row(case, 0)
    record = obstacle_record(VehicleSpec().displacement_system(), 0.1, 30 / 3.6)
    weighted = apply_weighting('Wk', record.acceleration, record.rate_hz)
    dt = 1.0 / record.rate_hz
    assert row['vdv_m_s1_75'] == pytest.approx(math.fsum(weighted ** 4 * dt) ** 0.25,
                                               rel=1e-9)
    assert row['weighted_rms_m_s2'] == pytest.approx(
        math.sqrt(math.fsum(weighted ** 2) / weighted.size), rel=1e-9)


def test_resume_runs_only_the_new_cases_and_gives_the_one_pass_table(tmp_path):
    one_pass = run_campaign(load_campaign(write(tmp_path, SMALL)), tmp_path / 'one', SERIAL)
    # First only the 20 km/h cases (an interrupted run, as far as the parts go) ...
    part = dict(SMALL, axes=dict(SMALL['axes'], speed_kmh=[20]))
    first = run_campaign(load_campaign(write(tmp_path, part, 'part.yaml')), tmp_path / 'two',
                         SERIAL)
    assert first.run_now == 6
    # ... then the whole grid into the same directory: the 6 done are not run again.
    store = ResultStore(tmp_path / 'two')
    parts_before = sorted(store.parts.glob('part-*.parquet'))
    second = run_campaign(load_campaign(write(tmp_path, SMALL)), tmp_path / 'two', SERIAL)
    assert (second.already_done, second.run_now) == (6, 6)
    assert set(parts_before) <= set(store.parts.glob('part-*.parquet'))
    assert second.table.equals(one_pass.table)
    assert pq.read_table(tmp_path / 'two' / 'results.parquet').equals(one_pass.table)
    # Run again: nothing to do, the same table.
    third = run_campaign(load_campaign(write(tmp_path, SMALL)), tmp_path / 'two', SERIAL)
    assert third.run_now == 0 and third.table.equals(one_pass.table)


def test_a_changed_setting_is_another_case(tmp_path):
    run_campaign(load_campaign(write(tmp_path, SMALL)), tmp_path / 'out', SERIAL)
    changed = dict(SMALL, run=dict(SMALL['run'], points=500))
    again = run_campaign(load_campaign(write(tmp_path, changed)), tmp_path / 'out', SERIAL)
    # The random-road cases changed (points); the obstacle cases did not.
    assert (again.already_done, again.run_now) == (4, 8)


def test_a_stale_temporary_part_is_removed_and_a_corrupt_part_named(tmp_path):
    store = ResultStore(tmp_path / 'out')
    (store.parts / 'part-x.parquet.tmp').write_bytes(b'half a part')
    store = ResultStore(tmp_path / 'out')
    assert not list(store.parts.glob('*.tmp'))
    (store.parts / 'part-bad.parquet').write_bytes(b'not parquet')
    with pytest.raises(CampaignError, match='part-bad.parquet: not a readable part.*delete'):
        store.done()


def test_json_schema_file_is_generated_and_takes_the_example():
    import json
    from pathlib import Path

    import jsonschema
    from afv_mobility.campaigns.spec import campaign_json_schema
    root = Path(__file__).resolve().parents[3]
    schema = json.loads((root / 'docs/schemas/campaign.schema.json').read_text())
    assert schema == campaign_json_schema(), 'regenerate: python -m afv_mobility.campaigns'
    example = yaml.safe_load((root / 'docs/campaigns/mobility-1000.yaml').read_text())
    jsonschema.validate(example, schema)
    assert load_campaign(root / 'docs/campaigns/mobility-1000.yaml').size() == 1000
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({'axes': {'road_class': ['D'], 'sped_kmh': [1]}}, schema)


# The mobility map, read from the figure's artists (panels, styles, arrows, labels). The
# tables are made here with known limits, so that what the map must show is known a priori.
def limit_table(stiffnesses, dampings=(900.0,), speed=lambda k, c, terrain, x: 40.0):
    """A table of one row per design and terrain (two speeds: the limit repeats) whose limit
    is ``speed(Kp, Cp, terrain, roughness)``: a number (crossed), 'up' (not reached) or
    'down' (over at the lowest speed).
    """
    import pyarrow as pa
    from afv_mobility.campaigns import SCHEMA
    from afv_mobility.ride_limits import RandomRoad
    terrains = ([('random', c, RandomRoad.from_class(c).rms_elevation_m) for c in 'CDEF']
                + [('obstacle', None, h) for h in (0.1, 0.2, 0.3)])
    rows = []
    for k, c, (terrain, road_class, x) in itertools.product(stiffnesses, dampings, terrains):
        value = speed(k, c, terrain, x)
        outcome = {'up': 'not_reached', 'down': 'exceeded_at_lowest'}.get(value, 'crossed')
        for v in (10.0, 20.0):
            rows.append({
                'case_index': len(rows), 'case_key': str(len(rows)), 'preset': 'plausible',
                'input_mode': 'full', 'seat_stiffness_n_m': k, 'seat_damping_n_s_m': c,
                'seat_x_m': 0.0, 'terrain': terrain, 'road_class': road_class,
                'rms_elevation_m': x if terrain == 'random' else None,
                'obstacle_height_m': x if terrain == 'obstacle' else None, 'speed_kmh': v,
                'limit_criterion': 'absorbed-power:6' if terrain == 'random' else 'peak-g:2.5',
                'limit_outcome': outcome,
                'ride_limiting_speed_kmh': value if outcome == 'crossed' else None})
    return pa.Table.from_pylist(rows, schema=SCHEMA)


MAP_CAMPAIGN = {'name': 'map-test', 'axes': {'road_class': ['D'], 'obstacle_height_m': [0.1]},
                'limits': {'lowest_kmh': 4, 'highest_kmh': 90}}


def figure(table):
    from afv_mobility.campaigns.mobility_map import mobility_map_figure
    return mobility_map_figure(table, campaign_from_mapping(MAP_CAMPAIGN))


def curves(ax):
    """The drawn curves of a panel (lines with data): {(colour, marker): Line2D}."""
    from matplotlib.colors import to_hex
    return {(to_hex(line.get_color()), line.get_marker()): line for line in ax.get_lines()
            if len(line.get_xdata()) >= 2 and line.get_linestyle() != ':'}


def arrows(ax):
    """(tail x, tail y, colour, up?) of each arrow annotation of a panel."""
    from matplotlib.colors import to_hex
    return [(a.xy[0], a.xy[1], to_hex(a.arrow_patch.get_edgecolor()), a.xyann[1] > 0)
            for a in ax.texts if a.get_text() == '' and a.arrow_patch is not None]


def end_labels(ax):
    return sorted(a.get_text() for a in ax.texts if a.get_text().endswith('km/h'))


def test_map_has_a_panel_per_terrain_kind_with_units_and_a_title_naming_the_run():
    fig = figure(limit_table([2e4, 6e4, 1.2e5]))
    assert len(fig.axes) == 2                         # random roads, obstacles
    random, obstacle = fig.axes
    assert 'random roads' in random.get_title() and 'absorbed power 6 W' in random.get_title()
    assert 'obstacles' in obstacle.get_title() and '2.5 g' in obstacle.get_title()
    assert '(m)' in random.get_xlabel() and '(m)' in obstacle.get_xlabel()
    assert random.get_xscale() == 'log'
    for ax in fig.axes:
        assert ax.get_ylabel() == 'ride-limiting speed (km/h)'
        [top] = ax.child_axes                         # the secondary axis, in inches
        assert top.get_xlabel().endswith('(in)')
    title = fig._suptitle.get_text()
    assert 'map-test' in title and 'preset plausible' in title and '4-90 km/h' in title
    assert 'absorbed power 6 W on random roads' in title and '2.5 g over obstacles' in title


def test_map_styles_each_design_distinctly_when_there_are_few():
    fig = figure(limit_table([1e4, 2e4, 4e4, 8e4, 1.6e5]))
    for ax in fig.axes:
        drawn = curves(ax)
        assert len(drawn) == 5                         # five designs, five (colour, marker)
        assert len({c for c, _ in drawn}) == 5 and len({m for _, m in drawn}) == 5
        labels = {line.get_label() for line in drawn.values()}
        assert labels == {f'Kp {k:g} N/m' for k in (1e4, 2e4, 4e4, 8e4, 1.6e5)}


def test_not_reached_is_an_arrow_up_from_the_top_of_its_curve_joined_to_it():
    from matplotlib.colors import to_hex

    # Soft seats (Kp < 5e4) not reached on C and D and the 0.1 m obstacle; the others cross;
    # Kp 1.6e5 over the limit at the lowest speed on F.
    def speed(k, c, terrain, x):
        if k < 5e4 and x in (0.1,) or k < 5e4 and terrain == 'random' and x < 0.04:
            return 'up'
        if k > 1e5 and terrain == 'random' and x > 0.1:
            return 'down'
        return 70.0 - k / 1e4 - (x * 100 if terrain == 'random' else x * 50)

    fig = figure(limit_table([1e4, 2e4, 8e4, 1.6e5], speed=speed))
    random, obstacle = fig.axes
    for ax, top_x in ((random, RandomRoad.from_class('D').rms_elevation_m), (obstacle, 0.1)):
        drawn = curves(ax)
        ups = [a for a in arrows(ax) if a[3]]
        # One arrow per soft design, at the last not-reached vertex (where the curve leaves
        # the top): its tail is that vertex of the curve of its colour, at the top speed.
        assert len(ups) == 2
        for x, y, colour, _ in ups:
            assert (x, y) == (top_x, 90.0)
            [line] = [line for (c, _), line in drawn.items() if c == colour]
            vertices = list(zip(line.get_xdata(), line.get_ydata(), strict=True))
            assert (x, y) in vertices                 # joined: the arrow starts on the curve
            assert line.get_label() in ('Kp 10000 N/m', 'Kp 20000 N/m')   # the soft seats
        assert {to_hex(c) for _, _, c, _ in ups} < {c for c, _ in drawn}
    downs = [a for a in arrows(random) if not a[3]]
    [(x, y, colour, _)] = downs
    assert (x, y) == (RandomRoad.from_class('F').rms_elevation_m, 4.0)
    # Each curve's end speed is written: F (the roughest road) and the 0.3 m obstacle.
    f_road = 100 * RandomRoad.from_class('F').rms_elevation_m
    assert end_labels(random) == sorted(['<4 km/h', *(f'{70 - k / 1e4 - f_road:.1f} km/h'
                                                      for k in (1e4, 2e4, 8e4))])
    assert end_labels(obstacle) == sorted(f'{70 - k / 1e4 - 15:.1f} km/h'
                                          for k in (1e4, 2e4, 8e4, 1.6e5))


def test_many_designs_are_faceted_by_the_axis_with_fewest_values():
    fig = figure(limit_table([1e4, 2e4, 4e4, 8e4, 1.6e5], dampings=(400.0, 1600.0)))
    assert len(fig.axes) == 4                         # 2 terrain kinds x 2 dampings
    for ax in fig.axes:
        assert len(curves(ax)) == 5 <= 8
        assert ax.get_title().startswith(('Cp 400 N s/m', 'Cp 1600 N s/m'))


def test_many_designs_of_one_axis_highlight_the_best_median_worst_and_the_rest_grey():
    stiffnesses = [1e4 * (i + 1) for i in range(12)]
    # The limit falls with Kp (random roads) and rises with it (obstacles): best and worst
    # swap between the panels.
    fig = figure(limit_table(stiffnesses, dampings=(400.0,), speed=lambda k, c, terrain, x: (
        80.0 - k / 1e4 if terrain == 'random' else 10.0 + k / 1e4)))
    random, obstacle = fig.axes
    assert len(fig.axes) == 2
    for ax, best, worst in ((random, 1e4, 1.2e5), (obstacle, 1.2e5, 1e4)):
        drawn = curves(ax)
        coloured = {key: line for key, line in drawn.items() if key[0] != '#b0b0b0'}
        assert 3 <= len(coloured) <= 4 and len({c for c, _ in coloured}) == len(coloured)
        grey = [line for line in ax.get_lines() if line.get_color() == '#b0b0b0'
                and len(line.get_xdata()) >= 2]
        assert len(grey) == 12 - len(coloured)
        labels = sorted(line.get_label() for line in coloured.values())
        assert f'best: Kp {best:g} N/m' in labels and f'worst: Kp {worst:g} N/m' in labels
        assert any(label.startswith('median') for label in labels)
        assert any("preset's seat: Kp 90000" in label for label in labels)   # plausible Kp
        assert len(end_labels(ax)) == len(coloured)
