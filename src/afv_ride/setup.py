from glob import glob

from setuptools import find_packages, setup

package_name = 'afv_ride'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={'': ['*.yaml', '*.csv', '*.json', 'presets/*.yaml', 'data/*.csv', 'data/*.json']},
    include_package_data=True,
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        (f'share/{package_name}/config', glob('config/*.yaml')),
        (f'share/{package_name}/launch', glob('launch/*.launch.xml')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AFV Ride developers',
    maintainer_email='afv-ride@example.com',
    description='Bring-up of the AFV Ride graph: the afv-ride command-line tool, the composed '
                'graph, its nodes (recorder, DAQ replay, live view) and the Foxglove live view; '
                'the numerics it drives live in afv_data and afv_mobility.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'afv-ride = afv_ride.entry_points:afv_ride',
            'recorder_node = afv_ride.entry_points:recorder_node',
            'daq_replay_node = afv_ride.entry_points:daq_replay_node',
            'live_view = afv_ride.entry_points:live_view',
        ],
    },
)
