"""Every package.xml declares what its Python code imports (ROS packages and libraries)."""
import ast
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / 'src'
ROS_PACKAGES = {'rclpy', 'std_msgs', 'sensor_msgs', 'geometry_msgs', 'diagnostic_msgs',
                'std_srvs', 'rcl_interfaces', 'builtin_interfaces', 'rosgraph_msgs',
                'afv_interfaces', 'afv_dynamics', 'afv_terrain', 'afv_seat_opt', 'afv_ride'}
LIBRARIES = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
             'matplotlib': 'python3-matplotlib', 'tqdm': 'python3-tqdm',
             'rosbags': 'python3-rosbags-pip', 'mcap': 'python3-mcap-pip',
             'mcap_ros2': 'python3-mcap-ros2-support-pip', 'pymoo': 'python3-pymoo-pip',
             'foxglove': 'python3-foxglove-sdk-pip'}


def imported_roots(package_dir: Path) -> set[str]:
    roots = set()
    for path in (package_dir / package_dir.name).rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                roots.update(alias.name.split('.')[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                roots.add(node.module.split('.')[0])
    return roots


@pytest.mark.parametrize('package', ['afv_interfaces', 'afv_dynamics', 'afv_terrain',
                                     'afv_seat_opt', 'afv_ride'])
def test_manifest_declares_every_import(package):
    package_dir = SRC / package
    manifest = ET.parse(package_dir / 'package.xml').getroot()
    assert manifest.get('format') == '3' and manifest.findtext('name') == package
    declared = {e.text for tag in ('depend', 'exec_depend') for e in manifest.iter(tag)}
    roots = imported_roots(package_dir)
    needed = {r for r in roots if r in ROS_PACKAGES and r != package}
    needed |= {LIBRARIES[r] for r in roots if r in LIBRARIES}
    assert needed <= declared, f'{package}/package.xml lacks {sorted(needed - declared)}'
    assert manifest.find('export/build_type').text == 'ament_python'


#: Issue 9's package graph: which project packages each one may run with (exec_depend).
ALLOWED = {'afv_interfaces': set(),
           'afv_terrain': {'afv_interfaces'},
           'afv_dynamics': {'afv_interfaces'},
           'afv_seat_opt': {'afv_interfaces', 'afv_dynamics', 'afv_terrain'},
           'afv_ride': {'afv_interfaces', 'afv_dynamics', 'afv_terrain', 'afv_seat_opt'}}


@pytest.mark.parametrize('package', sorted(ALLOWED))
def test_dependencies_point_one_way(package):
    package_dir = SRC / package
    manifest = ET.parse(package_dir / 'package.xml').getroot()
    declared = {e.text for tag in ('depend', 'exec_depend') for e in manifest.iter(tag)}
    project = {r for r in imported_roots(package_dir) | declared if r.startswith('afv_')}
    assert project - {package} <= ALLOWED[package], (
        f'{package} imports or depends on {sorted(project - {package} - ALLOWED[package])}')
