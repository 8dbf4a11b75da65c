"""The colcon workspace builds every ament_python package of src/; installed executables run."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros     # colcon and the ROS 2 wheels: CPython 3.11 here

REPO = Path(__file__).resolve().parents[1]
COLCON = Path(sys.executable).parent / 'colcon'
#: Every package of the project (a folder of src/ with a package.xml).
PACKAGES = sorted(manifest.parent.name for manifest in (REPO / 'src').glob('*/package.xml'))
EXECUTABLES = {
    'afv_dynamics': ['dynamics_node'],
    'afv_terrain': ['terrain_node'],
    'afv_seat_opt': ['seat_optimiser_node'],
    'afv_ride': ['afv-ride', 'recorder_node', 'daq_replay_node'],
}


def test_colcon_build_installs_runnable_executables(tmp_path):
    build = subprocess.run(
        [str(COLCON), '--log-base', str(tmp_path / 'log'), 'build',
         '--build-base', str(tmp_path / 'build'), '--install-base', str(tmp_path / 'install')],
        cwd=REPO / 'ros2_ws', capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stdout + build.stderr
    assert f'Summary: {len(PACKAGES)} packages finished' in build.stdout, build.stdout
    install = tmp_path / 'install'
    site = [str(p) for p in sorted(install.glob('*/lib/python3.11/site-packages'))]
    # Only the installed copies, not the editable sources (PYTHONPATH comes first).
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(site),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    for package in PACKAGES:
        assert (install / package / 'share' / package / 'package.xml').is_file()
    # ros2 launch afv_ride ride.launch.xml finds it here (src/afv_ride/test/test_launch_file.py
    # checks what it names), with the recorder's parameter file beside the others.
    assert (install / 'afv_ride' / 'share' / 'afv_ride' / 'launch' / 'ride.launch.xml').is_file()
    assert (install / 'afv_ride' / 'share' / 'afv_ride' / 'config' / 'recorder.yaml').is_file()
    for package, names in EXECUTABLES.items():
        for name in names:
            exe = install / package / 'lib' / package / name
            assert exe.is_file(), exe
            run = subprocess.run([str(exe), '--help'], env=env, capture_output=True, text=True,
                                 timeout=60)
            assert run.returncode == 0 and 'usage:' in run.stdout, (name, run.stderr)
    # The installed tree carries its data (presets): modes works from it alone.
    modes = subprocess.run([str(install / 'afv_ride' / 'lib' / 'afv_ride' / 'afv-ride'),
                            'modes', '--preset', 'plausible', '--json'], env=env,
                           capture_output=True, text=True, timeout=60)
    assert modes.returncode == 0, modes.stderr
    listing = json.loads(modes.stdout)
    assert {'frequency_hz', 'damping_ratio', 'dominant_dof'} <= set(listing[0])
    probe = subprocess.run([sys.executable, '-c',
                            'import afv_dynamics; print(afv_dynamics.__file__)'],
                           env=env, capture_output=True, text=True)
    assert str(install) in probe.stdout
    # ... and the loopback Fast DDS profile, which the installed executables point DDS at
    profile = subprocess.run([sys.executable, '-m', 'afv_interfaces.executables'], env=dict(
        env, FASTRTPS_DEFAULT_PROFILES_FILE=''), capture_output=True, text=True)
    assert f"FASTRTPS_DEFAULT_PROFILES_FILE={install}" in profile.stdout, profile.stdout
