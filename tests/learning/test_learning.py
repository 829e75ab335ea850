"""Tests of the ROS-free learning library (hdrl_planner.learning): buffer, eq. (17)-(19), learners
on tiny bandits, checkpoints, determinism, the frozen encoder and the Table 5 cost columns."""

from __future__ import annotations

import io
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from torch.nn import functional as F

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "src" / "hdrl_planner"))

from hdrl_planner.learning import (  # noqa: E402
    DDPGConfig,
    DDPGLearner,
    ObservationEncoder,
    ReplayBuffer,
    SACConfig,
    bandwidth_ratios,
    select_option,
    split_joint_scores,
    SACLearner,
    cost_table,
    make_action_transform,
    polyak_update,
    set_single_thread,
    soft_update,
    table4_lower,
    table4_upper,
)
from hdrl_planner.learning.cost import (  # noqa: E402
    PAPER_TABLE5,
    actor_macs,
    algorithm_levels,
    checkpoint_bytes,
    level_networks,
    linear_macs_closed_form,
)
from hdrl_planner.learning.algorithms import ALGORITHMS, Dims, make_agent  # noqa: E402
from hdrl_planner.learning.networks import mlp_actor  # noqa: E402

set_single_thread()


def params_of(learner) -> list[torch.Tensor]:
    return [p.detach().clone() for m in learner.modules.values() for p in m.parameters()]


# ---- replay buffer ---------------------------------------------------------------------------------
def _transition(i: int):
    return [i, i + 0.5], [10.0 * i], float(-i), [i + 1, i + 1.5], i % 2 == 1


def test_buffer_ring_wraps_and_holds_exact_contents():
    buf = ReplayBuffer(obs_dim=2, action_dim=1, capacity=3, seed=0)
    assert len(buf) == 0
    for i in range(5):  # t0..t4 into 3 slots: t3, t4 overwrite t0, t1
        buf.add(*_transition(i))
    assert len(buf) == 3 and buf.pos == 2
    np.testing.assert_array_equal(buf.obs, np.array([[3, 3.5], [4, 4.5], [2, 2.5]], np.float32))
    np.testing.assert_array_equal(buf.action, np.array([[30.0], [40.0], [20.0]], np.float32))
    np.testing.assert_array_equal(buf.reward, np.array([-3, -4, -2], np.float32))
    np.testing.assert_array_equal(buf.next_obs, np.array([[4, 4.5], [5, 5.5], [3, 3.5]], np.float32))
    np.testing.assert_array_equal(buf.done, np.array([1, 0, 0], np.float32))
    for arr in (buf.obs, buf.action, buf.reward, buf.next_obs, buf.done):
        assert arr.dtype == np.float32


def test_buffer_sample_shapes_and_rows_are_consistent():
    buf = ReplayBuffer(2, 1, capacity=10, seed=1)
    for i in range(4):
        buf.add(*_transition(i))
    b = buf.sample(64)
    assert set(b) == {"obs", "action", "reward", "next_obs", "done"}
    assert b["obs"].shape == (64, 2) and b["action"].shape == (64, 1) and b["reward"].shape == (64,)
    assert all(t.dtype == torch.float32 for t in b.values())
    i = b["obs"][:, 0]  # every sampled row is one whole transition t_i, i in 0..3 (never an empty slot)
    assert set(i.tolist()) <= {0.0, 1.0, 2.0, 3.0}
    torch.testing.assert_close(b["action"][:, 0], 10 * i)
    torch.testing.assert_close(b["reward"], -i)
    torch.testing.assert_close(b["next_obs"][:, 0], i + 1)
    torch.testing.assert_close(b["done"], (i % 2 == 1).float())
    b["obs"][:] = -99.0  # tensors do not alias the ring
    assert buf.obs.min() >= 0.0
    with pytest.raises(ValueError):
        ReplayBuffer(2, 1, 10).sample(4)
    with pytest.raises(ValueError):
        buf.add([1, 2, 3], [0], 0.0, [1, 2], False)


