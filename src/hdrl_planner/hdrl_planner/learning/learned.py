"""Trained actors as a planner: :class:`LearnedPolicy`, the shipped model (:func:`default_model_path`)
and :func:`load`, the ``learned`` entry of the policy registry (:mod:`hdrl_planner.policies`).

An actors file is what :meth:`HierarchicalAgent.export_actors` wrote; :mod:`.actors_file` checks
it without torch first, so a file that is not a model, or a model for another scenario, is refused
before torch is imported (importing this module does not import it either).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from hdrl_interfaces.config import IMAGE_NODES, AgentConfig, Config, ConfigError, LevelConfig
from hdrl_interfaces.inputs import short
from .actors_file import (SHIPPED_7_NODES, check_actors_fit, describe_actors, fit_hint, fit_problem,
                          flies_any_node_count, node_count_note, read_actors_meta, shipped_planner_model)
from .algorithms import Dims, make_agent
from .features import FieldSettings, StateEncoder

#: The shipped 7-node model: TBH-DDPG actors (default preset) trained on randomised layouts (see
#: models/README.md); the shipped planner flies it below MANY_NODES_FROM nodes, and
#: ``tbh_ddpg_many_nodes.pt`` (trained over 3 to 32 nodes) from there on.
DEFAULT_MODEL = SHIPPED_7_NODES


def default_model_path(num_nodes: int | None = None) -> Path:
    """The shipped planner's model for a scenario of ``num_nodes`` nodes (:func:`.actors_file.shipped_planner_model`)."""
    path = shipped_planner_model(num_nodes)
    if not path.exists():
        raise FileNotFoundError(f"the shipped model {path} is missing; train one with `hdrl train` "
                                "or pass a model path")
    return path


def load(model_path: str, config: Config, scenario=None) -> LearnedPolicy:
    """The policy registry's loader of ``learned`` (aliases ``model``, ``trained``): the actors at
    ``model_path`` (default: the shipped planner for the scenario's node count,
    :func:`default_model_path`).  With ``scenario``, a model that cannot fly it is refused
    (ConfigError) before torch loads."""
    path = model_path or default_model_path(scenario.num_nodes if scenario is not None else None)
    if scenario is not None:
        check_actors_fit(path, scenario, config)
    else:
        read_actors_meta(path)
    return LearnedPolicy.load(path, config.agent)


def _lower_actor_arch(actors: dict[str, Any]) -> str:
    """``agent.lower_actor`` of an actors file: its ``lower_actor_arch`` entry, else read off the
    lower actor's weights (a PerNodeActor has ``embed``/``mix``/``score`` layers)."""
    if "lower_actor_arch" in actors:
        return str(actors["lower_actor_arch"])
    return "per_node" if "embed.weight" in (actors.get("lower_actor") or {}) else "mlp"


def trained_layout_nodes(actors: dict[str, Any]) -> tuple[int, ...]:
    """``agent.random_layout_nodes`` of an actors file (an older file: 7, as it was trained)."""
    counts = actors.get("random_layout_nodes", [IMAGE_NODES])
    if not isinstance(counts, list) or not counts or not all(type(n) is int and n >= 1 for n in counts):
        raise ValueError(f"random_layout_nodes must be a list of node counts, got {short(counts)}")
    return tuple(counts)


def trained_agent_settings(actors: dict[str, Any]) -> dict[str, Any]:
    """The ``agent.`` settings an actors file was trained with that fix its networks and what their
    inputs mean: hidden size, input sets, actor kinds, SAC's lower action scale and the field terms
    (:class:`.features.FieldSettings`).  A planner flies with them (:class:`LearnedPolicy`) and a
    fine-tuning (``hdrl train --init-from``) trains with them."""
    return {"hidden_size": int(actors["hidden"]), "sac_lower_action_scale": float(actors["sac_lower_action_scale"]),
            "upper_inputs": str(actors.get("upper_inputs", "maps")),
            "lower_inputs": str(actors.get("lower_inputs", "maps")),
            "lower_actor": _lower_actor_arch(actors), "upper_actor": str(actors.get("upper_actor_arch", "mlp")),
            **dataclasses.asdict(FieldSettings.from_actors(actors))}


