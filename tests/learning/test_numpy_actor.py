"""The actors' numpy forward pass (networks.numpy_forward), which DDPGLearner.act and SACLearner.act
fly, against the torch modules it mirrors: the same function, and it follows the weights as they
are trained and loaded."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from hdrl_planner.config import load_config
from hdrl_planner.learning.features import (lower_node_layout, upper_land_column, upper_node_columns,
                                            upper_option_layout)
from hdrl_planner.learning.networks import GaussianActor, PerNodeActor, PerOptionActor, mlp_actor, numpy_forward
from hdrl_planner.learning.presets import preset_overrides
from hdrl_planner.learning.utils import make_adam


def _actors():
    """Every DDPG actor kind at the default preset's input sizes (7 nodes, M = 4), random weights."""
    cfg = load_config(None, preset_overrides("default"))
    inputs = cfg.agent.upper_inputs
    moves, shared = upper_option_layout(inputs, 7)
    land = upper_land_column(inputs, 7)
    torch.manual_seed(3)
    upper_dim = 1 + max(max(max(r) for r in moves), max(shared), land)
    return [
        ("mlp", mlp_actor(40, 32, 6), 40),
        ("per_node", PerNodeActor(*lower_node_layout("nodes+risk", 7, 4), 32), 47),
        ("per_option", PerOptionActor(moves, shared, 32), upper_dim),
        ("per_option_land", PerOptionActor(moves, shared, 32, land), upper_dim),
        ("per_option_land_pooled", PerOptionActor(moves, shared, 32, land, upper_node_columns(inputs, 7)), upper_dim),
        ("gaussian", GaussianActor(47, 7, 32), 47),
    ]


@pytest.mark.parametrize("kind", ["mlp", "per_node", "per_option", "per_option_land", "per_option_land_pooled",
                                  "gaussian"])
def test_the_numpy_forward_is_the_modules_function(kind):
    # one observation and a batch, inputs in [-2, 2] (ReLUs on both sides of zero); float32 both
    # ways, so they agree to rounding (1e-5 on scores of order 1)
    name, actor, dim = next(a for a in _actors() if a[0] == kind)
    fast = numpy_forward(actor)
    rng = np.random.default_rng(0)
    for shape in ((1, dim), (9, dim)):
        x = rng.uniform(-2.0, 2.0, size=shape).astype(np.float32)
        with torch.no_grad():
            ref = actor(torch.from_numpy(x))
        out = fast(x)
        if kind == "gaussian":  # (mean, log_std), log_std squashed into [-5, 2]
            assert out[1].min() >= -5.0 and out[1].max() <= 2.0
        for a, b in zip(out if kind == "gaussian" else [out], ref if kind == "gaussian" else [ref]):
            assert a.shape == b.shape and a.dtype == np.float32
            np.testing.assert_allclose(a, b.numpy(), atol=1e-5, rtol=1e-5)


def test_the_numpy_forward_follows_an_optimiser_step_and_a_load():
    # a copy of the weights would act with the previous actor: after one Adam step on the actor
    # (fused, as the learners' make_adam), and after load_state_dict of another actor's weights (how
    # LearnedPolicy loads an actors file), it must give the new scores without being told
    _, actor, dim = _actors()[1]
    fast = numpy_forward(actor)
    x = np.random.default_rng(1).uniform(-1, 1, size=(3, dim)).astype(np.float32)
    before = fast(x).copy()
    opt = make_adam(actor.parameters(), 0.1)
    actor(torch.from_numpy(x)).sum().backward()
    opt.step()
    with torch.no_grad():
        stepped = actor(torch.from_numpy(x)).numpy()
    assert np.abs(stepped - before).max() > 1e-3  # the step changed the function ...
    np.testing.assert_allclose(fast(x), stepped, atol=1e-5)  # ... and the numpy copy followed
    other = PerNodeActor(*lower_node_layout("nodes+risk", 7, 4), 32)
    actor.load_state_dict(other.state_dict())
    with torch.no_grad():
        loaded = other(torch.from_numpy(x)).numpy()
    np.testing.assert_allclose(fast(x), loaded, atol=1e-5)


def test_ddpg_act_flies_the_actor_it_trains():
    # DDPGLearner.act (noise-free) gives the torch actor's scores, before and after updates
    cfg = load_config(None, preset_overrides("default"))
    from hdrl_planner.learning.ddpg import DDPGLearner, table4_lower

    learner = DDPGLearner(table4_lower(30, 7, hidden=16, batch_size=8))
    g = torch.Generator().manual_seed(0)
    batch = {"obs": torch.randn(8, 30, generator=g), "action": torch.randn(8, 7, generator=g),
             "reward": torch.randn(8, generator=g), "next_obs": torch.randn(8, 30, generator=g),
             "done": torch.zeros(8)}
    x = np.random.default_rng(2).normal(size=30).astype(np.float32)
    for _ in range(3):
        with torch.no_grad():
            ref = learner.actor(torch.from_numpy(x[None]))[0].numpy()
        np.testing.assert_allclose(learner.act(x, explore=False), ref, atol=1e-5)
        for _ in range(5):
            learner.update(batch)


