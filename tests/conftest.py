"""Fixtures that more than one test folder uses (kept small on purpose): the config, the small
scenario, ``write_yaml``.  A folder's own fixtures are in its conftest.py (tests/planner: scenario 1
and its MissionSim; tests/ros: the ROS environment and the ``ros`` marker)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hdrl_planner.config import Config, load_config
from hdrl_planner.scenario import scenario_from_dict

from small_scenario import small_scenario_dict


@pytest.fixture(scope="session")
def core_config() -> Config:
    return load_config()


@pytest.fixture
def small_data() -> dict:
    """A fresh copy of the small scenario's YAML data (tests may modify it)."""
    return small_scenario_dict()


@pytest.fixture
def small_scenario(core_config):
    return scenario_from_dict(small_scenario_dict(), "small.yaml", core_config)


@pytest.fixture
def write_yaml(tmp_path):
    """write_yaml(data, name) -> Path of a YAML file in tmp_path."""

    def _write(data, name: str = "file.yaml") -> Path:
        path = tmp_path / name
        path.write_text(yaml.safe_dump(data, sort_keys=False) if not isinstance(data, str) else data)
        return path

    return _write