def test_buffer_state_dict_round_trip_through_torch_save():
    a = ReplayBuffer(2, 1, capacity=3, seed=5)
    for i in range(5):
        a.add(*_transition(i))
    a.sample(7)
    blob = io.BytesIO()
    torch.save(a.state_dict(), blob)
    blob.seek(0)
    b = ReplayBuffer(2, 1, capacity=3, seed=123)
    b.load_state_dict(torch.load(blob, weights_only=True))
    assert (len(b), b.pos) == (len(a), a.pos)
    np.testing.assert_array_equal(a.obs, b.obs)
    for _ in range(3):  # same generator state: identical samples
        sa, sb = a.sample(5), b.sample(5)
        for k in sa:
            assert torch.equal(sa[k], sb[k])
    with pytest.raises(ValueError):
        ReplayBuffer(2, 1, capacity=4).load_state_dict(a.state_dict())


# ---- eq. (17) ---------------------------------------------------------------------------------------
def test_polyak_update_exact_numbers():
    theta = [torch.ones(3), torch.full((2, 2), 2.0)]
    target = [torch.zeros(3), torch.zeros(2, 2)]
    polyak_update(theta, target, tau=0.1)  # 0.1 * 1 + 0.9 * 0
    torch.testing.assert_close(target[0], torch.full((3,), 0.1), rtol=0, atol=1e-7)
    torch.testing.assert_close(target[1], torch.full((2, 2), 0.2), rtol=0, atol=1e-7)
    polyak_update(theta, target, tau=0.1)  # 0.1 * 1 + 0.9 * 0.1 = 0.19
    torch.testing.assert_close(target[0], torch.full((3,), 0.19), rtol=0, atol=1e-7)
    torch.testing.assert_close(theta[0], torch.ones(3))  # the online parameters are untouched
    net, tgt = torch.nn.Linear(2, 2), torch.nn.Linear(2, 2)
    before = [p.detach().clone() for p in tgt.parameters()]
    soft_update(net, tgt, 0.25)
    for p, q, b in zip(net.parameters(), tgt.parameters(), before):
        torch.testing.assert_close(q, 0.25 * p.detach() + 0.75 * b)
    with pytest.raises(ValueError):
        polyak_update(theta, target[:1], 0.1)


# ---- networks -------------------------------------------------------------------------------------
def test_actor_has_exactly_three_linear_layers_and_transforms():
    actor = mlp_actor(10, 8, 3)
    assert [type(m).__name__ for m in actor] == ["Linear", "ReLU", "Linear", "ReLU", "Linear"]
    a = torch.tensor([[1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0, 1.0]])
    t = make_action_transform("block_softmax:2:3")(a)
    torch.testing.assert_close(t[0, :2], a[0, :2])
    torch.testing.assert_close(t[0, 2:5], F.softmax(a[0, 2:5], -1))
    torch.testing.assert_close(t[0, 5:], F.softmax(a[0, 5:], -1))
    with pytest.raises(ValueError):
        make_action_transform("tanh")
    with pytest.raises(ValueError):  # 6 + 5 scores do not split into blocks of 7
        DDPGLearner(DDPGConfig(obs_dim=3, action_dim=11, action_transform="block_softmax:6:7"))


def test_actor_output_to_executed_action():
    assert select_option(np.array([0.1, 2.0, -1.0, 2.0, 0.0, 0.0])) == 1  # argmax, first of ties
    r = bandwidth_ratios(np.array([0.0, np.log(3.0), 1000.0 - 1000.0]))
    np.testing.assert_allclose(r, [0.2, 0.6, 0.2])
    assert bandwidth_ratios(np.array([1e4, 0.0]))[0] == 1.0  # stable for huge scores
    scores = np.zeros(34)
    scores[4] = 1.0
    scores[6 + 7 + 2] = np.log(7.0)  # slot 1, node 2
    option, ratios = split_joint_scores(scores)
    assert option == 4 and ratios.shape == (4, 7)
    np.testing.assert_allclose(ratios.sum(1), 1.0)
    assert ratios[1, 2] == pytest.approx(7 / 13) and ratios[0, 0] == pytest.approx(1 / 7)
    with pytest.raises(ValueError):
        select_option(np.array([np.nan, 1.0]))
    with pytest.raises(ValueError):
        split_joint_scores(np.zeros(33))


