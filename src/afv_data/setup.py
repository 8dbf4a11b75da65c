from setuptools import find_packages, setup

package_name = 'afv_data'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={'': ['*.yaml', '*.csv', '*.json', 'data/*.csv', 'data/*.json']},
    include_package_data=True,
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AFV Ride developers',
    maintainer_email='afv-ride@example.com',
    description=('AFV Ride recordings without a running graph: rosbag2 MCAP bags (write, '
                 'read, recover, re-index), DAQ accelerometer import and conditioning, '
                 'replay scheduling, signal comparison, end-of-run figures of a ride '
                 'bag.'),
    license='Apache-2.0',
    tests_require=['pytest'],
)
