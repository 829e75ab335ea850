"""``load_policy(name, model_path)``: the policies the planner node can run.

A policy is anything with the :class:`~hdrl_planner.policies.Policy` interface --
``reset(sim, seed)``, ``option(sim) -> int`` once per flight period, ``split(sim) -> Hz array``
once per slot -- reading the sim like the reference policies do (``sim.upper_features()``,
``sim.slot_channel``, ``sim.field.remaining_mb`` ...).  It works unchanged over the direct and the
ROS backends.

Names:

* ``hover``, ``random``, ``greedy``: the reference policies (``model_path`` must be empty);
* ``learned`` (aliases ``model``, ``trained``): trained actors from ``model_path`` (default: the
  shipped model) via :class:`hdrl_planner.learning.agents.LearnedPolicy`;
* any name added with :func:`register_policy_loader`;
* ``package.module:factory``: ``factory(model_path, config)`` returns the policy (plug-in hook).
"""

from __future__ import annotations

import importlib
from typing import Callable

from ..config import Config, ConfigError
from ..policies import POLICIES, Policy, make_policy

PolicyLoader = Callable[[str, Config], Policy]
_LOADERS: dict[str, PolicyLoader] = {}


def register_policy_loader(name: str, loader: PolicyLoader) -> None:
    """Make ``load_policy(name, model_path)`` call ``loader(model_path, config)``."""
    _LOADERS[name] = loader


def _learned(model_path: str, config: Config) -> Policy:
    from ..learning.agents import LearnedPolicy
    from ..learning.default_model import default_model_path

    return LearnedPolicy.load(model_path or default_model_path(), config.agent)


for _alias in ("learned", "model", "trained"):
    register_policy_loader(_alias, _learned)


def policy_names() -> list[str]:
    return [*POLICIES, *sorted(_LOADERS)]


def load_policy(name: str, model_path: str = "", config: Config | None = None) -> Policy:
    """The policy called ``name`` (see the module docstring); ConfigError for a bad name or path."""
    config = config or Config()
    if name in POLICIES:
        if model_path:
            raise ConfigError([f"policy {name}: a reference policy takes no model_path (got {model_path!r})"])
        return make_policy(name)
    if name in _LOADERS:
        try:
            return _LOADERS[name](model_path, config)
        except FileNotFoundError as exc:
            raise ConfigError([f"policy {name}: {exc}"]) from None
    if ":" in name:
        module, _, attr = name.partition(":")
        try:
            factory = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError) as exc:
            raise ConfigError([f"policy {name}: cannot load {module}:{attr}: {exc}"]) from None
        return factory(model_path, config)
    raise ConfigError([f"policy {name!r}: unknown; choose one of {', '.join(policy_names())} "
                       "or give package.module:factory"])
