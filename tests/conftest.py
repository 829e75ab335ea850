"""Shared fixtures for the simulator-core tests (kept small on purpose; ROS fixtures live elsewhere)."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from hdrl_planner.config import Config, load_config
from hdrl_planner.mission import MissionSim
from hdrl_planner.scenario import load_scenario, scenario_from_dict

# A 5x5 scenario small enough to reason about by hand.  Rows north to south (first row is y = 4).
#   T at (0, 0), L at (3, 4): d_re from the start = sqrt(3^2 + 4^2) = 5 cells exactly;
#   fewest moves from (0, 0) to (3, 4) = 3 + 4 = 7 (no obstacle on the way).
SMALL_MAP = [
    "...L.",  # y=4
    ".....",  # y=3
    "..C..",  # y=2  C at (2, 2)
    ".F...",  # y=1  F at (1, 1)
    "T....",  # y=0
]


def small_scenario_dict() -> dict:
    return {
        "name": "small",
        "map": list(SMALL_MAP),
        "iot_nodes": [{"cell": [2, 0], "data_mb": 10}, {"cell": [4, 3], "data_mb": 20}],
        "jammers": [{"cell": [4, 0]}],
    }


@pytest.fixture(scope="session")
def core_config() -> Config:
    return load_config()


@pytest.fixture(scope="session")
def core_scenario1(core_config):
    return load_scenario(1, core_config)


@pytest.fixture(scope="session")
def _core_sim1_prototype(core_scenario1, core_config) -> MissionSim:
    return MissionSim(core_scenario1, core_config)  # the LoS table makes this the slow part


@pytest.fixture
def core_sim1(_core_sim1_prototype) -> MissionSim:
    """A fresh, never-reset MissionSim on scenario 1 (a deep copy of one built per session)."""
    return copy.deepcopy(_core_sim1_prototype)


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
