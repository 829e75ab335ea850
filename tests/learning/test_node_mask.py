"""Training on layouts of several node counts (``agent.random_layout_nodes``): the inputs of every
count are padded to the largest one and end with a node mask (features.NodePadding), the pooled
networks read the present nodes alone, and the model flies every count."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest
import torch

from hdrl_interfaces.config import ConfigError
from hdrl_planner.config import load_config
from hdrl_planner.layouts import random_scenario_dict, training_layout, training_layout_dict
from hdrl_planner.learning.actors_file import describe_actors
from hdrl_planner.learning.agents import Agent, Dims, LearnedPolicy
from hdrl_planner.learning.encoder import ObservationEncoder
from hdrl_planner.learning.features import (FieldSettings, NodePadding, StateEncoder, lower_mask_columns,
                                            upper_mask_columns)
from hdrl_planner.learning.networks import ABSENT_NODE_SCORE
from hdrl_planner.learning.presets import preset_overrides
from hdrl_planner.learning.train import TrainArgs, Trainer
from hdrl_planner.mission import MissionSim
from hdrl_planner.runner import run_episode
from hdrl_planner.scenario import scenario_from_dict

POOLED = ["agent.upper_actor=per_option_land_pooled"]


def _config(*extra: str):
    return load_config(None, preset_overrides("default") + POOLED + list(extra))


def _sim(num_nodes: int, seed: int = 5, cfg=None) -> MissionSim:
    cfg = cfg or load_config()
    sim = MissionSim(scenario_from_dict(random_scenario_dict(seed, num_nodes=num_nodes), f"n{num_nodes}", cfg), cfg)
    sim.reset(1)
    return sim


# ---- configuration -------------------------------------------------------------------------------
def test_the_node_counts_are_validated_and_decide_the_mask():
    assert not load_config().agent.node_mask  # (7,): every earlier model, no mask
    cfg = _config("agent.random_layout_nodes=[3, 12]")
    assert cfg.agent.random_layout_nodes == (3, 12) and cfg.agent.node_mask
    assert cfg.agent.max_layout_nodes == 12
    assert _config("agent.random_layout_nodes=[3]").agent.max_layout_nodes == 7  # the images keep 7
    with pytest.raises(ConfigError, match=r"agent.random_layout_nodes\[1\]: out of range \[1, 32\]"):
        _config("agent.random_layout_nodes=[3, 40]")
    with pytest.raises(ConfigError, match=r"agent.random_layout_nodes\[0\]: expected an integer, got 2.5"):
        _config("agent.random_layout_nodes=[2.5]")
    # the per-option actor without pooling reads 4 columns per node: refused, naming what is needed
    with pytest.raises(ConfigError, match=r"several node counts \(3, 7\) need networks none of whose weights "
                                          r"depends on the count: agent.upper_actor per_option_land_pooled"):
        load_config(None, preset_overrides("default") + ["agent.random_layout_nodes=[3]"])


def test_the_default_training_stream_is_the_one_every_shipped_model_saw():
    # sha256 of these 24 layout dicts as computed by the code before random_layout_nodes existed
    # (commit f4eac6e): the default (7 alone) draws no count, so no layout changed
    dicts = [training_layout_dict(i, s) for s in (0, 3) for i in range(12)]
    digest = hashlib.sha256(json.dumps(dicts, sort_keys=True).encode()).hexdigest()
    assert digest == "b634bc4eb061a61b13a727476715e1411008c422b8cf761c7bab4ee57f2231b4"


def test_the_random_layouts_draw_their_counts_from_the_list():
    cfg = _config("agent.random_layout_nodes=[2, 9]")
    counts = [len(training_layout_dict(i, 0, cfg)["iot_nodes"]) for i in range(40)]
    assert set(counts) == {2, 7, 9}  # the images' 7, and both listed counts among 40 draws


# ---- the padding ---------------------------------------------------------------------------------
def test_the_padding_puts_each_column_where_the_largest_count_has_it():
    # upper planner+field+land, 1 node: 26 columns before the nodes (6 energy flags, 5 per move),
    # node 0's 4 (26..29), jammer / coverage / potential (30..32), the 9 field columns (33..41), the
    # land flag (42), the mask (43): 44 columns.  At 2 nodes: node 1's 4 follow node 0's (30..33),
    # so everything after the nodes moves by 4 (34..36, 37..45, land 46) and the masks are 47, 48.
    cfg = _config("agent.random_layout_nodes=[1, 2]")
    a = cfg.agent
    pad = NodePadding(ObservationEncoder(), a.upper_inputs, a.lower_inputs, 2, 4, FieldSettings.of(a))
    own = StateEncoder(ObservationEncoder(), a.upper_inputs, a.lower_inputs, 1, 4, FieldSettings.of(a), node_mask=True)
    assert (own.upper_dim, pad.upper_dim) == (44, 49)
    assert upper_mask_columns(a.upper_inputs, 1) == [43] and upper_mask_columns(a.upper_inputs, 2) == [47, 48]
    sim = _sim(1)
    x, padded = own.upper(sim), pad.upper(sim)
    where = list(range(30)) + list(range(34, 47)) + [47]
    np.testing.assert_array_equal(padded[where], x)
    np.testing.assert_array_equal(padded[[30, 31, 32, 33, 48]], 0.0)  # node 1: absent, mask 0
    assert x[43] == 1.0
    # lower nodes+risk, 1 node, M = 4: node 0's 3 (0..2), E (3), the slot one-hot (4..7), its 3 risk
    # columns (8..10), the mask (11).  At 2 nodes: 6 node columns, E 6, one-hot 7..10, risk 11..16, masks 17, 18.
    sim.flight_step(4)
    x, padded = own.lower(sim, 0), pad.lower(sim, 0)
    assert (len(x), len(padded)) == (12, 19) and lower_mask_columns(a.lower_inputs, 2, 4) == [17, 18]
    np.testing.assert_array_equal(padded[[0, 1, 2, 6, 7, 8, 9, 10, 11, 12, 13, 17]], x)
    np.testing.assert_array_equal(padded[[3, 4, 5, 14, 15, 16, 18]], 0.0)


def test_padded_inputs_give_the_scores_of_the_layouts_own_count():
    # the same weights at 12 padded nodes and at the layout's own 5 (all present): the option scores
    # and the 5 nodes' split are the same, and the 7 absent nodes get no band at all
    cfg = _config("agent.random_layout_nodes=[5, 12]")
    a = cfg.agent
    pad = NodePadding(ObservationEncoder(), a.upper_inputs, a.lower_inputs, 12, 4, FieldSettings.of(a))
    own = StateEncoder(ObservationEncoder(), a.upper_inputs, a.lower_inputs, 5, 4, FieldSettings.of(a), node_mask=True)
    padded_agent = Agent("tbh-ddpg", Dims(pad.upper_dim, pad.lower_dim, 12, 4), a, seed=3)
    own_agent = Agent("tbh-ddpg", Dims(own.upper_dim, own.lower_dim, 5, 4), a, seed=0)
    own_agent.upper.actor.load_state_dict(padded_agent.upper.actor.state_dict())
    own_agent.lower.actor.load_state_dict(padded_agent.lower.actor.state_dict())
    sim = _sim(5)
    np.testing.assert_allclose(padded_agent.upper.act(pad.upper(sim), False), own_agent.upper.act(own.upper(sim), False),
                               atol=1e-5)
    sim.flight_step(4)
    x = pad.lower(sim, 0)
    scores = padded_agent.lower.act(x, False)  # numpy forward
    with torch.no_grad():
        torch_scores = padded_agent.lower.actor(torch.from_numpy(x)).numpy()
    np.testing.assert_allclose(scores, torch_scores, atol=1e-5)
    np.testing.assert_allclose(scores[:5], own_agent.lower.act(own.lower(sim, 0), False), atol=1e-5)
    assert np.all(scores[5:] == np.float32(ABSENT_NODE_SCORE))
    split = torch.softmax(torch.from_numpy(scores), -1).numpy()
    assert np.all(split[5:] == 0.0) and split.sum() == pytest.approx(1.0, abs=1e-6)


# ---- training and flying -------------------------------------------------------------------------
def test_the_trainer_refuses_node_counts_it_cannot_train():
    cfg = _config("agent.random_layout_nodes=[3]")
    with pytest.raises(ConfigError, match="node counts of --scenario random; this training flies scenario 1 alone"):
        # the ROS backend (the default): refused before any node starts
        Trainer(TrainArgs(scenario="1", tensorboard=False), cfg, "/nonexistent/run")
    with pytest.raises(ConfigError, match="tbh-sac's actors depend on the node count"):
        Trainer(TrainArgs(algo="tbh-sac", scenario="random", backend="direct", tensorboard=False), cfg,
                "/nonexistent/run")


@pytest.mark.slow
def test_a_training_over_several_counts_stores_padded_transitions_and_flies_every_count(tmp_path):
    cfg = _config("agent.random_layout_nodes=[2, 9]", "agent.hidden_size=32", "agent.batch_size=32",
                  "agent.expert_episodes=1", "agent.upper.learning_starts=32", "agent.lower.learning_starts=32",
                  "agent.upper.update_every=1", "agent.lower.update_every=1")
    episodes = 4
    t = Trainer(TrainArgs(scenario="random", episodes=episodes, backend="direct", tensorboard=False,
                          checkpoint_every=episodes, seed=2), cfg, tmp_path / "run")
    rows = [t.run_episode(k) for k in range(episodes)]
    counts = [training_layout(k, 2, cfg).num_nodes for k in range(episodes)]
    assert len(set(counts)) >= 2 and t.dims.num_nodes == 9
    assert any(r["lower_updates"] > 0 for r in rows)  # the padded batches trained both levels
    buf = t.agent.lower_buffer
    mask = buf.obs[:len(buf)][:, lower_mask_columns(cfg.agent.lower_inputs, 9, 4)]
    present = mask.sum(1).astype(int)
    # every slot stored, in the episodes' order, with as many nodes present as its layout has: the
    # first ones (the mask a prefix of ones), and the absent nodes' action and label are those of no band
    slots = [r["flight_periods"] * 4 for r in rows]
    assert len(buf) <= sum(slots) and set(present) <= set(counts)
    for n in set(present):
        rows_n = present == n
        np.testing.assert_array_equal(mask[rows_n][:, :n], 1.0)
        np.testing.assert_array_equal(mask[rows_n][:, n:], 0.0)
        assert np.all(buf.action[:len(buf)][rows_n][:, n:] == np.float32(ABSENT_NODE_SCORE))
        np.testing.assert_array_equal(buf.expert[:len(buf)][rows_n][:, n:], 0.0)
        np.testing.assert_allclose(buf.expert[:len(buf)][rows_n].sum(1), 1.0, atol=1e-5)
    actors = t.agent.export_actors(t.encoder, "random")
    assert "layouts of 2, 7, 9 nodes (inputs for 9 nodes)" in describe_actors(actors)
    policy = LearnedPolicy(actors, cfg.agent)
    for n in (1, 2, 7, 9, 13):  # the trained counts, and counts it never saw (13 beyond the padding)
        s = run_episode(_sim(n, seed=40 + n, cfg=cfg), policy, 7)
        assert s["slots"] > 0 and policy.dims.num_nodes == n
        # the data is conserved: what the nodes held and generated was collected, lost or remains
        assert s["collected_mb"] + s["lost_mb"] + s["remaining_mb"] == pytest.approx(s["initial_mb"] + s["generated_mb"],
                                                                                  rel=1e-9)


def test_the_shipped_many_nodes_model_flies_fields_of_any_count():
    from hdrl_planner.learning.learned import default_model_path

    path = default_model_path().with_name("tbh_ddpg_many_nodes.pt")
    cfg = load_config()
    policy = LearnedPolicy.load(path, cfg.agent)
    assert policy.meta["random_layout_nodes"] == [3, 5, 7, 10, 14, 20, 32] and policy.dims.num_nodes == 32
    assert "layouts of 3, 5, 7, 10, 14, 20, 32 nodes (inputs for 32 nodes)" in describe_actors(policy.meta)
    for n in (2, 20):
        s = run_episode(_sim(n, seed=563_000, cfg=cfg), policy, 0)
        assert s["landed"] and not s["crashed"] and s["collisions"] == 0 and policy.dims.num_nodes == n
        assert s["collected_mb"] + s["lost_mb"] + s["remaining_mb"] == pytest.approx(s["initial_mb"] + s["generated_mb"],
                                                                                  rel=1e-9)
