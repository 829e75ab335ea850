"""ROS-free, environment-free learning library (section 3.3 of the paper; MODEL.md 8-9).

* :class:`ReplayBuffer` - float32 ring buffer of (obs, action, reward, next_obs, done);
* :class:`DDPGLearner` / :class:`DDPGConfig` - every DDPG level (TBH upper/lower, TBJN, TDMA);
* :class:`SACLearner` / :class:`SACConfig` - TBH-SAC levels (discrete and squashed Gaussian);
* :class:`ObservationEncoder` - the frozen global/local CNN of section 3.1;
* :func:`cost_table` - the Table 5 network cost columns;
* :func:`polyak_update` - eq. (17);
* :func:`select_option`, :func:`bandwidth_ratios`, :func:`split_joint_scores` - actor output to
  executed option / bandwidth split.

Learners call :func:`set_single_thread` (``torch.set_num_threads(1)``) on construction by default.
Nothing here imports rclpy or the simulator.
"""

import importlib

# Lazy exports (PEP 562): `import hdrl_planner.learning` does not import torch, so the CLI starts fast.
_EXPORTS = {
    "bandwidth_ratios": "actions",
    "select_option": "actions",
    "split_joint_scores": "actions",
    "ReplayBuffer": "buffer",
    "cost_table": "cost",
    "format_table": "cost",
    "DDPGConfig": "ddpg",
    "DDPGLearner": "ddpg",
    "table4_lower": "ddpg",
    "table4_upper": "ddpg",
    "ObservationEncoder": "encoder",
    "make_action_transform": "networks",
    "mlp_actor": "networks",
    "polyak_update": "polyak",
    "soft_update": "polyak",
    "SACConfig": "sac",
    "SACLearner": "sac",
    "make_adam": "utils",
    "set_single_thread": "utils",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
