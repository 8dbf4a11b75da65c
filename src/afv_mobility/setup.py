from setuptools import find_packages, setup

package_name = 'afv_mobility'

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
    description=('AFV Ride mobility numerics without a running graph: ride-limiting '
                 'speeds (NRMM 6 W absorbed power, 2.5 g over obstacles), seat designs '
                 'for them, campaigns on Dask and mobility maps.'),
    license='Apache-2.0',
    tests_require=['pytest'],
)