def read_model_settings(path) -> tuple[Path, dict[str, Any], dict[str, Any]]:
    """(the file, its metadata, :func:`trained_agent_settings`) of the actors file at ``path``, its
    node counts checked too (:func:`trained_layout_nodes`): what a fine-tuning (``hdrl train
    --init-from``) trains with, read without torch; ConfigError naming the file for a damaged entry."""
    p, meta = read_actors_meta(path)
    try:
        settings = trained_agent_settings(meta)
        trained_layout_nodes(meta)
    except (KeyError, TypeError, ValueError) as exc:
        reason = f"missing entry {exc}" if isinstance(exc, KeyError) else str(exc)
        raise ConfigError([f"{p}: damaged or incompatible actors file ({describe_actors(meta)}): {reason[:300]}"]) from None
    return p, meta, settings


def read_actors(path) -> dict[str, Any]:
    """The dict of an actors file (``HierarchicalAgent.export_actors``), or ConfigError saying what
    the file is (:func:`.actors_file.read_actors_meta` checks it without torch first)."""
    p, _ = read_actors_meta(path)
    import torch

    try:
        data = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - the checks above passed: a damaged archive of some kind
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError([f"{p}: not a readable model file (damaged?): {reason[:200]}"]) from None
    if not isinstance(data, dict):  # pragma: no cover - read_actors_meta saw a dict
        raise ConfigError([f"{p}: not an hdrl actors file"])
    return data