# ---- DDPG -----------------------------------------------------------------------------------------
def test_ddpg_defaults_follow_table4():
    up, lo = table4_upper(393), table4_lower(397)
    assert (up.batch_size, up.hidden, up.gamma, up.tau, up.actor_lr, up.critic_lr, up.exploration_noise) == \
        (128, 128, 0.99, 0.005, 1e-4, 1e-4, 3.0)
    assert (lo.action_dim, lo.gamma, lo.tau, lo.exploration_noise, lo.action_transform) == \
        (7, 0.995, 1e-5, 1.0, "softmax")
    assert torch.get_num_threads() == 1
    with pytest.raises(ValueError):
        DDPGConfig(obs_dim=0, action_dim=2)


def test_ddpg_act_shapes_noise_and_bad_input():
    learner = DDPGLearner(DDPGConfig(obs_dim=4, action_dim=3, hidden=16, exploration_noise=3.0))
    obs = np.ones(4, np.float32)
    a = learner.act(obs, explore=False)
    assert a.shape == (3,) and a.dtype == np.float32
    np.testing.assert_array_equal(a, learner.act(obs, explore=False))  # deterministic
    noisy = learner.act(np.ones((4000, 4), np.float32), explore=True)
    assert abs(noisy.std(0).mean() - 3.0) < 0.15 and np.allclose(noisy.mean(0), a, atol=0.3)
    assert learner.act(np.ones((5, 4)), explore=True).shape == (5, 3)
    with pytest.raises(ValueError):
        learner.act(np.ones(5), explore=False)
    with pytest.raises(ValueError):
        learner.act(np.array([1.0, np.nan, 0.0, 0.0]), explore=False)


def _batch(rng, n, obs_dim, action_dim, gamma_done=0.0):
    return {"obs": torch.from_numpy(rng.standard_normal((n, obs_dim)).astype(np.float32)),
            "action": torch.from_numpy(rng.standard_normal((n, action_dim)).astype(np.float32)),
            "reward": torch.from_numpy(rng.standard_normal(n).astype(np.float32)),
            "next_obs": torch.from_numpy(rng.standard_normal((n, obs_dim)).astype(np.float32)),
            "done": torch.from_numpy((rng.random(n) < 0.3).astype(np.float32))}


def test_ddpg_update_implements_eqs_17_18_19():
    cfg = DDPGConfig(obs_dim=5, action_dim=3, hidden=16, gamma=0.9, tau=0.1, action_transform="softmax")
    learner = DDPGLearner(cfg)
    batch = _batch(np.random.default_rng(0), 32, 5, 3)
    with torch.no_grad():  # eq. (190) with the targets, then eq. (19)
        nxt = learner.critic_target(batch["next_obs"], F.softmax(learner.actor_target(batch["next_obs"]), -1))
        target = batch["reward"] + 0.9 * (1 - batch["done"]) * nxt
        want_critic = F.mse_loss(learner.critic(batch["obs"], F.softmax(batch["action"], -1)), target)
    old_targets = [p.detach().clone() for p in (*learner.actor_target.parameters(), *learner.critic_target.parameters())]
    losses = learner.update(batch)
    assert losses["critic_loss"] == pytest.approx(want_critic.item(), rel=1e-6)
    online = [p.detach() for p in (*learner.actor.parameters(), *learner.critic.parameters())]
    new_targets = [p.detach() for p in (*learner.actor_target.parameters(), *learner.critic_target.parameters())]
    for o, old, new in zip(online, old_targets, new_targets):  # eq. (17), tau = 0.1
        torch.testing.assert_close(new, 0.1 * o + 0.9 * old)
    assert learner.num_updates == 1 and set(losses) >= {"critic_loss", "actor_loss", "q_mean"}


