"""ament_python build of the hdrl_interfaces package (colcon).  For development, the root pyproject.toml
installs the same Python code with one `pip install -e .`."""

from glob import glob

from setuptools import find_packages, setup

package_name = "hdrl_interfaces"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/scenarios", glob(package_name + "/scenarios/*.yaml")),
        # default.yaml: the model config every node loads (hdrl_interfaces.config.default_config_path)
        ("share/" + package_name + "/config", glob(package_name + "/config/*.yaml")),
    ],
    package_data={package_name: ["scenarios/*.yaml", "config/*.yaml"]},
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs test/ with pytest
    zip_safe=True,
    description="What the uav_sim, iot_field and planner nodes agree on: map, parameters, config, scenario, "
                "topics, lockstep records, node runtime",
    license="Apache-2.0",
)
