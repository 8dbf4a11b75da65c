from glob import glob

from setuptools import find_packages, setup

package_name = 'afv_dynamics'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={'': ['*.yaml', '*.csv', '*.json', 'presets/*.yaml', 'data/*.csv',
                       'data/*.json']},
    include_package_data=True,
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        (f'share/{package_name}/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AFV Ride developers',
    maintainer_email='afv-ride@example.com',
    description='28-state vehicle-occupant ride model (10-dof in-plane AFV + crew seat + '
                '4-dof seated human), ISO 2631-1 comfort metrics, and the dynamics node.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'dynamics_node = afv_dynamics.entry_points:dynamics_node',
        ],
    },
)
