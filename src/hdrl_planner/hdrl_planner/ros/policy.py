"""Old home of the policy registry: re-exports :mod:`hdrl_planner.policies`, its one home
(``load_policy``, ``register_policy_loader``, ``policy_names``)."""

from ..policies import PolicyLoader, load_policy, loads_model, policy_names, register_policy_loader  # noqa: F401
