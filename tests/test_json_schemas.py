"""Every ``afv-ride ... --json`` output validates against its schema in docs/schemas/.

Each command runs once here with quick settings (in process, as a user would type it) and
its JSON is validated with ``jsonschema`` (Draft 2020-12, the shared figures block resolved
from figures.schema.json). The schemas must be able to fail: outputs with a key removed,
renamed, added or of the wrong type are refused, and the figures block's keys are those of
:class:`afv_dynamics.comfort.SignalFigures` (the code and the schema cannot drift apart).
"""
from __future__ import annotations

import argparse
import copy
import io
import json
from contextlib import redirect_stdout
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml
from referencing import Registry, Resource

from afv_dynamics.comfort import FIGURE_KEYS, SPECTRUM_FIGURE_KEYS
from afv_ride.cli.main import build_parser, main

SCHEMAS = Path(__file__).resolve().parents[1] / 'docs' / 'schemas'
#: Schema file of each command path that has --json (seat-opt: one file, a branch per method).
SCHEMA_OF = {
    ('modes',): 'modes', ('freqresp',): 'freqresp', ('simulate',): 'simulate',
    ('ride',): 'ride', ('daq', 'import'): 'daq_import', ('daq', 'replay'): 'daq_replay',
    ('daq', 'recover'): 'daq_recover', ('compare',): 'compare', ('ride-limit',): 'ride_limit',
    ('sweep',): 'sweep',
    **{('seat-opt', method): 'seat_opt'
       for method in ('invariant-closed-form', 'invariant-ga', 'comfort', 'ride-limit')},
}


def _registry() -> Registry:
    resources = []
    for path in SCHEMAS.glob('*.schema.json'):
        document = json.loads(path.read_text(encoding='utf-8'))
        if '$id' in document:
            resources.append((document['$id'], Resource.from_contents(document)))
    return Registry().with_resources(resources)


REGISTRY = _registry()


def validator(name: str) -> jsonschema.Draft202012Validator:
    schema = json.loads((SCHEMAS / f'{name}.schema.json').read_text(encoding='utf-8'))
    return jsonschema.Draft202012Validator(schema, registry=REGISTRY)


def errors(name: str, document) -> list[str]:
    return [f'{"/".join(map(str, e.absolute_path))}: {e.message[:300]}'
            for e in validator(name).iter_errors(document)]


def json_commands(parser: argparse.ArgumentParser, path=()) -> set[tuple[str, ...]]:
    """Every (sub)command path of ``parser`` that takes --json."""
    found = set()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found |= json_commands(sub, (*path, name))
        elif '--json' in action.option_strings:
            found.add(path)
    return found


def run_json(*argv) -> dict | list:
    out = io.StringIO()
    with redirect_stdout(out):
        status = main([str(a) for a in argv] + ['--json'])
    assert status == 0, (argv, out.getvalue()[-2000:])
    return json.loads(out.getvalue())


@pytest.fixture(scope='module')
def work(tmp_path_factory):
    """Inputs of the commands that read files: two CSV records, a campaign, a DAQ bag."""
    root = tmp_path_factory.mktemp('schemas')
    t = np.arange(0.0, 3.0, 1e-3)
    burst = np.exp(-((t - 1.5) / 0.3) ** 2) * np.sin(2 * np.pi * 3.0 * t)
    for name, values in (('a.csv', burst), ('b.csv', 0.9 * np.roll(burst, 20))):
        rows = ''.join(f'{a:.6f},{b:.6e}\n' for a, b in zip(t, values, strict=True))
        (root / name).write_text('time,accel\n' + rows, encoding='utf-8')
    campaign = {'name': 'schema', 'axes': {'speed_kmh': [20], 'road_class': ['C'],
                                           'obstacle_height_m': [0.1]},
                'limits': {'step_kmh': 20}, 'run': {'batch_size': 4, 'points': 200}}
    (root / 'campaign.yaml').write_text(yaml.safe_dump(campaign), encoding='utf-8')
    return root


