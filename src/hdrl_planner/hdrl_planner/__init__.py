"""Hierarchical DRL planner for UAV data collection (TBH-DDPG): mission logic, rewards,
observation, policies, Gymnasium environments and the ``hdrl`` CLI.  Imports no rclpy."""

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent

__version__ = "0.1.0"
