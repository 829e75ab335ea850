"""ament_python build of the hdrl_planner package (colcon).  For development, the root pyproject.toml
installs the same Python code with one `pip install -e .`."""

from glob import glob

from setuptools import find_packages, setup

package_name = "hdrl_planner"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        # planner.yaml (the node's parameter file); default.yaml and the scenarios: hdrl_interfaces
        ("share/" + package_name + "/config", glob("hdrl_planner/config/*.yaml")),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
    ],
    package_data={package_name: ["config/*.yaml", "config/presets/*.yaml", "models/*", "reproduce/*.yaml",
                                 "reproduce/experiments/*.yaml", "reproduce/scenarios/*.yaml"]},
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs test/ with pytest
    zip_safe=True,
    description="Mission logic, rewards, observation, reference and learned policies (TBH-DDPG), planner node, CLI",
    license="Apache-2.0",
    entry_points={"console_scripts": ["planner = hdrl_planner.ros.planner_node:main"]},
)
