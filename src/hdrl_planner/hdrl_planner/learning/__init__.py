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

from .actions import bandwidth_ratios, select_option, split_joint_scores
from .buffer import ReplayBuffer
from .ddpg import DDPGConfig, DDPGLearner, table4_lower, table4_upper
from .encoder import ObservationEncoder
from .networks import make_action_transform, mlp_actor
from .polyak import polyak_update, soft_update
from .sac import SACConfig, SACLearner
from .utils import make_adam, set_single_thread

__all__ = [
    "DDPGConfig", "DDPGLearner", "ObservationEncoder", "ReplayBuffer", "SACConfig", "SACLearner",
    "bandwidth_ratios", "cost_table", "make_action_transform", "make_adam", "mlp_actor",
    "polyak_update", "select_option", "set_single_thread", "soft_update", "split_joint_scores",
    "table4_lower", "table4_upper",
]


def __getattr__(name: str):
    # Lazy, so that ``python -m hdrl_planner.learning.cost`` does not import the module twice.
    if name == "cost_table":
        from .cost import cost_table

        return cost_table
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