def test_ddpg_actor_step_leaves_critic_gradients_alone():
    learner = DDPGLearner(DDPGConfig(obs_dim=5, action_dim=3, hidden=16))
    learner.update(_batch(np.random.default_rng(1), 16, 5, 3))
    # eq. (18) backpropagates through the critic, but only the actor's parameters get gradients; the
    # critic's gradients are still the critic step's (set by eq. 19's backward), not accumulated.
    assert all(p.grad is not None for p in learner.actor.parameters())
    crit_grads = [p.grad.clone() for p in learner.critic.parameters()]
    learner.actor_optimizer.zero_grad()
    (-learner.critic(torch.zeros(2, 5), learner.actor(torch.zeros(2, 5))).mean()).backward(
        inputs=list(learner.actor.parameters()))
    for p, g in zip(learner.critic.parameters(), crit_grads):
        assert torch.equal(p.grad, g)


def test_ddpg_solves_a_continuous_bandit():
    """Constant state, reward -||a - a*||^2, one-step episodes: pi(s) must move to a*."""
    target = np.array([0.5, -0.3], np.float32)
    cfg = DDPGConfig(obs_dim=3, action_dim=2, hidden=32, actor_lr=1e-3, critic_lr=1e-3, gamma=0.99,
                     tau=0.05, batch_size=64, exploration_noise=0.3, seed=1)
    learner = DDPGLearner(cfg)
    buf = ReplayBuffer(3, 2, capacity=5000, seed=1)
    obs = np.ones(3, np.float32)
    for _ in range(1500):
        a = learner.act(obs, explore=True)
        buf.add(obs, a, -float(np.sum((a - target) ** 2)), obs, True)
        if len(buf) >= 64:
            learner.update(buf.sample(cfg.batch_size))
    np.testing.assert_allclose(learner.act(obs, explore=False), target, atol=0.1)


def test_ddpg_softmax_level_learns_the_best_split():
    """Lower-level shape: scores -> softmax split; reward = split . value; critic sees the split."""
    value = np.array([0.1, 1.0, 0.2], np.float32)
    cfg = DDPGConfig(obs_dim=2, action_dim=3, hidden=32, actor_lr=1e-3, critic_lr=1e-3, tau=0.05,
                     batch_size=64, exploration_noise=1.0, action_transform="softmax", seed=1)
    learner = DDPGLearner(cfg)
    buf = ReplayBuffer(2, 3, capacity=5000, seed=1)
    obs = np.ones(2, np.float32)
    for _ in range(500):
        scores = learner.act(obs, explore=True)
        split = np.exp(scores - scores.max())
        split /= split.sum()
        buf.add(obs, scores, float(split @ value), obs, True)
        if len(buf) >= 64:
            learner.update(buf.sample(cfg.batch_size))
    s = learner.act(obs, explore=False)
    split = np.exp(s - s.max()) / np.exp(s - s.max()).sum()
    assert split.argmax() == 1 and split[1] > 0.9


# ---- SAC ------------------------------------------------------------------------------------------
def test_sac_continuous_solves_a_bandit():
    target = np.array([0.5, -0.3], np.float32)
    cfg = SACConfig(obs_dim=3, action_dim=2, mode="continuous", hidden=32, actor_lr=1e-3, critic_lr=1e-3,
                    alpha_lr=1e-3, tau=0.05, batch_size=64, initial_alpha=0.1, seed=2)
    learner = SACLearner(cfg)
    buf = ReplayBuffer(3, 2, capacity=5000, seed=2)
    obs = np.ones(3, np.float32)
    for _ in range(800):
        a = learner.act(obs, explore=True)
        assert np.all(np.abs(a) <= 1.0)
        buf.add(obs, a, -float(np.sum((a - target) ** 2)), obs, True)
        if len(buf) >= 64:
            losses = learner.update(buf.sample(cfg.batch_size))
    np.testing.assert_allclose(learner.act(obs, explore=False), target, atol=0.1)
    assert set(losses) >= {"critic_loss", "actor_loss", "alpha_loss", "alpha", "entropy"}
    assert learner.target_entropy == -2.0


