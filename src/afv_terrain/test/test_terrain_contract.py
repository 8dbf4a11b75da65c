"""afv_terrain knows the graph's contract (afv_interfaces) and nothing of the vehicle model.

Issue 9: dependencies point afv_interfaces <- afv_terrain; the wheel positions are a terrain
setting (``wheel_positions_m``) that the composed graph and the CLI set from the preset.
"""
import ast
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from afv_terrain.run import PAPER_WHEEL_POSITIONS_M, TerrainSettings, plan_run
from afv_terrain.wheels import SamplingError

PACKAGE = Path(__file__).resolve().parents[1] / 'afv_terrain'
CONFIG = PACKAGE.parent / 'config' / 'terrain.yaml'


def _imported_modules(path: Path) -> list[tuple[int, str]]:
    """Every module ``path`` imports (import, from-import, importlib.import_module('...'))."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
        elif (isinstance(node, ast.Call) and getattr(node.func, 'attr', getattr(
                node.func, 'id', None)) in ('import_module', '__import__') and node.args
              and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
            found.append((node.lineno, node.args[0].value))
    return found


def test_the_package_imports_nothing_of_afv_dynamics():
    sources = sorted(PACKAGE.rglob('*.py'))
    assert len(sources) > 10, sources
    offending = [f'{path.relative_to(PACKAGE.parent)}:{line}: {module}'
                 for path in sources for line, module in _imported_modules(path)
                 if module.split('.')[0] == 'afv_dynamics']
    assert not offending, offending


def test_the_import_check_finds_an_import(tmp_path):
    # The check above can fail: it sees each way of importing the model package.
    probe = tmp_path / 'probe.py'
    probe.write_text('import afv_dynamics.model\nfrom afv_dynamics import names\n'
                     "importlib.import_module('afv_dynamics.stream')\n")
    assert [m for _, m in _imported_modules(probe)] == [
        'afv_dynamics.model', 'afv_dynamics', 'afv_dynamics.stream']


@pytest.mark.ros
def test_the_terrain_node_loads_without_the_model_package():
    code = ('import sys; import afv_terrain.run, afv_terrain.nodes.terrain_node; '
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'afv_dynamics'))")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == '[]'


def test_default_wheel_positions_are_the_paper_presets():
    from afv_dynamics.model.params import load_preset  # the oracle: the model's preset
    paper = load_preset('paper').vehicle.wheel_positions
    assert PAPER_WHEEL_POSITIONS_M == tuple(paper)
    assert TerrainSettings().wheel_positions_m == tuple(paper)
    shipped = yaml.safe_load(CONFIG.read_text())['/**']['ros__parameters']
    assert tuple(shipped['wheel_positions_m']) == tuple(paper)
    assert 'model_preset' not in shipped


def test_wheel_positions_set_the_lags():
    # Two wheels 1.5 m apart at 36 km/h (10 m/s): the rear one sees the road 0.15 s later.
    run = plan_run(TerrainSettings(speed_kmh=36.0, wheel_positions_m=(0.5, -1.0)))
    assert run.sampler.wheel_count == 2
    assert run.sampler.lags.tolist() == pytest.approx([0.0, 0.15])


def test_wheel_positions_front_first_or_refused():
    with pytest.raises(SamplingError, match='wheel_positions'):
        plan_run(TerrainSettings(wheel_positions_m=(-1.0, 1.0)))
