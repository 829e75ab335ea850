"""ament_python build of the uav_sim package (colcon).  For development, the root pyproject.toml
installs the same Python code with one `pip install -e .`."""

from glob import glob

from setuptools import find_packages, setup

package_name = "uav_sim"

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
    description="UAV simulator core (grid world, kinematics, energy eq. 7) and its ROS 2 node",
    license="Apache-2.0",
    entry_points={"console_scripts": ["uav_sim_node = uav_sim.node:main"]},
)
