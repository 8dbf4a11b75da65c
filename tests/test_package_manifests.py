"""Every package.xml declares what its Python code imports, and every library is pinned.

Each import of a package's modules (also those inside functions) is sorted into: the
standard library, a package of this project, a ROS package of the Jazzy wheels, or a
third-party library. A library must be known here (its rosdep key and its requirement name),
declared in the package's manifest and pinned in requirements.txt; an import that is none
of these fails the test, naming the module, so a new dependency cannot slip in unnoticed.
"""
import ast
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'src'
#: Every package of the project (a folder of src/ with a package.xml).
PACKAGES = sorted(manifest.parent.name for manifest in SRC.glob('*/package.xml'))
#: ROS 2 packages (from the Jazzy wheels): declared by their own name.
ROS_PACKAGES = {'rclpy', 'std_msgs', 'sensor_msgs', 'geometry_msgs', 'diagnostic_msgs',
                'std_srvs', 'rcl_interfaces', 'builtin_interfaces', 'rosgraph_msgs',
                'rosidl_runtime_py'}
#: Third-party libraries: import name -> (rosdep key, requirement name in requirements.txt).
LIBRARIES = {
    'numpy': ('python3-numpy', 'numpy'),
    'scipy': ('python3-scipy', 'scipy'),
    'yaml': ('python3-yaml', 'PyYAML'),
    'matplotlib': ('python3-matplotlib', 'matplotlib'),
    'tqdm': ('python3-tqdm', 'tqdm'),
    'rosbags': ('python3-rosbags-pip', 'rosbags'),
    'mcap': ('python3-mcap-pip', 'mcap'),
    'mcap_ros2': ('python3-mcap-ros2-support-pip', 'mcap-ros2-support'),
    'pymoo': ('python3-pymoo-pip', 'pymoo'),
    'foxglove': ('python3-foxglove-sdk-pip', 'foxglove-sdk'),
    'pyarrow': ('python3-pyarrow-pip', 'pyarrow'),
    'dask': ('python3-dask-pip', 'dask'),
    'distributed': ('python3-distributed-pip', 'distributed'),
    'threadpoolctl': ('python3-threadpoolctl', 'threadpoolctl'),
    'ruamel': ('python3-ruamel.yaml', 'ruamel.yaml'),
    'zstandard': ('python3-zstandard', 'zstandard'),
    'backports': ('python3-backports-zstd-pip', 'backports.zstd'),
    'websockets': ('python3-websockets', 'websockets'),
}
#: Standard-library modules of a later Python than 3.11 that the code tries first
#: (``compression.zstd`` of 3.14, with ``backports.zstd`` as the fallback).
LATER_STDLIB = {'compression'}


def imports_of(package_dir: Path) -> dict[str, set[str]]:
    """Top-level module -> the files of the package (not its tests) that import it."""
    found: dict[str, set[str]] = {}
    for path in (package_dir / package_dir.name).rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                roots = [alias.name.split('.')[0] for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                roots = [node.module.split('.')[0]]
            else:
                continue
            for root in roots:
                found.setdefault(root, set()).add(str(path.relative_to(SRC)))
    return found


def declared(package: str) -> set[str]:
    manifest = ET.parse(SRC / package / 'package.xml').getroot()
    return {e.text for tag in ('depend', 'exec_depend') for e in manifest.iter(tag)}


def pinned() -> set[str]:
    names = set()
    for line in (ROOT / 'requirements.txt').read_text().splitlines():
        match = re.match(r'^([A-Za-z0-9_.\-]+)==', line.strip())
        if match:
            names.add(match.group(1).lower().replace('_', '-'))
    return names


def test_every_package_is_found():
    assert {'afv_interfaces', 'afv_dynamics', 'afv_terrain', 'afv_seat_opt',
            'afv_ride'} <= set(PACKAGES)


@pytest.mark.parametrize('package', PACKAGES)
def test_manifest_declares_every_import(package):
    manifest = ET.parse(SRC / package / 'package.xml').getroot()
    assert manifest.get('format') == '3' and manifest.findtext('name') == package
    assert manifest.find('export/build_type').text == 'ament_python'
    found = imports_of(SRC / package)
    unknown = {root: sorted(files) for root, files in found.items()
               if root not in sys.stdlib_module_names and root not in LATER_STDLIB
               and root not in ROS_PACKAGES and root not in LIBRARIES
               and root not in PACKAGES and root != '__future__'}
    assert not unknown, (f'{package} imports modules this test does not know: {unknown}; '
                         'add each to LIBRARIES (rosdep key, requirement) and declare it')
    needed = {root for root in found if root in ROS_PACKAGES or
              (root in PACKAGES and root != package)}
    needed |= {LIBRARIES[root][0] for root in found if root in LIBRARIES}
    missing = needed - declared(package)
    assert not missing, f'{package}/package.xml lacks {sorted(missing)}'


@pytest.mark.parametrize('package', PACKAGES)
def test_every_imported_library_is_pinned(package):
    wanted = {LIBRARIES[root][1] for root in imports_of(SRC / package) if root in LIBRARIES}
    missing = {name for name in wanted if name.lower().replace('_', '-') not in pinned()}
    assert not missing, f'requirements.txt pins no version of {sorted(missing)} ({package})'


def test_the_known_libraries_are_tested_for_real():
    """The table above is not a blanket: an unknown import does fail the check."""
    assert 'no_such_library' not in LIBRARIES and 'no_such_library' not in sys.stdlib_module_names


#: The package graph: which project packages each one may run with (exec_depend).
ALLOWED = {'afv_interfaces': set(),
           'afv_terrain': {'afv_interfaces'},
           'afv_dynamics': {'afv_interfaces'},
           'afv_seat_opt': {'afv_interfaces', 'afv_dynamics', 'afv_terrain'},
           'afv_data': {'afv_interfaces', 'afv_dynamics'},
           'afv_mobility': {'afv_interfaces', 'afv_dynamics', 'afv_terrain', 'afv_seat_opt'},
           'afv_ride': {'afv_interfaces', 'afv_dynamics', 'afv_terrain', 'afv_seat_opt',
                        'afv_data', 'afv_mobility'}}


@pytest.mark.parametrize('package', PACKAGES)
def test_dependencies_point_one_way(package):
    assert package in ALLOWED, f'{package}: say in ALLOWED which packages it may use'
    project = {r for r in set(imports_of(SRC / package)) | declared(package)
               if r.startswith('afv_')}
    assert project - {package} <= ALLOWED[package], (
        f'{package} imports or depends on {sorted(project - {package} - ALLOWED[package])}')
