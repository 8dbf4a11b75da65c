"""Every module of the core imports with ROS 2 blocked.

The modules are those the `core-without-ros` contract of `.importlinter` names (with every
module below them, found on disk), so the list lives once. They are imported in a fresh
interpreter in which rclpy and the ROS message packages cannot be imported at all: a core
module that began to need ROS fails here, under Python 3.11 (where ROS exists) and under
3.12 (where it does not, and a ModuleNotFoundError in a test would read as a skip).
"""
from __future__ import annotations

import configparser
import json
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CONTRACT = 'importlinter:contract:core-without-ros'

#: Run in the child: a finder first on sys.meta_path refuses the forbidden top-level names.
CHILD = '''
import importlib, importlib.abc, json, sys
forbidden, modules = json.loads(sys.argv[1])
class Blocked(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in forbidden:
            raise ModuleNotFoundError(f'blocked: {name}', name=name)
        return None
sys.meta_path.insert(0, Blocked())
failed = {}
for module in modules:
    try:
        importlib.import_module(module)
    except Exception as exc:
        failed[module] = f'{type(exc).__name__}: {exc}'
print(json.dumps(failed))
'''


def _contract() -> tuple[list[str], list[str]]:
    config = configparser.ConfigParser()
    config.read(ROOT / '.importlinter')
    section = config[CONTRACT]
    return section['source_modules'].split(), section['forbidden_modules'].split()


def _with_submodules(names: list[str]) -> list[str]:
    found = []
    for name in names:
        package, _, rest = name.partition('.')
        path = ROOT / 'src' / package / package / Path(*rest.split('.')) if rest else \
            ROOT / 'src' / package / package
        found.append(name)
        if path.is_dir():
            found += [m.name for m in pkgutil.walk_packages([str(path)], prefix=name + '.')]
    return sorted(set(found))


def _import_all(modules: list[str], forbidden: list[str]) -> dict[str, str]:
    result = subprocess.run([sys.executable, '-c', CHILD, json.dumps([forbidden, modules])],
                            capture_output=True, text=True, timeout=600,
                            env=dict(os.environ, MPLBACKEND='Agg'))
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


def test_the_contract_covers_the_numerical_core():
    sources, forbidden = _contract()
    assert {'afv_dynamics.model', 'afv_data', 'afv_mobility',
            'afv_terrain.profiles'} <= set(sources)
    assert 'rclpy' in forbidden
    assert len(_with_submodules(sources)) > 100


def test_every_core_module_imports_without_ros():
    sources, forbidden = _contract()
    failed = _import_all(_with_submodules(sources), forbidden)
    assert not failed, f'{len(failed)} core module(s) need ROS 2: {failed}'


def test_the_block_does_catch_a_module_that_needs_ros():
    """The child refuses rclpy: a ROS module of the project fails to import there."""
    failed = _import_all(['afv_interfaces.qos'], ['rclpy'])
    assert 'afv_interfaces.qos' in failed and 'blocked: rclpy' in failed['afv_interfaces.qos']
