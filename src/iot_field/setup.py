"""ament_python build of the iot_field package (colcon).  For development, the root pyproject.toml
installs the same Python code with one `pip install -e .`."""

from glob import glob

from setuptools import find_packages, setup

package_name = "iot_field"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        # the node's parameter file, found through the ament index (hdrl_planner.ros.graph.params_file)
        ("share/" + package_name + "/config", glob(package_name + "/config/*.yaml")),
    ],
    package_data={package_name: ["config/*.yaml"]},
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs test/ with pytest
    zip_safe=True,
    description="IoT field core (data, channel eqs. 1-5, jammers, collection eq. 8) and its ROS 2 node",
    license="Apache-2.0",
    entry_points={"console_scripts": ["iot_field_node = iot_field.node:main"]},
)
