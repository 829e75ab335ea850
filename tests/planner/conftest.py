"""Fixtures of the planner tests: scenario 1 and a fresh MissionSim on it."""

from __future__ import annotations

import copy

import pytest

from hdrl_planner.mission import MissionSim
from hdrl_planner.scenario import load_scenario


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