def test_sac_discrete_picks_the_best_arm():
    means = np.array([0.0, 0.2, 1.0, 0.3])
    cfg = SACConfig(obs_dim=2, action_dim=4, mode="discrete", hidden=32, actor_lr=1e-3, critic_lr=1e-3,
                    alpha_lr=3e-3, initial_alpha=0.2, tau=0.05, batch_size=64, seed=4)
    learner = SACLearner(cfg)
    assert learner.target_entropy == pytest.approx(0.5 * np.log(4))
    buf = ReplayBuffer(2, 4, capacity=5000, seed=4)
    rng = np.random.default_rng(4)
    obs = np.ones(2, np.float32)
    for _ in range(600):
        a = learner.act(obs, explore=True)
        assert a.sum() == 1.0 and set(np.unique(a)) <= {0.0, 1.0}  # one-hot
        buf.add(obs, a, float(means[a.argmax()] + 0.1 * rng.standard_normal()), obs, True)
        if len(buf) >= 64:
            learner.update(buf.sample(cfg.batch_size))
    assert learner.act(obs, explore=False).argmax() == 2
    picks = learner.act(np.ones((500, 2), np.float32), explore=True).argmax(-1)
    assert np.mean(picks == 2) > 0.7
    # automatic entropy tuning: the policy got sharper than uniform, so alpha moved toward the target
    assert learner.alpha != pytest.approx(0.2, abs=0.02)


# ---- checkpoints and determinism ------------------------------------------------------------------
def _make(kind: str, seed: int = 0):
    if kind == "ddpg":
        return DDPGLearner(DDPGConfig(obs_dim=6, action_dim=3, hidden=16, tau=0.1, seed=seed))
    return SACLearner(SACConfig(obs_dim=6, action_dim=3, hidden=16, mode=kind, tau=0.1, seed=seed))


@pytest.mark.parametrize("kind", ["ddpg", "continuous", "discrete"])
def test_save_load_round_trip(kind, tmp_path):
    rng = np.random.default_rng(0)
    a = _make(kind, seed=0)
    for _ in range(5):
        a.update(_batch(rng, 16, 6, 3))
    path = tmp_path / "learner.pt"
    a.save(path)
    b = _make(kind, seed=99)
    b.load(path)
    obs = rng.standard_normal((4, 6)).astype(np.float32)
    np.testing.assert_array_equal(a.act(obs, explore=False), b.act(obs, explore=False))
    np.testing.assert_array_equal(a.act(obs, explore=True), b.act(obs, explore=True))  # rng restored
    batch = _batch(rng, 16, 6, 3)
    a.update(batch)
    b.update(batch)  # optimiser moments and the torch generator were restored too
    for p, q in zip(params_of(a), params_of(b)):
        assert torch.equal(p, q)
    c = type(a).from_checkpoint(path)
    assert c.num_updates == 5 and c.config == a.config
    with pytest.raises(ValueError):
        DDPGLearner(DDPGConfig(obs_dim=7, action_dim=3, hidden=16)).load(path)


@pytest.mark.parametrize("kind", ["ddpg", "continuous", "discrete"])
def test_same_seed_and_data_give_bit_identical_parameters(kind):
    learners = [_make(kind, seed=7), _make(kind, seed=7)]
    buffers = [ReplayBuffer(6, 3, 100, seed=11), ReplayBuffer(6, 3, 100, seed=11)]
    rng = np.random.default_rng(3)
    for _ in range(60):
        o, a, n = rng.standard_normal(6), rng.standard_normal(3), rng.standard_normal(6)
        r, d = float(rng.standard_normal()), bool(rng.random() < 0.1)
        for buf in buffers:
            buf.add(o, a, r, n, d)
    for _ in range(30):
        for learner, buf in zip(learners, buffers):
            learner.update(buf.sample(16))
    for p, q in zip(params_of(learners[0]), params_of(learners[1])):
        assert torch.equal(p, q)
    other = _make(kind, seed=8)
    assert not all(torch.equal(p, q) for p, q in zip(params_of(other), params_of(_make(kind, seed=7))))