@pytest.mark.parametrize("mode", ["discrete", "continuous"])
def test_sac_act_flies_the_actor_it_trains(mode):
    # SACLearner.act without exploration: the argmax option of the torch actor's logits (discrete),
    # scale * tanh(mean) of its Gaussian head (continuous), before and after updates
    from hdrl_planner.learning.sac import SACConfig, SACLearner

    n = 6 if mode == "discrete" else 7
    learner = SACLearner(SACConfig(obs_dim=30, action_dim=n, hidden=16, batch_size=8, mode=mode))
    g = torch.Generator().manual_seed(0)
    act = torch.eye(n)[torch.randint(n, (8,), generator=g)] if mode == "discrete" else torch.rand(8, n, generator=g)
    batch = {"obs": torch.randn(8, 30, generator=g), "action": act, "reward": torch.randn(8, generator=g),
             "next_obs": torch.randn(8, 30, generator=g), "done": torch.zeros(8)}
    x = np.random.default_rng(2).normal(size=(5, 30)).astype(np.float32)
    for _ in range(3):
        with torch.no_grad():
            out = learner.actor(torch.from_numpy(x))
        if mode == "discrete":
            ref = np.eye(n, dtype=np.float32)[out.argmax(-1).numpy()]
            np.testing.assert_array_equal(learner.act(x, explore=False), ref)
        else:
            ref = learner.config.action_scale * np.tanh(out[0].numpy().astype(np.float64))
            np.testing.assert_allclose(learner.act(x, explore=False), ref, atol=1e-5)
        for _ in range(5):
            learner.update(batch)


@settings(max_examples=15, deadline=None)
@given(num_nodes=st.integers(1, 12), num_slots=st.integers(1, 6), hidden=st.sampled_from([4, 16, 33]),
       batch=st.integers(1, 5), seed=st.integers(0, 2**16))
def test_the_per_node_and_per_option_numpy_forward_hold_for_any_node_count(num_nodes, num_slots, hidden, batch,
                                                                          seed):
    # a user's scenario may have any number of nodes and slots per period: the numpy pass of the
    # per-node lower actor and of the per-option upper actor (with the land column) must index the
    # columns of every node / move and the shared ones as the modules do, whatever I and M
    inputs = load_config(None, preset_overrides("default")).agent.upper_inputs
    moves, shared = upper_option_layout(inputs, num_nodes)
    land = upper_land_column(inputs, num_nodes)
    lower = lower_node_layout("nodes+risk", num_nodes, num_slots)
    torch.manual_seed(seed)
    for actor, dim, width in (
            (PerNodeActor(*lower, hidden), 1 + max(max(max(r) for r in lower[0]), max(lower[1])), num_nodes),
            (PerOptionActor(moves, shared, hidden, land), 1 + max(max(max(r) for r in moves), max(shared), land), 6),
            (PerOptionActor(moves, shared, hidden, land, upper_node_columns(inputs, num_nodes)),
             1 + max(max(max(r) for r in moves), max(shared), land), 6)):
        x = np.random.default_rng(seed).uniform(-2.0, 2.0, size=(batch, dim)).astype(np.float32)
        with torch.no_grad():
            ref = actor(torch.from_numpy(x)).numpy()
        out = numpy_forward(actor)(x)
        assert out.shape == (batch, width)
        np.testing.assert_allclose(out, ref, atol=1e-5, rtol=1e-5)


def test_a_copied_learner_acts_with_its_own_actor():
    # the numpy pass views the learner's tensors; copy.deepcopy (a snapshot of a policy, as users
    # take with Stable-Baselines3) must give the copy a pass on its own weights: after updating the
    # copy alone, the copy acts with its new actor and the original with its unchanged one
    import copy

    from hdrl_planner.learning.ddpg import DDPGLearner, table4_lower

    learner = DDPGLearner(table4_lower(30, 7, hidden=16, batch_size=8))
    x = np.random.default_rng(3).normal(size=30).astype(np.float32)
    before = learner.act(x, explore=False)
    twin = copy.deepcopy(learner)
    g = torch.Generator().manual_seed(0)
    batch = {"obs": torch.randn(8, 30, generator=g), "action": torch.randn(8, 7, generator=g),
             "reward": torch.randn(8, generator=g), "next_obs": torch.randn(8, 30, generator=g),
             "done": torch.zeros(8)}
    for _ in range(10):
        twin.update(batch)
    with torch.no_grad():
        ref = twin.actor(torch.from_numpy(x[None]))[0].numpy()
    np.testing.assert_allclose(twin.act(x, explore=False), ref, atol=1e-5)
    assert np.abs(ref - before).max() > 1e-4  # the copy's actor did move
    np.testing.assert_array_equal(learner.act(x, explore=False), before)
