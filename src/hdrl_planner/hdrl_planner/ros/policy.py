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

from hdrl_interfaces.config import Config, ConfigError
from hdrl_interfaces.inputs import short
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


def load_policy(name: str, model_path: str = "", config: Config | None = None, scenario=None) -> Policy:
    """The policy called ``name`` (see the module docstring); ConfigError for a bad name or path.
    With ``scenario``, a policy that has ``check_scenario(scenario, config)`` (trained actors) is
    checked against it at once: a model for another node count fails here, before any mission."""
    if _LOADERS.get(name) is _learned:  # not a model, or one for another scenario: refused before torch loads
        from ..learning.actors_file import check_actors_fit, read_actors_meta
        from ..learning.default_model import default_model_path

        path = model_path or default_model_path()
        if scenario is not None:
            check_actors_fit(path, scenario, config or Config())
        else:
            read_actors_meta(path)
    policy = _load_policy(name, model_path, config or Config())
    check = getattr(policy, "check_scenario", None)
    if scenario is not None and check is not None:
        check(scenario, config or Config())
    return policy


def _load_policy(name: str, model_path: str, config: Config) -> Policy:
    if name in POLICIES:
        if model_path:
            raise ConfigError([f"policy {name}: a reference policy takes no model_path (got {short(model_path)})"])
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
            raise ConfigError([f"policy {short(name)}: cannot load {module}:{attr}: {str(exc)[:200]}"]) from None
        return factory(model_path, config)
    raise ConfigError([f"policy {short(name)}: unknown; choose one of {', '.join(policy_names())} "
                       "or give package.module:factory"])


def check_launch_inputs(scenario: str | None, config_path: str | None, overrides: list[str], policy: str | None,
                        model_path: str | None) -> None:
    """``hdrl bringup``'s own arguments, checked before anything starts or is written: the config
    and overrides, the scenario, and a learned policy's model against the scenario (ConfigError).
    Values left to the params file are checked by the nodes themselves."""
    from hdrl_interfaces.config import load_config
    from hdrl_interfaces.scenario import load_scenario

    config = load_config(config_path or None, overrides or [])
    sc = load_scenario(scenario, config) if scenario is not None else None
    if (policy is not None and policy in _LOADERS) or (policy is None and model_path):
        load_policy(policy or "learned", model_path or "", config, sc)
