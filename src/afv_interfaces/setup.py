from setuptools import find_packages, setup

package_name = 'afv_interfaces'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AFV Ride developers',
    maintainer_email='afv-ride@example.com',
    description='The AFV Ride graph contract: typed settings specs (one source for defaults, '
                'units, ranges) and their ROS parameter declarations.',
    license='Apache-2.0',
    tests_require=['pytest'],
)