# ---- encoder --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def encoder():
    return ObservationEncoder(map_size=31, seed=0)


def _maps(rng, n=None):
    shape = (5, 31, 31) if n is None else (n, 5, 31, 31)
    return (rng.random(shape) < 0.2).astype(np.float32) * rng.random(shape).astype(np.float32)


def test_encoder_is_frozen_and_sized(encoder):
    assert encoder.global_dim == 196 and encoder.local_dim == 196
    assert encoder.feature_dim == 393 and encoder.lower_feature_dim(4) == 397
    assert all(not p.requires_grad for p in encoder.parameters())
    rng = np.random.default_rng(0)
    f = encoder.encode(_maps(rng), 0.75)
    assert f.shape == (encoder.feature_dim,) and f.dtype == np.float32 and f[-1] == 0.75
    batch = _maps(rng, 6)
    fb = encoder.encode(batch, np.linspace(0, 1, 6))
    assert fb.shape == (6, 393)
    for i in range(6):
        np.testing.assert_allclose(fb[i], encoder.encode(batch[i], np.linspace(0, 1, 6)[i]), atol=1e-5)
    lo = encoder.encode_lower(batch[0], 0.5, slot_index=2, num_slots=4)
    assert lo.shape == (397,)
    np.testing.assert_array_equal(lo[393:], [0, 0, 1, 0])
    np.testing.assert_allclose(lo[:393], encoder.encode(batch[0], 0.5), atol=1e-6)
    assert encoder.encode_lower(batch, 0.5, slot_index=[0, 1, 2, 3, 0, 1]).shape == (6, 397)
    with pytest.raises(ValueError):
        encoder.encode(np.zeros((5, 16, 16), np.float32), 1.0)
    with pytest.raises(ValueError):
        encoder.encode_lower(batch[0], 0.5, slot_index=4)


def test_encoder_seeded(encoder):
    m = _maps(np.random.default_rng(1))
    np.testing.assert_array_equal(encoder.encode(m, 1.0), ObservationEncoder(seed=0).encode(m, 1.0))
    assert not np.array_equal(encoder.encode(m, 1.0), ObservationEncoder(seed=1).encode(m, 1.0))


def test_encoder_local_branch_sees_only_the_centre(encoder):
    m = _maps(np.random.default_rng(2))
    base = encoder.encode(m, 0.5)
    g, lo = slice(0, 196), slice(196, 392)
    far = m.copy()
    far[3, 0, 0] += 1.0  # a node far from the UAV (pixel [15, 15]): only the global view changes
    f_far = encoder.encode(far, 0.5)
    assert not np.allclose(f_far[g], base[g]) and np.array_equal(f_far[lo], base[lo])
    edge = m.copy()
    edge[3, 10, 20] += 1.0  # inside the 11 x 11 centre crop (pixels 10..20)
    assert not np.allclose(encoder.encode(edge, 0.5)[lo], base[lo])
    out = m.copy()
    out[3, 9, 15] += 1.0  # just outside the crop
    assert np.array_equal(encoder.encode(out, 0.5)[lo], base[lo])


def test_encoder_pads_the_global_view_with_outside_values(encoder):
    """Pooling after padding with no-fly = comm = 1 equals the precomputed-correction path."""
    m = _maps(np.random.default_rng(3))
    x = torch.from_numpy(m)[None]
    outside = torch.tensor([1.0, 1.0, 0.0, 0.0, 0.0]).view(1, 5, 1, 1)
    padded = F.pad(x - outside, (1, 1, 1, 1)) + outside
    with torch.no_grad():
        want = encoder.global_net(F.avg_pool2d(padded, 3)).flatten(1)[0].numpy()
    np.testing.assert_allclose(encoder.encode(m, 0.5)[:196], want, atol=1e-5)