class LearnedPolicy:
    """Trained actors as a :class:`~hdrl_planner.policies.Policy` (noise-free)."""

    def __init__(self, actors: dict[str, Any], agent_config: AgentConfig | None = None) -> None:
        from .encoder import ObservationEncoder

        if actors.get("format") != "hdrl-actors-1":
            raise ValueError("not an hdrl actors file (format hdrl-actors-1)")
        cfg = agent_config or AgentConfig()
        acting_only = LevelConfig(buffer_size=cfg.batch_size)  # a policy keeps no replay memory
        field = FieldSettings.from_actors(actors)  # the potential and field terms it was trained with
        cfg = AgentConfig(batch_size=cfg.batch_size, upper=acting_only, lower=acting_only,
                          random_layout_nodes=trained_layout_nodes(actors), **trained_agent_settings(actors))
        self.meta = {k: v for k, v in actors.items() if not k.endswith("_actor") and k != "encoder"}
        self.algo = actors["algo"]
        self._actors, self._config, self._field = actors, cfg, field
        self.encoder = ObservationEncoder(**actors["encoder_args"])
        self.encoder.load_state_dict(actors["encoder"])
        self._build(Dims(**actors["dims"]))
        lower_ok = self.agent.lower is None or self.inputs.lower_dim == self.dims.lower_in
        if self.inputs.upper_dim != self.dims.upper_in or not lower_ok:
            raise ValueError(f"model inputs do not match this version: it was trained with {self.dims.upper_in} "
                             f"upper / {self.dims.lower_in} lower inputs ({cfg.upper_inputs} / {cfg.lower_inputs}), "
                             f"this version computes {self.inputs.upper_dim} / {self.inputs.lower_dim}; retrain it")

    def _inputs_for(self, num_nodes: int, num_slots: int) -> StateEncoder:
        c = self._config
        return StateEncoder(self.encoder, c.upper_inputs, c.lower_inputs, num_nodes, num_slots, self._field,
                            node_mask=c.node_mask)

    def _build(self, dims: Dims, inputs: StateEncoder | None = None) -> None:
        """The actors (the file's weights) for ``dims``, and their inputs (``inputs``, else built here)."""
        self.dims = dims
        self.agent = make_agent(self.algo, dims, self._config, seed=0)
        self.agent.upper.actor.load_state_dict(self._actors["upper_actor"])
        if self.agent.lower is not None:
            self.agent.lower.actor.load_state_dict(self._actors["lower_actor"])
        self.inputs = inputs or self._inputs_for(dims.num_nodes, dims.num_slots)

    def fly_node_count(self, num_nodes: int) -> None:
        """The same weights over the inputs of ``num_nodes`` nodes, for a model that
        :func:`~.actors_file.flies_any_node_count` (its per-node networks are the same for every
        node, and the nodes are pooled by a mean)."""
        if num_nodes == self.dims.num_nodes:
            return
        if not flies_any_node_count(self.meta):
            raise ConfigError([f"{self.source}: the model flies {self.dims.num_nodes} nodes, not {num_nodes}. "
                               f"{fit_hint(False)}"])
        inputs = self._inputs_for(num_nodes, self.dims.num_slots)
        self._build(Dims(inputs.upper_dim, inputs.lower_dim, num_nodes, self.dims.num_slots), inputs)

    @classmethod
    def load(cls, path, agent_config: AgentConfig | None = None) -> LearnedPolicy:
        """The actors file at ``path``; ConfigError (naming the file) for anything that is not a
        model this version can fly (:func:`read_actors`, then the build of the actors)."""
        actors = read_actors(path)
        try:
            policy = cls(actors, agent_config)
        except (KeyError, TypeError, ValueError, RuntimeError, AttributeError) as exc:
            if isinstance(exc, ConfigError):
                raise
            lines = [ln.strip() for ln in str(exc).strip().splitlines() if ln.strip()]
            reason = "; ".join(lines[:2]).replace(":;", ":") if lines else type(exc).__name__
            if isinstance(exc, KeyError):
                reason = f"missing entry {reason}"
            raise ConfigError([f"{path}: damaged or incompatible actors file ({describe_actors(actors)}): "
                               f"{reason[:300]}"]) from None
        policy.source = str(path)
        return policy

    source = "model"

    def fit_problem(self, num_nodes: int, num_slots: int, map_size: int, where: str) -> str | None:
        """Why these actors cannot fly ``where`` (or None), :func:`.actors_file.fit_problem`."""
        return fit_problem(self.source, self.meta, num_nodes, num_slots, map_size, where)

    def node_count_note(self, num_nodes: int) -> str | None:
        """A caution where ``num_nodes`` lies outside the node counts the model learned from
        (:func:`.actors_file.node_count_note`)."""
        return node_count_note(self.meta, num_nodes, self.source)

    def check_scenario(self, scenario, config) -> None:
        """ConfigError unless these actors can fly ``scenario`` under ``config`` (before a mission)."""
        problem = self.fit_problem(scenario.num_nodes, config.episode.slots_per_period, scenario.world.size,
                                   f"scenario {scenario.name}")
        if problem:
            raise ConfigError([problem])

    def check_compatible(self, sim) -> None:
        scenario = getattr(sim, "scenario", None)
        size = scenario.world.size if scenario is not None else sim.world.size
        problem = self.fit_problem(sim.num_nodes, sim.slots_per_period, size,
                                   f"scenario {scenario.name}" if scenario is not None else "this scenario")
        if problem:
            raise ConfigError([problem])

    def reset(self, sim, seed: int) -> None:
        self.check_compatible(sim)
        self.fly_node_count(sim.num_nodes)

    def option(self, sim) -> int:
        option, _ = self.agent.act_upper(self.inputs.upper(sim), explore=False)
        return option

    def split(self, sim) -> np.ndarray:
        feats = None
        if self.agent.needs_lower_features:
            feats = self.inputs.lower(sim, sim.slot)
        ratios, _ = self.agent.act_lower(feats, sim.slot, explore=False, sim=sim)
        return sim.split_from_ratios(ratios)