#: (command path, arguments after it): quick settings. Options are given by a prefix that
#: the current and the unit-suffixed spellings share (argparse takes unique prefixes).
CASES = {
    'modes': (('modes',), []),
    'freqresp': (('freqresp',), []),
    'simulate': (('simulate',), ['--duration', '0.3']),
    'simulate-nonlinear': (('simulate',), ['--duration', '1', '--model', 'nonlinear',
                                           '--profile', 'paper-track']),
    'simulate-random-road': (('simulate',), ['--profile', 'iso8608', '--road-class', 'C',
                                             '--duration', '0.2']),
    'ride': (('ride',), ['--duration', '0.3', '--no-record']),
    'compare': (('compare',), ['{work}/a.csv', '{work}/b.csv']),
    'seat-opt-closed-form': (('seat-opt', 'invariant-closed-form'), []),
    'seat-opt-ga': (('seat-opt', 'invariant-ga'),
                    ['--seed', '2', '--population', '8', '--generations', '2',
                     '--restarts', '1']),
    'seat-opt-comfort-track': (('seat-opt', 'comfort'),
                               ['--population', '4', '--generations', '2']),
    'seat-opt-comfort-random-pareto': (('seat-opt', 'comfort'),
                                       ['--road', 'iso8608', '--speeds-kmh', '30', '50',
                                        '--population', '4', '--generations', '2',
                                        '--pareto', '--pareto-population', '6',
                                        '--pareto-generations', '2']),
    'seat-opt-ride-limit': (('seat-opt', 'ride-limit'),
                            ['--road-class', 'D', '--population', '4', '--generations', '2',
                             '--points', '200']),
    'ride-limit-random': (('ride-limit',), ['--road-class', 'D']),
    'ride-limit-obstacle': (('ride-limit',), ['--obstacle-height', '0.3', '--lowest-kmh', '30',
                                              '--highest-kmh', '40']),
    'sweep': (('sweep',), ['{work}/campaign.yaml', '--serial', '--out', '{work}/sweep',
                           '--no-progress']),
    'daq-import': (('daq', 'import'), ['{work}/a.csv', '--out', '{work}/bag']),
    'daq-recover': (('daq', 'recover'), ['{work}/bag']),
    'daq-replay': (('daq', 'replay'), ['{work}/bag', '--fast']),
}


@pytest.fixture(scope='module')
def outputs(work):
    """Each case's JSON, run once for the module (in CASES order: the bag before its use)."""
    cache = {}

    def get(case: str):
        if case not in cache:
            if case.startswith('daq-') and case != 'daq-import':
                get('daq-import')
            path, args = CASES[case]
            cache[case] = run_json(*path, *(a.format(work=work) for a in args))
        return cache[case]
    return get


def test_every_json_command_has_a_schema_and_a_case():
    commands = json_commands(build_parser())
    assert commands == set(SCHEMA_OF), 'a --json command without a schema (or a stale one)'
    assert {path for path, _ in CASES.values()} == commands, 'a --json command not run here'
    for name in set(SCHEMA_OF.values()) | {'figures'}:
        schema = json.loads((SCHEMAS / f'{name}.schema.json').read_text(encoding='utf-8'))
        jsonschema.Draft202012Validator.check_schema(schema)


#: Cases that start ROS 2 nodes (skipped where rclpy is missing, conftest.py).
ROS_CASES = ('ride', 'daq-replay')


@pytest.mark.parametrize('case', [
    pytest.param(case, marks=[pytest.mark.ros] if case in ROS_CASES else []) for case in CASES])
def test_output_validates_against_its_schema(outputs, case):
    assert errors(SCHEMA_OF[CASES[case][0]], outputs(case)) == []


def test_the_figures_block_is_the_signal_figures_type():
    """The schema's required keys are the dataclass's fields, no more (the code is the
    independent side: a field added to one and not the other fails here).
    """
    defs = json.loads((SCHEMAS / 'figures.schema.json').read_text(encoding='utf-8'))['$defs']
    assert tuple(defs['signal_figure_fields']['required']) == FIGURE_KEYS
    assert set(defs['signal_figure_fields']['properties']) == set(FIGURE_KEYS)
    assert tuple(defs['spectrum_figure_fields']['required']) == SPECTRUM_FIGURE_KEYS
    assert set(defs['spectrum_figure_fields']['properties']) == set(SPECTRUM_FIGURE_KEYS)


@pytest.mark.ros
def test_the_same_key_is_the_same_figure_in_simulate_ride_and_compare(outputs):
    """One record in three outputs: ride = simulate (same run), and every figures block
    holds exactly the SignalFigures keys.
    """
    simulate, ride = outputs('simulate'), outputs('ride')
    for where in ('seat', 'head'):
        assert tuple(simulate[where]) == tuple(ride[where]) == FIGURE_KEYS
        for key in FIGURE_KEYS[:-1]:
            assert ride[where][key] == pytest.approx(simulate[where][key], rel=1e-9), key
        assert set(ride['live_comfort'][where]) == {*FIGURE_KEYS, 'running_rms_m_s2'}
    compare = outputs('compare')
    assert tuple(compare['figures_a']) == tuple(compare['figures_b']) == FIGURE_KEYS