def test_encoder_unchanged_by_learner_updates(encoder):
    before = [p.clone() for p in encoder.parameters()]
    rng = np.random.default_rng(4)
    learner = DDPGLearner(table4_upper(encoder.feature_dim, hidden=16))
    buf = ReplayBuffer(encoder.feature_dim, 6, 100, seed=0)
    feats = encoder.encode(_maps(rng, 20), rng.random(20))
    for i in range(19):
        buf.add(feats[i], learner.act(feats[i], True), 1.0, feats[i + 1], False)
    for _ in range(3):
        learner.update(buf.sample(8))
    for p, q in zip(before, encoder.parameters()):
        assert torch.equal(p, q) and p.grad is None


# ---- cost table (Table 5) -------------------------------------------------------------------------
TABLE5_FLOPS = {("tbjn-ddpg", 1024): 2865152, ("tbjn-ddpg", 512): 1170432, ("tbjn-ddpg", 256): 519680,
                ("tbjn-ddpg", 128): 243456, ("tbh-ddpg", 1024): 14202880, ("tbh-ddpg", 512): 5790720,
                ("tbh-ddpg", 256): 2567680, ("tbh-ddpg", 128): 1201920}


def test_cost_table_reproduces_table5_flops_exactly():
    assert 1740 * 128 + 128 * 128 + 128 * 34 == 243456  # by hand, TBJN h = 128
    rows = cost_table(paper_dims=True, measure_saved=False)
    assert len(rows) == 16
    by_key = {(r["algo"], r["hidden"]): r for r in rows}
    for key, flops in TABLE5_FLOPS.items():
        assert by_key[key]["actor_flops"] == flops, key
        assert by_key[key]["paper_actor_flops"] == flops == PAPER_TABLE5[key][3]
    # TBH = upper + 4 * lower, TDMA = upper alone
    h = 128
    up, lo = linear_macs_closed_form(1740, h, 6), linear_macs_closed_form(1744, h, 7)
    assert by_key[("tbh-ddpg", h)]["actor_flops"] == up + 4 * lo
    assert by_key[("tdma-ddpg", h)]["actor_flops"] == up
    assert by_key[("tbh-sac", h)]["actor_flops"] == up + 4 * linear_macs_closed_form(1744, h, 14)
    # params: actor + critic, DDPG TBJN h = 128 by hand
    actor = 1740 * 128 + 128 + 128 * 128 + 128 + 128 * 34 + 34
    critic = (1740 + 34) * 128 + 128 + 128 * 128 + 128 + 128 + 1
    assert by_key[("tbjn-ddpg", 128)]["params"] == actor + critic


def test_flop_counter_counts_two_per_multiply_accumulate():
    for spec in algorithm_levels("tbh-ddpg", 393, 397):
        actor, _ = level_networks(spec, 64)
        assert actor_macs(actor, spec.obs_dim) == linear_macs_closed_form(spec.obs_dim, 64, spec.action_dim)


def test_cost_table_with_our_encoder_dims_and_saved_sizes(encoder):
    rows = cost_table(paper_dims=False, hidden_sizes=(128,), algorithms=("tbh-ddpg", "tbjn-ddpg"))
    r = {row["algo"]: row for row in rows}
    assert r["tbh-ddpg"]["upper_in"] == encoder.feature_dim and r["tbh-ddpg"]["lower_in"] == 397
    assert r["tbh-ddpg"]["actor_flops"] == linear_macs_closed_form(393, 128, 6) + 4 * linear_macs_closed_form(397, 128, 7)
    for row in rows:  # float32 weights plus a small container overhead
        assert 4 * row["params"] < row["saved_bytes"] < 4 * row["params"] + 20_000
        assert "paper_actor_flops" not in row


