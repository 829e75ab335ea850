"""A model none of whose weights depends on the node count (``agent.upper_actor:
per_option_land_pooled`` with the per-node lower actor) flies a scenario with any number of nodes;
every other model is refused on another node count, saying what to do."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hdrl_interfaces.config import ConfigError
from hdrl_planner.config import load_config
from hdrl_planner.layouts import random_scenario_dict
from hdrl_planner.learning.actors_file import FIT_HINT, check_actors_fit, flies_any_node_count, read_actors_meta
from hdrl_planner.learning.agents import Agent, Dims, LearnedPolicy
from hdrl_planner.learning.encoder import ObservationEncoder
from hdrl_planner.learning.evaluate import evaluate_policy
from hdrl_planner.learning.features import StateEncoder, upper_planner_dim
from hdrl_planner.learning.presets import preset_overrides
from hdrl_planner.scenario import scenario_from_dict

POOLED = ["agent.upper_actor=per_option_land_pooled"]
#: the planner inputs before the per-node block: 6 energy flags, then 5 per move (features.py)
NODES_AT = 6 + 5 * 4


def _agent(num_nodes: int, extra=POOLED, seed: int = 0):
    cfg = load_config(None, preset_overrides("default") + extra)
    enc = StateEncoder(ObservationEncoder(), cfg.agent.upper_inputs, cfg.agent.lower_inputs, num_nodes, 4)
    return cfg, Agent("tbh-ddpg", Dims(enc.upper_dim, enc.lower_dim, num_nodes, 4), cfg.agent, seed=seed), enc


def _with_nodes(x: np.ndarray, num_nodes: int, blocks: list[int]) -> np.ndarray:
    """Upper inputs ``x`` of ``num_nodes`` nodes with the node block rebuilt from node indices ``blocks``
    (repeats and reorderings), the columns before and after it kept."""
    nodes = x[..., NODES_AT:NODES_AT + 4 * num_nodes].reshape(x.shape[:-1] + (num_nodes, 4))
    rebuilt = nodes[..., blocks, :].reshape(x.shape[:-1] + (4 * len(blocks),))
    return np.concatenate([x[..., :NODES_AT], rebuilt, x[..., NODES_AT + 4 * num_nodes:]], axis=-1)


def test_the_config_names_the_pooled_actor_and_what_it_needs():
    with pytest.raises(ConfigError, match="per_option_land_pooled needs the land-now flag"):
        load_config(None, preset_overrides("default") + POOLED + ["agent.upper_inputs=planner+field"])
    with pytest.raises(ConfigError, match="per_option_land_pooled needs the planner inputs without maps"):
        load_config(None, POOLED + ["agent.upper_inputs=maps+planner+land"])


def test_no_pooled_weight_depends_on_the_node_count():
    # the node network reads a node's 4 columns, the first layer the shared columns without the
    # 4 x I per-node ones plus the pool (hidden wide): the same shapes for 3 nodes and for 11
    _, small, _ = _agent(3)
    _, large, _ = _agent(11)
    shapes = {k: tuple(v.shape) for k, v in small.upper.actor.state_dict().items()}
    assert shapes == {k: tuple(v.shape) for k, v in large.upper.actor.state_dict().items()}
    assert shapes["node_embed.weight"] == (128, 4)
    # the 7-node plain per-option actor reads 4 x 7 node columns more than the pooled one, less the pool
    _, plain, _ = _agent(7, extra=[])
    _, pooled, _ = _agent(7)
    assert (plain.upper.actor.embed.in_features - pooled.upper.actor.embed.in_features) == 4 * 7 - 128
    large.upper.actor.load_state_dict(small.upper.actor.state_dict())  # strict: every key, every shape


def test_the_pooled_scores_read_the_nodes_as_a_set():
    # the nodes reach the scores through the mean of one network over them, so (exactly, up to
    # float rounding) the scores are the same for the nodes listed in another order, and for every
    # node listed twice: (f(a) + f(b)) / 2 = (2 f(a) + 2 f(b)) / 4.  The 2-node and 4-node actors share weights.
    _, two, enc2 = _agent(2)
    _, four, enc4 = _agent(4)
    four.upper.actor.load_state_dict(two.upper.actor.state_dict())
    assert enc4.upper_dim - enc2.upper_dim == 4 * 2 == upper_planner_dim(4) - upper_planner_dim(2)
    x = np.random.default_rng(5).uniform(-1.0, 1.0, size=(6, enc2.upper_dim)).astype(np.float32)
    with torch.no_grad():
        ref = two.upper.actor(torch.from_numpy(x)).numpy()
        swapped = two.upper.actor(torch.from_numpy(_with_nodes(x, 2, [1, 0]))).numpy()
        doubled = four.upper.actor(torch.from_numpy(_with_nodes(x, 2, [0, 1, 1, 0]))).numpy()
        y = x.copy()
        y[:, NODES_AT] += 0.5  # node 0's remaining data: the pool is read
        moved = two.upper.actor(torch.from_numpy(y)).numpy()
    np.testing.assert_allclose(swapped, ref, atol=1e-6)
    np.testing.assert_allclose(doubled, ref, atol=1e-6)
    assert np.abs(moved - ref).max() > 1e-4


def _export(agent, path):
    torch.save(agent.export_actors(ObservationEncoder(), "1"), path)
    return path


def test_a_pooled_model_flies_layouts_of_other_node_counts(tmp_path):
    # a model exported for 7 nodes (untrained weights: what is tested is that it flies, not how well)
    # is accepted for 3 and 10 nodes and flies a whole episode on each; the same model without the
    # pooled upper actor is refused on them, naming the counts and what to do
    cfg, agent, _ = _agent(7)
    pooled = _export(agent, tmp_path / "pooled.pt")
    _, plain_agent, _ = _agent(7, extra=[])
    plain = _export(plain_agent, tmp_path / "plain.pt")
    assert flies_any_node_count(read_actors_meta(pooled)[1]) and not flies_any_node_count(read_actors_meta(plain)[1])
    policy = LearnedPolicy.load(pooled, cfg.agent)
    for n in (3, 10):
        scenario = scenario_from_dict(random_scenario_dict(700 + n, num_nodes=n), f"random-{n}", cfg)
        check_actors_fit(pooled, scenario, cfg)  # no ConfigError
        out = evaluate_policy(policy, scenario, cfg, 1, seed=0)
        # retargeted: the inputs of n nodes, 4 planner columns and 6 lower columns (3 nodes, 3 risk) per node
        assert (policy.dims.num_nodes, policy.dims.upper_in, policy.dims.lower_in) == (
            n, agent.dims.upper_in + 4 * (n - 7), agent.dims.lower_in + 6 * (n - 7))
        assert out["episodes"] == 1 and np.isfinite(out["reward"]["mean"])
        with pytest.raises(ConfigError) as exc:
            check_actors_fit(plain, scenario, cfg)
        assert f"has {n} nodes" in str(exc.value) and FIT_HINT in str(exc.value)
    with pytest.raises(ConfigError, match="the model flies 7 nodes, not 5"):
        LearnedPolicy.load(plain, cfg.agent).fly_node_count(5)
    # back to the trained count: the same weights, the 7-node inputs
    policy.fly_node_count(7)
    x = torch.rand(2, policy.inputs.upper_dim)
    with torch.no_grad():
        assert torch.equal(policy.agent.upper.actor(x), agent.upper.actor(x))
