"""afv-ride sweep: the CLI, a run killed and resumed, serial == a 2-worker Dask cluster."""
import json
import os
import signal
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest
import yaml
from afv_mobility.campaigns import FIGURE_COLUMNS

from afv_ride.cli.main import main

CAMPAIGN = {
    'name': 'cli',
    'axes': {'speed_kmh': [15, 35], 'road_class': ['C', 'E'], 'obstacle_height_m': [0.2],
             'seat_stiffness': [30000, 90000]},
    'limits': {'step_kmh': 10},
    'run': {'batch_size': 4, 'points': 400},
}


def write(tmp_path, document, name='campaign.yaml'):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(document), encoding='utf-8')
    return path


def sweep_json(capsys, *argv):
    assert main(['sweep', *map(str, argv), '--json']) == 0
    return json.loads(capsys.readouterr().out)


def wait_for_a_part(proc, parts, seconds):
    """Until the running sweep ``proc`` has written a part in ``parts`` (the evidence)."""
    deadline = time.monotonic() + seconds
    while not (parts.is_dir() and list(parts.glob('part-*.parquet'))):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, f'no part written in {seconds:g} s'
        time.sleep(0.005)


def test_cli_writes_the_table_and_the_map(capsys, tmp_path):
    path = write(tmp_path, CAMPAIGN)
    out = tmp_path / 'out'
    result = sweep_json(capsys, path, '--serial', '--out', out)
    assert (result['cases'], result['run_now'], result['already_done']) == (12, 12, 0)
    assert result['batches'] == 3 and result['executor'] == 'serial'
    table = pq.read_table(out / 'results.parquet')
    assert table.num_rows == 12 and table.column('case_index').to_pylist() == list(range(12))
    assert {'speed_kmh', 'road_class', 'obstacle_height_m', 'seat_stiffness_n_m',
            'weighted_rms_m_s2', 'vdv_m_s1_75', 'absorbed_power_w', 'lowpass_peak_g',
            'ride_limiting_speed_kmh'} <= set(table.column_names)
    assert (out / 'mobility_map.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert result['png'] == str(out / 'mobility_map.png')
    # Text output; a second run finds everything done.
    assert main(['sweep', str(path), '--serial', '--out', str(out)]) == 0
    text = capsys.readouterr().out
    assert 'campaign cli: 12 cases, 12 already in' in text and '0 run now' in text


@pytest.mark.parametrize('argv, message', [
    (['--scheduler', 'localhost:8786'], '--scheduler: expected tcp://HOST:PORT'),
    (['--workers', '0'], '--workers: expected an integer >= 1'),
    (['--serial', '--workers', '2'], '--workers: applies to the local cluster'),
    (['--batch-size', '0'], '--batch-size: expected an integer >= 1'),
])
def test_cli_option_errors(capsys, tmp_path, argv, message):
    path = write(tmp_path, CAMPAIGN)
    assert main(['sweep', str(path), '--out', str(tmp_path / 'o'), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith('afv-ride sweep: error: ') and message in err and '\n' not in err


def test_cli_campaign_error_is_one_line(capsys, tmp_path):
    path = write(tmp_path, {'axes': {'road_class': ['D'], 'seat_stifness': [1e4]}})
    assert main(['sweep', str(path), '--serial', '--out', str(tmp_path / 'o')]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"afv-ride sweep: error: {path}: axes: unknown setting(s) 'seat_stifness' "
                   "(did you mean 'seat_stiffness'?); expected one of speed_kmh, road_class, "
                   'rms_elevation_m, obstacle_height_m, preset, input_mode, seat_stiffness, '
                   'seat_damping, seat_x')


def test_killed_campaign_resumes_to_the_one_pass_table(capsys, tmp_path):
    # Obstacle limits (time-domain scans, ~0.1 s a vehicle-terrain pair), one case a batch:
    # many parts, written one after another.
    document = {'name': 'kill', 'axes': {'speed_kmh': [20, 40],
                                         'obstacle_height_m': [0.15, 0.25, 0.35],
                                         'seat_stiffness': [30000, 90000]},
                'limits': {'step_kmh': 2.5}, 'run': {'batch_size': 1}}
    path = write(tmp_path, document)
    out = tmp_path / 'killed'
    parts = out / 'parts'
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    proc = subprocess.Popen([sys.executable, '-m', 'afv_ride.cli.main', 'sweep', str(path),
                             '--serial', '--out', str(out)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        wait_for_a_part(proc, parts, 60.0)
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    written = len(list(parts.glob('part-*.parquet')))
    assert 1 <= written < 12, f'{written} parts at the kill: the run was not interrupted'
    assert not (out / 'results.parquet').exists()
    resumed = sweep_json(capsys, path, '--serial', '--out', out)
    assert resumed['already_done'] == written and resumed['run_now'] == 12 - written
    one_pass = sweep_json(capsys, path, '--serial', '--out', tmp_path / 'one')
    assert one_pass['run_now'] == 12
    assert pq.read_table(out / 'results.parquet').equals(
        pq.read_table(tmp_path / 'one' / 'results.parquet'))


def test_serial_and_a_two_worker_dask_cluster_agree_bit_for_bit(capsys, tmp_path):
    path = write(tmp_path, dict(CAMPAIGN, run={'batch_size': 2, 'points': 400}))
    serial = sweep_json(capsys, path, '--serial', '--out', tmp_path / 'serial')
    dask = sweep_json(capsys, path, '--workers', '2', '--out', tmp_path / 'dask')
    assert dask['executor'] == 'local' and dask['workers'] == 2 and dask['run_now'] == 12
    assert serial['run_now'] == 12
    a = pq.read_table(tmp_path / 'serial' / 'results.parquet')
    b = pq.read_table(tmp_path / 'dask' / 'results.parquet')
    for name in FIGURE_COLUMNS:
        left, right = a.column(name).to_pylist(), b.column(name).to_pylist()
        assert left == right, name          # floats compared exactly (None where no figure)
    assert a.equals(b)
    assert sum(v is not None for v in a.column('ride_limiting_speed_kmh').to_pylist()) >= 2


def test_scheduler_option_runs_on_an_existing_cluster_bound_to_the_loopback(capsys, tmp_path):
    psutil = pytest.importorskip('psutil')
    from distributed import LocalCluster

    path = write(tmp_path, dict(CAMPAIGN, axes=dict(CAMPAIGN['axes'], obstacle_height_m=[])))
    serial = sweep_json(capsys, path, '--serial', '--out', tmp_path / 'serial')
    with LocalCluster(n_workers=1, threads_per_worker=1, host='127.0.0.1',
                      dashboard_address='127.0.0.1:0', silence_logs=50) as cluster:
        me = psutil.Process()
        listening = [c.laddr for p in [me, *me.children(recursive=True)]
                     for c in p.net_connections(kind='inet') if c.status == 'LISTEN']
        assert listening and {a.ip for a in listening} == {'127.0.0.1'}, listening
        remote = sweep_json(capsys, path, '--scheduler', cluster.scheduler_address, '--out',
                            tmp_path / 'remote')
    assert remote['executor'] == f'scheduler {cluster.scheduler_address}'
    assert remote['workers'] == 1 and remote['run_now'] == serial['run_now'] == 8
    assert pq.read_table(tmp_path / 'remote' / 'results.parquet').equals(
        pq.read_table(tmp_path / 'serial' / 'results.parquet'))


def test_unreachable_scheduler_is_one_line(capsys, tmp_path):
    import socket
    with socket.socket() as probe:             # a loopback port nobody listens on
        probe.bind(('127.0.0.1', 0))
        port = probe.getsockname()[1]
    path = write(tmp_path, CAMPAIGN)
    assert main(['sweep', str(path), '--scheduler', f'tcp://127.0.0.1:{port}', '--out',
                 str(tmp_path / 'o'), '--connect-timeout-s', '1']) == 2
    err = capsys.readouterr().err.strip()
    assert '\n' not in err
    assert err.startswith(f'afv-ride sweep: error: --scheduler: cannot reach the dask '
                          f'scheduler at tcp://127.0.0.1:{port}')


# The summary against the Parquet table read here with pyarrow alone (no project code): a
# campaign with all three outcomes (not reached on C, crossed, over at 5 km/h on G).
SUMMARY_CAMPAIGN = {
    'name': 'summary',
    'axes': {'speed_kmh': [20], 'road_class': ['C', 'E', 'G'], 'obstacle_height_m': [0.3],
             'seat_stiffness': [30000, 240000]},
    'limits': {'step_kmh': 10},
    'run': {'batch_size': 4, 'points': 400},
}


def parquet_limits(path):
    """{(Kp, terrain column label): (outcome, speed)} by a pyarrow group-by of the table."""
    import pyarrow.compute as pc

    table = pq.read_table(path)
    keys = ['seat_stiffness_n_m', 'terrain', 'road_class', 'obstacle_height_m']
    with_nulls = pc.CountOptions(mode='all')                   # a null speed is a value here
    grouped = table.group_by(keys).aggregate([
        ('limit_outcome', 'distinct', with_nulls),
        ('ride_limiting_speed_kmh', 'distinct', with_nulls)])
    out = {}
    for row in grouped.to_pylist():
        [outcome] = row['limit_outcome_distinct']          # one limit per design, terrain
        [speed] = row['ride_limiting_speed_kmh_distinct']
        label = row['road_class'] or f"{row['obstacle_height_m']:g} m"
        out[(row['seat_stiffness_n_m'], label)] = (outcome, speed)
    return out


def cell_text(outcome, speed):
    return {'not_reached': '>80', 'exceeded_at_lowest': '<5'}.get(outcome) or f'{speed:.1f}'


def test_summary_is_the_parquet_tables_limits(capsys, tmp_path):
    path = write(tmp_path, SUMMARY_CAMPAIGN)
    result = sweep_json(capsys, path, '--serial', '--out', tmp_path / 'out')
    expected = parquet_limits(tmp_path / 'out' / 'results.parquet')
    summary = result['summary']
    labels = [t['label'] for t in summary['terrains']]
    assert labels == ['C', 'E', 'G', '0.3 m']
    assert [d['design']['seat_stiffness_n_m'] for d in summary['designs']] == [3e4, 2.4e5]
    for design in summary['designs']:
        k = design['design']['seat_stiffness_n_m']
        assert design['label'] == f'Kp {k:g} N/m'
        for label, cell in zip(labels, design['limits'], strict=True):
            outcome, speed = expected[(k, label)]
            assert (cell['outcome'], cell['ride_limiting_speed_kmh']) == (outcome, speed)
            assert cell['text'] == cell_text(outcome, speed)
    outcomes = [o for o, _ in expected.values()]
    assert {'not_reached', 'crossed', 'exceeded_at_lowest'} <= set(outcomes)  # all exercised
    assert summary['counts'] == {
        'limits': 8, 'designs': 2, 'terrains': 4, 'crossed': outcomes.count('crossed'),
        'not_reached': outcomes.count('not_reached'),
        'exceeded_at_lowest': outcomes.count('exceeded_at_lowest'),
        'outside_linear_validity': None}                       # no validity column
    rank = {'not_reached': float('inf'), 'exceeded_at_lowest': float('-inf')}
    for best in summary['best']:
        here = {k: rank.get(o, s) for (k, label), (o, s) in expected.items()
                if label == best['terrain']}
        top = max(here.values())
        assert best['designs'] == [f'Kp {k:g} N/m' for k, v in here.items() if v == top]
    # The terminal shows the same pivot, the best designs and the counts.
    assert main(['sweep', str(path), '--serial', '--out', str(tmp_path / 'out')]) == 0
    text = capsys.readouterr().out.splitlines()
    for k in (3e4, 2.4e5):
        [line] = [t for t in text if t.startswith(f'Kp {k:g} N/m ')]
        cells = line[len(f'Kp {k:g} N/m'):].replace('|', ' ').split()
        assert cells == [cell_text(*expected[(k, label)]) for label in labels]
    assert 'best design per terrain:' in text
    e_best = max((s, k) for (k, label), (o, s) in expected.items() if label == 'E')
    assert f'  class E: {e_best[0]:.1f} km/h, Kp {e_best[1]:g} N/m' in text
    [counts] = [t for t in text if t.startswith('limits: 8 (2 design(s) x 4 terrain(s))')]
    assert (f"{outcomes.count('not_reached')} not reached by 80 km/h" in counts
            and f"{outcomes.count('exceeded_at_lowest')} already over at 5 km/h" in counts
            and "outside the linear model's validity: not assessed" in counts)
    assert any(t.startswith('campaign summary: 8 cases') and 'wall time' in t for t in text)


def test_summary_counts_a_validity_column_when_the_table_has_one(tmp_path, capsys):
    import pyarrow as pa
    from afv_mobility.campaigns import load_campaign
    from afv_mobility.campaigns.summary import VALIDITY_COLUMN, summarise, summary_text
    path = write(tmp_path, SUMMARY_CAMPAIGN)
    sweep_json(capsys, path, '--serial', '--out', tmp_path / 'out')
    table = pq.read_table(tmp_path / 'out' / 'results.parquet')
    # Outside the validity: the stiff seat's limits (as a table with the column would say).
    flags = pa.array([k > 1e5 for k in table.column('seat_stiffness_n_m').to_pylist()])
    summary = summarise(table.append_column(VALIDITY_COLUMN, flags),
                        load_campaign(path).limits)
    assert summary['counts']['outside_linear_validity'] == 4     # 1 design x 4 terrains
    assert "outside the linear model's validity: 4" in summary_text(summary)[-1]


# --scheduler against workers started here as `dask worker` processes: one whose Python
# cannot import the project (a meta-path finder refuses afv_*), one that reports another
# version of it, and two healthy ones, one of which is killed mid-campaign.
WORKER = r'''
import importlib.abc, importlib.metadata, sys
mode, address = sys.argv[1:3]
if mode == 'without-project':
    class Refuse(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.partition('.')[0].startswith('afv_'):
                raise ModuleNotFoundError(f'No module named {name!r}')
    sys.meta_path.insert(0, Refuse())
elif mode == 'other-version':
    real = importlib.metadata.version
    importlib.metadata.version = lambda name: '0.0.1' if name == 'afv-mobility' else real(name)
sys.argv = ['dask-worker', address, '--nthreads', '1', '--no-nanny', '--host', '127.0.0.1',
            '--no-dashboard']
from distributed.cli.dask_worker import main
main()
'''


@pytest.fixture
def scheduler():
    """A scheduler on the loopback (no workers of its own), a client on it, and a function
    starting `dask worker` processes on it (waited for: the scheduler sees them).
    """
    from distributed import Client, LocalCluster
    procs = []
    with LocalCluster(n_workers=0, host='127.0.0.1', dashboard_address='127.0.0.1:0',
                      silence_logs=50) as cluster, Client(cluster) as client:
        def start(mode='healthy', count=1):
            for _ in range(count):
                procs.append(subprocess.Popen(
                    [sys.executable, '-c', WORKER, mode, cluster.scheduler_address],
                    env=dict(os.environ, OPENBLAS_NUM_THREADS='1'),
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            client.wait_for_workers(len(procs), timeout=120)
            return procs[-count:]
        try:
            yield cluster.scheduler_address, client, start
        finally:
            for proc in procs:
                if proc.poll() is None:
                    proc.kill()
                proc.wait(timeout=30)


@pytest.mark.parametrize('mode, says', [
    ('without-project', 'has afv_interfaces not importable, this machine 0.1.0'),
    ('other-version', 'has afv_mobility 0.0.1, this machine 0.1.0'),
])
def test_scheduler_with_workers_of_other_packages_is_refused_before_any_case(
        capsys, tmp_path, scheduler, mode, says):
    address, client, start = scheduler
    start('healthy')
    start(mode)
    path = write(tmp_path, CAMPAIGN)
    out = tmp_path / 'o'
    assert main(['sweep', str(path), '--scheduler', address, '--out', str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert '\n' not in err and err.startswith(f'afv-ride sweep: error: --scheduler {address}: '
                                              'worker tcp://127.0.0.1:')
    assert says in err and 'nothing was run' in err
    assert not list((out / 'parts').glob('part-*'))          # no case ran
    assert not (out / 'results.parquet').exists()


def test_a_worker_killed_mid_campaign_is_said_and_survived(tmp_path, scheduler):
    address, client, start = scheduler
    workers = start('healthy', count=2)
    pids = {pid: worker for worker, pid in client.run(os.getpid).items()}
    # Obstacle limits, one case a batch: 36 tasks of 10-300 ms.
    document = {'name': 'lost', 'axes': {'speed_kmh': [10, 20, 30, 40, 50, 60],
                                         'obstacle_height_m': [0.15, 0.25, 0.35],
                                         'seat_stiffness': [30000, 90000]},
                'limits': {'step_kmh': 2.5}, 'run': {'batch_size': 1}}
    path = write(tmp_path, document)
    parts = tmp_path / 'remote' / 'parts'
    proc = subprocess.Popen([sys.executable, '-m', 'afv_ride.cli.main', 'sweep', str(path),
                             '--scheduler', address, '--out', str(tmp_path / 'remote')],
                            env=dict(os.environ, PYTHONUNBUFFERED='1'),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_a_part(proc, parts, 120.0)
        victim = workers[0]
        victim.kill()                                         # SIGKILL: no goodbye
        victim.wait(timeout=30)
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, stderr
    assert 'campaign lost: 36 cases, 0 already in' in stdout
    lost = [line for line in stderr.splitlines() if 'lost worker' in line]
    assert lost == [f'afv-ride sweep: lost worker {pids[victim.pid]} '
                    f'({lost[0].split("(")[1].split(" ")[0]} batch(es) in progress there run '
                    'again on the others)'], stderr
    one_pass = tmp_path / 'serial'
    assert main(['sweep', str(path), '--serial', '--out', str(one_pass), '--json']) == 0
    assert pq.read_table(tmp_path / 'remote' / 'results.parquet').equals(
        pq.read_table(one_pass / 'results.parquet'))


def test_a_campaign_without_limits_has_no_summary_and_no_map(capsys, tmp_path):
    document = {'axes': {'speed_kmh': [30], 'road_class': ['D']}, 'run': {'points': 200}}
    path = write(tmp_path, document)
    result = sweep_json(capsys, path, '--serial', '--out', tmp_path / 'o')
    assert result['summary'] is None and result['png'] is None
    assert main(['sweep', str(path), '--serial', '--out', str(tmp_path / 'o')]) == 0
    text = capsys.readouterr().out
    assert 'no limits asked' in text and 'ride-limiting speed' not in text