def test_paper_saved_size_matches_a_full_ddpg_checkpoint():
    """Table 5's "saved network size" for TBJN h = 128 is within 1 % of our full DDPG checkpoint
    (network, target, Adam m and v: 16 bytes per parameter), read as bytes."""
    (spec,) = algorithm_levels("tbjn-ddpg", 1740, 1744)
    ours = checkpoint_bytes(spec, 128)
    assert abs(ours - PAPER_TABLE5[("tbjn-ddpg", 128)][2]) / PAPER_TABLE5[("tbjn-ddpg", 128)][2] < 0.01


# ---- the algorithm registry -------------------------------------------------------------------------
@pytest.mark.parametrize("algo", ALGORITHMS)
def test_each_algorithm_builds_the_learners_its_levels_declare(algo):
    """``levels()`` is the one description of an algorithm's learners: the agent builds exactly those
    (what cost.py counts and the actors-file checks expect)."""
    from hdrl_planner.config import AgentConfig, LevelConfig
    from hdrl_planner.learning.agents import Agent

    small = LevelConfig(buffer_size=64)
    agent = make_agent(algo, Dims(20, 24, 3, 2), AgentConfig(hidden_size=8, batch_size=16, upper=small, lower=small))
    assert type(agent) is ALGORITHMS[algo] and agent.algo == algo and Agent is make_agent
    specs = agent.level_specs()
    learners = [agent.upper] + ([agent.lower] if agent.lower is not None else [])
    assert len(learners) == len(specs) and (agent.lower is not None) == ALGORITHMS[algo].has_lower_actor()
    for learner, spec in zip(learners, specs):
        assert type(learner).__name__ == spec.learner
        assert (learner.config.obs_dim, learner.config.action_dim) == (spec.obs_dim, spec.action_dim)
    assert algorithm_levels(algo, 20, 24, 6, 3, 2) == specs
    with pytest.raises(ValueError, match=f"unknown algorithm 'dqn'; choose one of {', '.join(ALGORITHMS)}$"):
        make_agent("dqn", Dims(20, 24, 3, 2), AgentConfig())


@pytest.mark.parametrize("algo", ALGORITHMS)
def test_set_episode_anneals_noise_and_imitation_weight_linearly(algo):
    """set_episode's schedules, by hand.  Upper: noise 0.5 -> 0.1 over 200 episodes, imitation
    weight 50 -> 10 over 400; lower: weight 0 -> 20 over 100 (labels kept although it starts at 0).
    Episode 100: noise 0.5 + (100/200)(0.1 - 0.5) = 0.3, upper weight 50 + (100/400)(10 - 50) = 40,
    lower weight 0 + 1 x 20 = 20.  Episode 1000 (past every span): 0.1, 10, 20.  Noise is a DDPG
    learner's (SAC explores by entropy, TBJN-DDPG's noise is the agent's own, fixed)."""
    from hdrl_planner.config import AgentConfig, LevelConfig

    up = LevelConfig(buffer_size=64, exploration_noise=0.5, noise_anneal_episodes=200, exploration_noise_final=0.1,
                     expert_weight=50.0, expert_anneal_episodes=400, expert_weight_final=10.0)
    lo = LevelConfig(buffer_size=64, expert_weight=0.0, expert_anneal_episodes=100, expert_weight_final=20.0)
    agent = make_agent(algo, Dims(20, 24, 3, 2), AgentConfig(hidden_size=8, batch_size=16, upper=up, lower=lo))
    anneals_noise = agent.upper.algo == "ddpg" and algo != "tbjn-ddpg"
    for episode, noise, w_up, w_lo in ((0, 0.5, 50.0, 0.0), (100, 0.3, 40.0, 20.0), (1000, 0.1, 10.0, 20.0)):
        agent.set_episode(episode)
        assert agent.upper.config.expert_weight == pytest.approx(w_up, abs=1e-12)
        if anneals_noise:
            assert agent.upper.config.exploration_noise == pytest.approx(noise, abs=1e-12)
        if agent.lower is not None:
            assert agent.lower.config.expert_weight == pytest.approx(w_lo, abs=1e-12)
    assert agent.lower_expert == ("lower" in agent.expert_levels)  # weight 0 at the start, labels still kept