def _mutations(document: dict, block: list):
    """Copies of ``document`` with the figures block at ``block`` broken in one way each."""
    def at(doc):
        for part in block:
            doc = doc[part]
        return doc
    cases = {}
    missing = copy.deepcopy(document)
    del at(missing)['absorbed_power_w']
    cases['missing key'] = missing
    renamed = copy.deepcopy(document)
    at(renamed)['weighted_rms'] = at(renamed).pop('weighted_rms_m_s2')
    cases['renamed key'] = renamed
    extra = copy.deepcopy(document)
    at(extra)['peak'] = at(extra)['peak_m_s2']
    cases['extra key'] = extra
    wrong = copy.deepcopy(document)
    at(wrong)['vdv_m_s1_75'] = str(at(wrong)['vdv_m_s1_75'])
    cases['wrong type'] = wrong
    return cases


BROKEN_BLOCKS = (
    ('simulate', ['seat']), ('ride', ['head']), ('ride', ['live_comfort', 'seat']),
    ('compare', ['figures_b']), ('seat-opt-closed-form', ['before_after', 'nominal']),
    ('seat-opt-ga', ['comparison', 'paper', 'response', 'occupant']),
    ('seat-opt-comfort-track', ['figures']),
)


@pytest.mark.parametrize('case, block', [
    pytest.param(case, block, marks=[pytest.mark.ros] if case in ROS_CASES else [],
                 id=f'{case}-{"-".join(block)}') for case, block in BROKEN_BLOCKS])
def test_a_broken_figures_block_fails_validation(outputs, case, block):
    schema = SCHEMA_OF[CASES[case][0]]
    document = outputs(case)
    assert errors(schema, document) == []
    for what, broken in _mutations(document, block).items():
        assert errors(schema, broken), f'{case} {"/".join(block)}: {what} passed'


@pytest.mark.ros
def test_the_comparison_of_ride_compare_with_is_the_compare_block(outputs):
    """``ride --compare-with`` embeds the comparison without its spectra and PNG."""
    comparison = {key: value for key, value in outputs('compare').items()
                  if key not in ('psd', 'png')}
    embedded = jsonschema.Draft202012Validator(
        {'$ref': 'https://afv-ride.invalid/schemas/compare.schema.json#/$defs/comparison'},
        registry=REGISTRY)
    assert list(embedded.iter_errors(comparison)) == []
    ride = copy.deepcopy(outputs('ride'))
    ride['comparison'] = comparison
    assert errors('ride', ride) == []
    assert errors('compare', comparison), 'the command itself always gives the PSD'
    ride['comparison'] = dict(comparison, figures_a={'rms': 1.0})
    assert errors('ride', ride)


def test_a_spectrum_block_fails_with_a_record_key_or_without_its_power(outputs):
    document = outputs('seat-opt-comfort-random-pareto')
    nominal = document['before_after']['nominal']
    assert set(nominal) == set(SPECTRUM_FIGURE_KEYS)
    with_peak = copy.deepcopy(document)
    with_peak['before_after']['nominal']['peak_m_s2'] = 1.0    # a spectrum has no peak
    assert errors('seat_opt', with_peak)
    without_power = copy.deepcopy(document)
    del without_power['figures']['absorbed_power_w']
    assert errors('seat_opt', without_power)


@pytest.mark.parametrize('case, key', [
    ('simulate', 'run'), ('compare', 'lag_s'), ('ride-limit-random', 'ride_limiting_speed_kmh'),
    ('sweep', 'cases'), ('daq-import', 'sample_count'), ('modes', None),
])
def test_a_top_level_key_missing_renamed_or_added_fails(outputs, case, key):
    schema = SCHEMA_OF[CASES[case][0]]
    document = copy.deepcopy(outputs(case))
    if key is None:         # modes: a list of modes
        document[0]['frequency'] = document[0].pop('frequency_hz')
        assert errors(schema, document)
        return
    value = document.pop(key)
    assert errors(schema, document), 'missing'
    document[key + '_renamed'] = value
    assert errors(schema, document), 'renamed'
    document[key] = value
    assert errors(schema, document), 'added'


def test_simulate_says_which_model_and_where_it_leaves_the_linear_one(outputs):
    """The paper track at 40 km/h lifts wheels (plausible preset): the non-linear run says
    so per station, its pad loads never pull, and the linear run has no stepper block.
    """
    nonlinear = outputs('simulate-nonlinear')
    assert nonlinear['model'] == 'nonlinear'
    assert all(st['min_load_n'] >= 0.0 for st in nonlinear['validity']['stations'])
    assert 'lift-off' in {w['kind'] for w in nonlinear['validity']['warnings']}
    assert nonlinear['stepper']['stepped_samples'] > 0
    linear = outputs('simulate')
    assert linear['model'] == 'linear' and linear['stepper'] is None
