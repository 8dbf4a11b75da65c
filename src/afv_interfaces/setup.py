from setuptools import find_packages, setup

package_name = 'afv_interfaces'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    # The Fast DDS loopback profile every executable points DDS at (executables.py).
    package_data={package_name: ['fastdds_loopback.xml']},
    include_package_data=True,
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AFV Ride developers',
    maintainer_email='afv-ride@example.com',
    description='The AFV Ride graph contract: topic/service/node names and QoS, the run/exit '
                'helper, the DDS loopback profile, message and test helpers, and typed '
                'settings specs with their ROS parameter declarations.',
    license='Apache-2.0',
    tests_require=['pytest'],
)
