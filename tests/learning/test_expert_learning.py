"""The default preset's learning options: planner inputs, the expert imitation loss, presets."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from hdrl_planner.config import ConfigError, load_config
from hdrl_planner.envs import make_sim
from hdrl_planner.learning.buffer import ReplayBuffer
from hdrl_planner.learning.base import imitation_loss
from hdrl_planner.learning.ddpg import DDPGConfig, DDPGLearner
from hdrl_planner.learning.encoder import ObservationEncoder
from hdrl_planner.learning.features import FieldSettings, StateEncoder, lower_nodes_dim, upper_planner_dim
from hdrl_planner.learning.presets import preset_overrides
from hdrl_planner.learning.train import TrainArgs, Trainer
from hdrl_planner.policies import reward_split
from uav_sim.energy import move_cost


def test_planner_features_at_the_start_of_scenario_1():
    sim = make_sim(1)
    sim.reset(0)
    enc = StateEncoder(ObservationEncoder(), "planner", "nodes", 7, 4)
    f = enc.upper(sim)
    assert f.shape == (upper_planner_dim(7),) == (6 + 20 + 28 + 3,)
    c = move_cost(20.0)
    # start (1, 14) (the take-off cell nearest the centre), 26 moves to L, full battery:
    # [E/E_max, min(E,10)/10, margin (E - 26 c - E_tsd)/10 = 5.25 clipped to 3, on L, E <= 1, return due]
    assert (90 - 26 * c - 10) / 10 > 3.0
    assert f[:6] == pytest.approx([1.0, 1.0, 3.0, 0.0, 0.0, 0.0], abs=1e-6)
    # north of (1, 14) is (1, 15), a T cell: free, one move further from L
    assert f[6:8].tolist() == [0.0, 1.0]  # N: not blocked, k + 1
    # node 1 at (4, 11) holds 50 of 65 Mb: (50/65, (4-1)/16, (11-14)/16, LoS)
    assert f[26:29] == pytest.approx([50 / 65, 3 / 16, -3 / 16], abs=1e-6)
    # coverage: the data-weighted share of nodes in LoS, from the LoS flags of the node block
    los = f[26:54].reshape(7, 4)[:, 3]
    data = np.array([50, 50, 10, 10, 50, 50, 10.0])
    assert f[-2] == pytest.approx(float(los @ (data / data.sum())), abs=1e-6)
    # on the way home: at (14, 2), one move from L (14, 1), with E = 10.5: after one more hover
    # E = 9.5 <= E_tsd, so the return is due; margin (10.5 - c - 10) / 10
    sim.uav.cell, sim.uav.energy = (14, 2), 10.5
    g = enc.upper(sim)
    assert g[2] == pytest.approx((10.5 - c - 10) / 10, abs=1e-6) and g[5] == 1.0 and g[3] == 0.0


def test_lower_node_features_match_the_slot_channel():
    sim = make_sim(2)
    sim.reset(3)
    sim.flight_step(4)
    enc = StateEncoder(ObservationEncoder(), "maps", "nodes", 7, 4)
    f = enc.lower(sim, 0)
    assert f.shape == (lower_nodes_dim(7, 4),) == (7 * 3 + 1 + 4,)
    ch = sim.slot_channel
    snr = ch.signal_w[0] / (ch.noise_factor * 5e5 * 1e-17 + ch.interference_w)
    assert f[1] == pytest.approx(min(10 * math.log10(snr) / 50, 3.0), rel=1e-5)
    assert f[-4:].tolist() == [1.0, 0.0, 0.0, 0.0]  # slot 1 of 4


def tiny_default_trainer(tmp_path, algo: str, scenario: str, episodes: int, overrides: list[str],
                         **args) -> Trainer:
    """A trained Trainer of the default preset at small sizes (hidden 32, batch 32), whose first
    episode the experts fly; ``args`` go to TrainArgs (checkpoint_every, eval_every...)."""
    over = preset_overrides("default") + ["agent.hidden_size=32", "agent.batch_size=32",
                                          "agent.expert_episodes=1", *overrides]
    train_args = TrainArgs(algo=algo, scenario=scenario, episodes=episodes, backend="direct", tensorboard=False,
                           eval_episodes=1, **{"checkpoint_every": episodes, **args})
    t = Trainer(train_args, load_config(None, over), tmp_path / "run")
    t.train(progress=False)
    return t


def test_imitation_loss_teaches_the_expert_action():
    # A DDPG actor with only the imitation term mattering learns argmax = the expert's option for
    # two distinguishable states (a behaviour a broken loss could not show).
    torch.manual_seed(0)
    learner = DDPGLearner(DDPGConfig(obs_dim=4, action_dim=6, hidden=32, actor_lr=1e-2, batch_size=64,
                                     expert_weight=50.0, seed=0))
    buf = ReplayBuffer(4, 6, 256, seed=0, expert_dim=6)
    eye = np.eye(6, dtype=np.float32)
    for i in range(128):
        s = np.array([1, 0, 0, 0] if i % 2 else [0, 1, 0, 0], dtype=np.float32)
        buf.add(s, np.zeros(6), 0.0, s, False, expert=eye[5] if i % 2 else eye[2])
    for _ in range(200):
        out = learner.update(buf.sample(64))
    assert "imitation_loss" in out and out["imitation_loss"] < 0.1
    assert int(np.argmax(learner.act(np.array([1, 0, 0, 0], dtype=np.float32), explore=False))) == 5
    assert int(np.argmax(learner.act(np.array([0, 1, 0, 0], dtype=np.float32), explore=False))) == 2


def test_imitation_loss_by_blocks_by_hand():
    scores = torch.tensor([[0.0, math.log(3.0), math.log(2.0), 0.0]])
    target = torch.tensor([[0.0, 1.0, 0.5, 0.5]])
    # one block: softmax = [1, 3, 2, 1] / 7, CE = -(log 3/7 + 0.5 log 2/7 + 0.5 log 1/7)
    whole = -(math.log(3 / 7) + 0.5 * math.log(2 / 7) + 0.5 * math.log(1 / 7))
    assert imitation_loss(scores, target).item() == pytest.approx(whole, rel=1e-6)
    # blocks (2, 2): softmax [1, 3] / 4 -> CE log(4/3); softmax [2, 1] / 3 -> CE 0.5 log(3/2) + 0.5 log 3
    by_blocks = math.log(4 / 3) + 0.5 * math.log(1.5) + 0.5 * math.log(3.0)
    assert imitation_loss(scores, target, (2, 2)).item() == pytest.approx(by_blocks, rel=1e-6)
    # a block whose target is all zero adds nothing (TBJN: a slot the episode did not fly)
    assert imitation_loss(scores, torch.tensor([[0.0, 1.0, 0.0, 0.0]]), (2, 2)).item() == pytest.approx(
        math.log(4 / 3), rel=1e-6)
    with pytest.raises(ValueError, match="imitation_blocks"):
        DDPGConfig(obs_dim=3, action_dim=4, imitation_blocks=(2, 1))


def test_tbjn_default_preset_labels_the_option_and_each_slots_split(tmp_path):
    # TBJN-DDPG's one learner decides the option and the period's M splits: its expert label is the
    # option's one-hot, then the reward-aware split of every slot the period flew (zeros for a slot
    # the episode ended before), and the imitation loss trains on it.
    t = tiny_default_trainer(tmp_path, "tbjn-ddpg", "1", 2, ["agent.upper.learning_starts=32",
                                                            "agent.upper.update_every=1"], eval_every=0)
    buf = t.agent.upper_buffer
    n, m, i = len(buf), t.dims.num_slots, t.dims.num_nodes
    labels = buf.expert[:n]
    assert labels.shape == (n, 6 + m * i) and n > 60
    assert np.allclose(labels[:, :6].sum(axis=1), 1.0) and set(np.unique(labels[:, :6])) == {0.0, 1.0}
    split_sums = labels[:, 6:].reshape(n, m, i).sum(axis=2)
    flown = ~buf.done[:n].astype(bool)  # every period but an episode's last flies its M slots
    assert np.allclose(split_sums[flown], 1.0, atol=1e-5)
    assert np.all((np.isclose(split_sums, 1.0, atol=1e-5) | (split_sums == 0.0)))
    assert "upper/imitation_loss" in t.agent.update_level("upper")


def test_the_lower_label_saves_with_the_configured_margin(tmp_path, monkeypatch):
    # agent.lower_expert_margin_mb reaches every lower label of training (and nothing else calls the
    # split there): record the margins the trainer asks reward_split for, one episode of scenario 1.
    from hdrl_planner.learning import train as train_module

    asked = []

    def recording_split(sim, save_margin_mb=0.0, save_decision="slot"):
        asked.append((save_margin_mb, save_decision))
        return reward_split(sim, save_margin_mb, save_decision)

    monkeypatch.setattr(train_module, "reward_split", recording_split)
    tiny_default_trainer(tmp_path, "tbh-ddpg", "1", 1, ["agent.lower_expert_margin_mb=0.25"], eval_every=0)
    assert len(asked) > 100 and set(asked) == {(0.25, "steady")}  # about 88 periods x 4 slots, every one labelled
    asked.clear()  # agent.lower_expert_save reaches them too (the default preset's: steady)
    tiny_default_trainer(tmp_path / "slot", "tbh-ddpg", "1", 1, ["agent.lower_expert_save=slot"], eval_every=0)
    assert len(asked) > 100 and set(asked) == {(0.1, "slot")}  # the default preset's margin
    with pytest.raises(ConfigError, match="agent.lower_expert_save: must be one of slot, steady"):
        load_config(None, ["agent.lower_expert_save=always"])


def test_expert_buffer_round_trips_and_refuses_a_plain_state():
    buf = ReplayBuffer(3, 2, 10, seed=1, expert_dim=2)
    buf.add(np.ones(3), np.zeros(2), 1.0, np.ones(3), True, expert=[0.25, 0.75])
    state = buf.state_dict()
    other = ReplayBuffer(3, 2, 10, seed=1, expert_dim=2)
    other.load_state_dict(state)
    assert other.sample(4)["expert"].tolist() == [[0.25, 0.75]] * 4
    with pytest.raises(ValueError, match="expert"):
        ReplayBuffer(3, 2, 10).load_state_dict(state)
    with pytest.raises(ValueError, match="expert="):
        buf.add(np.ones(3), np.zeros(2), 1.0, np.ones(3), True)


def test_presets():
    assert preset_overrides("paper") == []
    cfg = load_config(None, preset_overrides("default"))
    assert cfg.agent.upper_inputs == "planner+field+land" and cfg.agent.upper_expert == "field" and cfg.agent.lower.expert_weight > 0
    assert (cfg.agent.upper_actor, cfg.agent.upper_critic_input, cfg.agent.field_stay) == ("per_option_land", "softmax",
                                                                                           True)
    assert (cfg.agent.lower_inputs, cfg.agent.lower_actor) == ("nodes+risk", "per_node")
    assert (cfg.agent.potential_horizons_slots, cfg.agent.field_step_weight, cfg.agent.field_return,
            cfg.agent.lower_expert_margin_mb) == ((4.0, 8.0), 0.3, "best", 0.1)
    assert (cfg.agent.potential_normalised, cfg.agent.field_move_cost, cfg.agent.field_step_cap) == (True, 0.02, 0.25)
    assert (cfg.agent.field_stay_check, cfg.agent.lower_expert_save) == ("band_split", "steady")
    paper = load_config()
    assert (paper.agent.upper.learning_starts, paper.agent.lower.tau, paper.agent.upper.exploration_noise) == (
        30000, 1e-5, 3.0)  # Table 4 / Algorithm 1 untouched
    assert (paper.agent.potential_horizons_slots, paper.agent.field_step_weight, paper.agent.field_return,
            paper.agent.lower_expert_margin_mb) == ((16.0,), 0.0, "first", 0.0)
    assert (paper.agent.upper_actor, paper.agent.upper_critic_input, paper.agent.field_stay) == ("mlp", "scores", False)
    assert (paper.agent.potential_normalised, paper.agent.field_move_cost, paper.agent.field_step_cap) == (False, 0.01, 0.0)
    assert (paper.agent.field_stay_check, paper.agent.lower_expert_save) == ("full_band", "slot")
    with pytest.raises(ConfigError, match="unknown preset"):
        preset_overrides("fast")
    with pytest.raises(ConfigError, match="upper_inputs"):
        load_config(None, ["agent.upper_inputs=pixels"])


def test_default_preset_trains_on_random_layouts(tmp_path):
    t = tiny_default_trainer(tmp_path, "tbh-ddpg", "random", 3, ["agent.upper.learning_starts=64",
                                                                "agent.lower.learning_starts=64"],
                             checkpoint_every=1, eval_every=3)
    rows = (tmp_path / "run" / "metrics.csv").read_text().splitlines()[1:]
    assert len(rows) == 3
    assert rows[0].split(",")[13] == "1" and rows[1].split(",")[13] == "0"  # expert-driven, then the learner
    assert len({r.split(",")[14] for r in rows}) == 3  # a new layout every episode
    assert (tmp_path / "run" / "actors_best.pt").exists() and (tmp_path / "run" / "actors.pt").exists()
    # the expert-flown first episode lands (the oracle flies it) and the labels are in the buffers
    assert rows[0].split(",")[6] == "1"
    assert t.agent.upper_buffer.expert[: len(t.agent.upper_buffer)].sum(axis=1) == pytest.approx(1.0)


@pytest.mark.parametrize("key", ["1", "2", "3", "tests/data/layouts/hand_b.yaml"])
def test_shipped_default_planner_lands_near_the_ceiling(key):
    # the default planner (no model argument) on the paper's layouts and on a hand-written layout it
    # never saw: it lands, never collides and stays within 3 % of the ceiling (issue 7: >= 1050)
    from pathlib import Path

    from hdrl_planner.bounds import reward_ceiling
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.learning.default_model import default_model_path
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.runner import run_episode
    from hdrl_planner.scenario import load_scenario

    ref = str(Path(__file__).parents[2] / key) if key.endswith(".yaml") else key
    cfg = load_config()
    sc = load_scenario(ref, cfg)
    s = run_episode(MissionSim(sc, cfg), LearnedPolicy.load(default_model_path()), 1_000_000)
    assert s["landed"] and s["collisions"] == 0
    assert s["reward"] >= 0.97 * reward_ceiling(sc, cfg).reward


def test_random_layout_training_needs_the_direct_backend(capsys, tmp_path):
    from hdrl_planner.cli import main

    assert main(["train", "--scenario", "random", "--episodes", "2", "--out", str(tmp_path / "r")]) == 2
    assert "needs --backend direct" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_gated_planner_features_pick_the_phase():
    # scenario 1, at (14, 2) with E = 10.5 the return is due (see above): the gated terms are
    # -(change in moves to L) per move: N (14, 3) +1 -> -1, E (15, 2) 0, S (14, 1) is L -> +1,
    # W (13, 2) is one move further from the nearest L cell -> -1; the potential terms are 0.
    sim = make_sim(1)
    sim.reset(0)
    enc = StateEncoder(ObservationEncoder(), "planner+gated", "nodes", 7, 4)
    assert enc.upper_dim == upper_planner_dim(7) + 8
    sim.uav.cell, sim.uav.energy = (14, 2), 10.5
    g = enc.upper(sim)[-8:].reshape(4, 2)
    assert g[:, 0].tolist() == [-1.0, 0.0, 1.0, -1.0] and g[:, 1].tolist() == [0.0] * 4
    # at the start (full battery) the return is not due: the first column is 0, the second the potential change
    sim.reset(0)
    f = enc.upper(sim)
    assert np.all(f[-8:].reshape(4, 2)[:, 0] == 0.0)
    assert f[-8:].reshape(4, 2)[:, 1].tolist() == pytest.approx(f[6:26].reshape(4, 5)[:, 4].tolist())


def test_scaled_potential_terms_by_hand():
    # a planner vector whose per-move potential changes are N +0.004, E -0.002, S 0 (cancelled), W
    # +0.001, return not due: scale = max(0.004, 1e-3) = 0.004, so the terms are 1, -0.5, 0, 0.25;
    # the "climb" flag is 1 (0.004 > 1e-3) and the return terms are -(dk) x 0 = 0.
    from hdrl_planner.learning.features import PlannerFeatures

    planner = np.zeros(upper_planner_dim(7), dtype=np.float32)
    per_move = planner[6:26].reshape(4, 5)
    per_move[:, 1] = [1.0, -1.0, 0.0, 1.0]  # change in moves to L
    per_move[:, 4] = [0.004, -0.002, 0.0, 0.001]
    s = PlannerFeatures().upper_scaled(planner)
    assert s[:8].reshape(4, 2)[:, 1].tolist() == pytest.approx([1.0, -0.5, 0.0, 0.25])
    assert s[:8].reshape(4, 2)[:, 0].tolist() == [0.0] * 4 and s[8] == 1.0
    # all gains below the margin: divided by the margin 1e-3 (0.0005 -> 0.5) and no climb flag
    per_move[:, 4] = [0.0005, -0.0002, 0.0, 0.0]
    s = PlannerFeatures().upper_scaled(planner)
    assert s[1:8:2].tolist() == pytest.approx([0.5, -0.2, 0.0, 0.0]) and s[8] == 0.0
    # return due: the potential terms and the flag are gated off, the return terms are -(dk)
    planner[5] = 1.0
    s = PlannerFeatures().upper_scaled(planner)
    assert s[0:8:2].tolist() == [-1.0, 1.0, 0.0, -1.0] and s[1:8:2].tolist() == [0.0] * 4 and s[8] == 0.0


RULE_CASES = [("climb", key) for key in ("1", "tests/data/layouts/hand_c.yaml")] + [
    (rule, key) for rule in ("reach", "field") for key in ("1", "3", "tests/data/layouts/hand_c.yaml")] + [
    ("field-stay", key) for key in ("1", "generator 559017")]  # 559017: the rule stays where all drains


@pytest.mark.parametrize("rule,key", RULE_CASES)
def test_upper_terms_encode_their_expert_rule(rule, key):
    # invariant: away from the return and the landing, the expert's option is read off its terms
    # alone (argmax of the scaled gains when the flag is set, else hover), every period: the climb
    # rule from planner+scaled (the last 9 inputs), the reach and field rules from
    # planner+reach+land and planner+field+land (the 9 before the land flag)
    from pathlib import Path

    from hdrl_planner.mission import MissionSim
    from hdrl_planner.oracle import ClimbPolicy, field_policy, reach_policy, return_due
    from hdrl_planner.policies import land_now
    from hdrl_planner.scenario import load_scenario

    from hdrl_planner.layouts import generator_layouts
    from hdrl_planner.oracle import drains_everything

    stay = rule == "field-stay"
    cfg = load_config(overrides=["agent.field_stay=true"] if stay else [])
    if key.startswith("generator"):
        scenario = generator_layouts(int(key.split()[1]), 1, cfg)[0][1]
    else:
        scenario = load_scenario(str(Path(__file__).parents[2] / key) if key.endswith(".yaml") else key, cfg)
    sim = MissionSim(scenario, cfg)
    inputs, terms, expert = {"climb": ("planner+scaled", slice(-9, None), ClimbPolicy()),
                             "reach": ("planner+reach+land", slice(-10, -1), reach_policy()),
                             "field": ("planner+field+land", slice(-10, -1), field_policy()),
                             "field-stay": ("planner+field+land", slice(-10, -1), field_policy())}[rule]
    enc = StateEncoder(ObservationEncoder(), inputs, "nodes", 7, 4, FieldSettings(field_stay=stay))
    sim.reset(3)
    expert.reset(sim, 3)
    checked = moves = stays = 0
    while not sim.done:
        option = expert.option(sim)
        if not land_now(sim) and not return_due(sim):
            s = enc.upper(sim)[terms]
            assert option == (int(np.argmax(s[1:8:2])) if s[8] == 1.0 else 4)
            checked += 1
            moves += option < 4
            stays += stay and drains_everything(sim, expert.knowledge)
        if sim.flight_step(option).terminated:
            break
        while sim.in_period and not sim.done:
            sim.slot_step(expert.split(sim))
    assert checked > 20
    if rule != "climb":
        assert moves > 0
    if stay and key != "1":
        assert stays > 20  # the flag held (and the rule hovered) in most of the mission


class _FlatPotential:
    """ExpectedChannel stand-in: the collection potential of a flat cell index is a given table."""

    def __init__(self, table):
        self.table = np.asarray(table, dtype=float)

    def potential(self, sim, remaining_mb, cells):
        return self.table[np.asarray(cells)]

    def remembered(self, sim, what, key, compute):  # no memory: every call computes
        return compute()


def test_reach_gains_by_hand():
    # 16 x 16 free map, UAV at (5, 5) (flat 5 * 16 + 5 = 85).  Potential 0 everywhere except
    # P(5, 8) = 0.05 (3 moves north), P(7, 5) = 0.02 (2 moves east) and P(5, 4) = 0.001 (1 south);
    # move cost 0.003 per move.  Radius 4:
    #   N: reaches (5, 8) on a shortest path: 0.05 - 3 x 0.003 = 0.041;
    #   E: (7, 5): 0.02 - 2 x 0.003 = 0.014; (5, 8) is not ahead (d from (6, 5) is 4, not 2);
    #      but the zero cells 1 move away cost 0.003, so the best is 0.014;
    #   S: (5, 4): 0.001 - 0.003 = -0.002, a zero cell at 1 move also gives -0.003: best -0.002;
    #   W: only zero-potential cells, the nearest at 1 move: -0.003.
    # Radius 2: N sees no better than zero cells (-0.003), so E (0.014) is the best move.
    from types import SimpleNamespace

    from hdrl_interfaces.world import GridMap
    from hdrl_planner.oracle import reach_gains

    rows = ["." * 16] * 16
    world = GridMap(tuple(rows))
    pot = np.zeros(256)
    pot[8 * 16 + 5], pot[5 * 16 + 7], pot[4 * 16 + 5] = 0.05, 0.02, 0.001
    sim = SimpleNamespace(world=world, cell=(5, 5), field=SimpleNamespace(remaining_mb=np.ones(7)))
    assert reach_gains(sim, _FlatPotential(pot), 4, 0.003).tolist() == pytest.approx([0.041, 0.014, -0.002, -0.003])
    assert reach_gains(sim, _FlatPotential(pot), 2, 0.003).tolist() == pytest.approx([-0.003, 0.014, -0.002, -0.003])
    # radius 1, cost 0: the one-step climb change P(n_m) - P(c): N 0, E 0, S 0.001, W 0
    assert reach_gains(sim, _FlatPotential(pot), 1, 0.0).tolist() == pytest.approx([0.0, 0.0, 0.001, 0.0])
    # a no-fly neighbour is -inf (blocked)
    rows = ["." * 16] * 16
    rows[15 - 5] = "....." + "." + "F" + "." * 9  # (6, 5) is a flight obstacle: row index 15 - y
    sim.world = GridMap(tuple(rows))
    g = reach_gains(sim, _FlatPotential(pot), 4, 0.003)
    assert g[1] == -np.inf and g[0] == pytest.approx(0.041)


def test_field_gains_by_hand():
    # 16 x 16 free map, UAV at (5, 5).  Potential 0 everywhere except P(5, 8) = 0.05 (3 moves north)
    # and P(9, 5) = 0.054 (4 moves east); move cost 0.003.  P_s(c) = max_t [P(t) - 0.003 d(c, t)]:
    #   here (5, 5): (5, 8) 0.05 - 0.009 = 0.041, (9, 5) 0.054 - 0.012 = 0.042 -> 0.042
    #   N (5, 6): (5, 8) at 2: 0.044, (9, 5) at 5: 0.039 -> 0.044, gain +0.002
    #   E (6, 5): (9, 5) at 3: 0.045, (5, 8) at 4: 0.038 -> 0.045, gain +0.003 (= the move cost)
    #   S (5, 4): (9, 5) at 5: 0.039, (5, 8) at 4: 0.038 -> 0.039, gain -0.003; W (4, 5) the same.
    # With (6, 5) a flight obstacle, E is blocked (-inf) and (9, 5) is 6 moves away (around it):
    #   here: (5, 8) 0.041 > 0.054 - 0.018 = 0.036 -> 0.041; N: 0.044 -> +0.003;
    #   S (5, 4): (5, 8) at 4 -> 0.038, (9, 5) at 5 (via (6, 4)) -> 0.039, gain -0.002; W: (5, 8) at 4
    #   0.038, (9, 5) at 7 0.033 -> -0.003.
    from types import SimpleNamespace

    from hdrl_interfaces.world import GridMap
    from hdrl_planner.oracle import field_gains

    rows = ["." * 16] * 16
    pot = np.zeros(256)
    pot[8 * 16 + 5], pot[5 * 16 + 9] = 0.05, 0.054
    sim = SimpleNamespace(world=GridMap(tuple(rows)), cell=(5, 5), field=SimpleNamespace(remaining_mb=np.ones(7)))
    assert field_gains(sim, _FlatPotential(pot), 0.003).tolist() == pytest.approx([0.002, 0.003, -0.003, -0.003])
    rows[15 - 5] = "......F" + "." * 9  # (6, 5): row index 15 - y
    sim.world = GridMap(tuple(rows))
    g = field_gains(sim, _FlatPotential(pot), 0.003)
    assert g[1] == -np.inf and g[[0, 2, 3]].tolist() == pytest.approx([0.003, -0.002, -0.003])


def test_field_gains_with_a_step_weight_by_hand():
    # 16 x 16 free map, UAV at (5, 5), move cost 0.003.  Potential 0 everywhere except P(5, 8) = 0.05
    # (3 moves north), P(6, 5) = 0.002 (the cell E enters) and P(5, 6) = 0.001 (the cell N enters).
    # P_s(c) = max_t [P(t) - 0.003 d(c, t)]:
    #   here (5, 5): (5, 8) at 3 -> 0.041;  N (5, 6): (5, 8) at 2 -> 0.044, gain +0.003;
    #   E (6, 5): (5, 8) at 4 -> 0.038 (its own 0.002 is less), gain -0.003; S and W: at 4, -0.003.
    # Step weight 2 adds 2 x (P(n_m) - P(5, 5)): N 2 x 0.001 -> 0.005, E 2 x 0.002 -> 0.001, S, W +0.
    from types import SimpleNamespace

    from hdrl_interfaces.world import GridMap
    from hdrl_planner.oracle import field_gains

    pot = np.zeros(256)
    pot[8 * 16 + 5], pot[5 * 16 + 6], pot[6 * 16 + 5] = 0.05, 0.002, 0.001
    sim = SimpleNamespace(world=GridMap(tuple(["." * 16] * 16)), cell=(5, 5),
                          field=SimpleNamespace(remaining_mb=np.ones(7)))
    assert field_gains(sim, _FlatPotential(pot), 0.003).tolist() == pytest.approx([0.003, -0.003, -0.003, -0.003])
    assert field_gains(sim, _FlatPotential(pot), 0.003, 2.0).tolist() == pytest.approx(
        [0.005, 0.001, -0.003, -0.003])
    # Capped at 0.25 move costs (agent.field_step_cap): the step term is clipped to +-0.00075, so
    # N 0.003 + min(0.002, 0.00075) = 0.00375, E -0.003 + 0.00075 = -0.00225, S and W unchanged.
    assert field_gains(sim, _FlatPotential(pot), 0.003, 2.0, 0.25).tolist() == pytest.approx(
        [0.00375, -0.00225, -0.003, -0.003])


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), cost=st.floats(0.002, 0.1), weight=st.floats(0.0, 5.0),
       cap=st.floats(0.01, 0.49))  # (cap 0 means no clip)
def test_the_capped_step_term_never_reorders_moves_the_field_part_separates(seed, cost, weight, cap):
    # Invariants of agent.field_step_cap on a random potential and UAV cell: each move's gain is the
    # field part (step weight 0) plus a term of magnitude <= cap x cost, so any two moves whose field
    # parts differ by more than 2 cap x cost keep their order, and a blocked move stays -inf.
    from types import SimpleNamespace

    from hdrl_interfaces.world import GridMap
    from hdrl_planner.oracle import field_gains

    rng = np.random.default_rng(seed)
    sim = SimpleNamespace(world=GridMap(tuple(["." * 16] * 16)), cell=tuple(int(v) for v in rng.integers(0, 16, 2)),
                          field=SimpleNamespace(remaining_mb=np.ones(7)))
    pot = _FlatPotential(rng.uniform(0.0, 1.0, 256))
    field = field_gains(sim, pot, cost)
    capped = field_gains(sim, pot, cost, weight, cap)
    open_ = np.isfinite(field)
    assert np.array_equal(open_, np.isfinite(capped))
    assert np.all(np.abs(capped[open_] - field[open_]) <= cap * cost + 1e-12)
    f, g = field[open_], capped[open_]
    apart = f[:, None] - f[None, :] > 2 * cap * cost + 1e-12
    assert np.all((g[:, None] - g[None, :])[apart] > 0)


def test_field_gains_are_remembered_per_state_and_shared_with_the_expert():
    # The inputs and the field expert ask for the same period's field gains; one ExpectedChannel
    # remembers them.  What is returned must be what a fresh instance computes, for the same state
    # and after the state changes (another cell, other remaining data, another jammer draw).
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.oracle import FIELD_MOVE_COST, ExpectedChannel, field_gains
    from hdrl_planner.scenario import load_scenario

    cfg = load_config()
    sim = MissionSim(load_scenario("1", cfg), cfg)
    sim.reset(0)
    shared = ExpectedChannel((4.0, 8.0))

    def fresh():
        return field_gains(sim, ExpectedChannel((4.0, 8.0)), FIELD_MOVE_COST, 0.3)

    first = field_gains(sim, shared, FIELD_MOVE_COST, 0.3)
    assert np.array_equal(first, fresh())
    first[:] = 0.0  # the caller's copy: the remembered gains stay intact
    assert np.array_equal(field_gains(sim, shared, FIELD_MOVE_COST, 0.3), fresh())
    sim.uav.cell = (8, 12)
    assert np.array_equal(field_gains(sim, shared, FIELD_MOVE_COST, 0.3), fresh())
    sim.field.remaining_mb[2] += 30.0
    assert np.array_equal(field_gains(sim, shared, FIELD_MOVE_COST, 0.3), fresh())
    assert not np.array_equal(field_gains(sim, shared, FIELD_MOVE_COST, 0.0), fresh())  # the step weight counts
    sim.reset(1)  # another jammer draw
    sim.uav.cell = (8, 12)
    assert np.array_equal(field_gains(sim, shared, FIELD_MOVE_COST, 0.3), fresh())


def test_the_trainer_shares_the_potential_of_its_inputs_with_the_field_expert(tmp_path):
    from hdrl_planner.learning.presets import preset_overrides
    from hdrl_planner.learning.train import TrainArgs, Trainer

    cfg = load_config(overrides=preset_overrides("default"))
    assert cfg.agent.upper_expert == "field"
    t = Trainer(TrainArgs(algo="tbh-ddpg", scenario="1", episodes=1, backend="direct", tensorboard=False), cfg,
                tmp_path)
    try:
        assert t.oracle.knowledge is t.inputs.features.knowledge
        assert t.inputs.features.knowledge.horizons_slots == tuple(cfg.agent.potential_horizons_slots)
    finally:
        t.close()


def test_the_normalised_potential_is_the_raw_one_over_its_largest_value():
    # agent.potential_normalised: P(c) / max over the flyable cells of P.  Computed here from the raw
    # potential of every flyable cell: the best cell is worth exactly 1, every cell P / max, and a
    # rule reads the option from its config while a model's inputs keep the value they were given.
    from hdrl_planner.oracle import ExpectedChannel

    sim = make_sim(1)
    sim.reset(0)
    sim.field.remaining_mb[:] = [40.0, 1.0, 5.0, 0.0, 20.0, 3.0, 8.0]
    rem = sim.field.remaining_mb.copy()
    flyable = np.nonzero(~sim.world.no_fly.reshape(-1))[0]
    raw = ExpectedChannel((4.0, 8.0), normalised=False).potential(sim, rem, flyable)
    best = flyable[int(np.argmax(raw))]
    norm = ExpectedChannel((4.0, 8.0), normalised=True)
    np.testing.assert_allclose(norm.potential(sim, rem, flyable), raw / raw.max(), rtol=1e-12)
    assert norm.potential(sim, rem, np.array([best]))[0] == pytest.approx(1.0, abs=1e-12)
    assert 0.05 < raw.max() < 0.7  # a raw potential is a weighted sum of terms <= log 2: not 1 already
    sim.config = load_config(None, ["agent.potential_horizons_slots=[4,8]", "agent.potential_normalised=true"])
    np.testing.assert_allclose(ExpectedChannel().potential(sim, rem, flyable), raw / raw.max(), rtol=1e-12)
    np.testing.assert_array_equal(ExpectedChannel(normalised=False).potential(sim, rem, flyable), raw)


def test_drains_everything_by_hand():
    # UAV 2 moves from L, c = 1.5 per move, E = 30, E_tsd = 10: H = 30 - 2 x 1.5 - 10 = 17 hover periods
    # left, T = 17 x 4 = 68 slots; d_inc = 0.2, so each node gets 0.2 x 68 = 13.6 Mb more.
    # q = [2, 1] Mb per slot here, D = [10, 5]: (10 + 13.6) / 2 + (5 + 13.6) / 1 = 11.8 + 18.6 = 30.4
    # slots of the whole band <= 68: everything drains.  With q = [0.5, 0.25]: 47.2 + 74.4 = 121.6 > 68.
    # A node out of reach (q = 0) never drains; nor does anything with no hover left (E = 13: H = 0).
    from types import SimpleNamespace

    from hdrl_planner.oracle import drains_everything

    world = SimpleNamespace(size=2, moves_to_landing=np.array([[2, 2], [2, 2]]))
    cfg = SimpleNamespace(reward=SimpleNamespace(return_threshold=10.0), field=SimpleNamespace(growth_mb=0.2))
    sim = SimpleNamespace(cell=(1, 0), world=world, config=cfg, energy=30.0, uav=SimpleNamespace(move_cost=1.5),
                          slots_per_period=4, field=SimpleNamespace(remaining_mb=np.array([10.0, 5.0])))

    def knowing(q):  # the full-band capacity table [cells, I]: cell (1, 0) is flat index 1
        table = np.zeros((4, 2))
        table[1] = q
        return SimpleNamespace(update=lambda sim: table)

    assert drains_everything(sim, knowing([2.0, 1.0]))
    assert not drains_everything(sim, knowing([0.5, 0.25]))
    assert not drains_everything(sim, knowing([2.0, 0.0]))
    sim.energy = 13.0
    assert not drains_everything(sim, knowing([2.0, 1.0]))


def test_drains_everything_with_a_band_split_by_hand():
    # The fake sim of the test above: T = 68 slots, each node gets 13.6 Mb more.  Two equal nodes, no
    # jammer, B = 5e5 Hz, N0 = 1e-17 W/Hz, slot 0.25 s, s = 15 N0 B = 7.5e-11 W: with the whole band
    # SNR = 15, q = 0.25e-6 x 5e5 x log2(16) = 0.5 Mb per slot; with half of it SNR = 30 and
    # q = 0.25e-6 x 2.5e5 x log2(31) = 0.30964 Mb per slot (less band, less noise).
    # D = 6.8 Mb each: (6.8 + 13.6) / 68 = 0.3 Mb per slot per node.  In turn with the whole band that
    # takes 0.3 / 0.5 + 0.3 / 0.5 = 1.2 > 1 of the slots ("full_band" refuses); each with a fixed
    # share it takes less than half the band each (0.3 < 0.30964; "band_split" passes).
    # D = 7.48 Mb: 0.31 Mb per slot > 0.30964, more than half the band each: both refuse.
    from types import SimpleNamespace

    from hdrl_planner.oracle import drains_everything

    world = SimpleNamespace(size=2, moves_to_landing=np.array([[2, 2], [2, 2]]))
    cfg = SimpleNamespace(reward=SimpleNamespace(return_threshold=10.0), field=SimpleNamespace(growth_mb=0.2),
                          slot_s=0.25)
    sim = SimpleNamespace(cell=(1, 0), world=world, config=cfg, energy=30.0, uav=SimpleNamespace(move_cost=1.5),
                          slots_per_period=4, field=SimpleNamespace(remaining_mb=np.array([6.8, 6.8])))
    table = np.zeros((4, 2))
    table[1] = 0.5
    knowledge = SimpleNamespace(update=lambda sim: table, signal_w=np.full((4, 2), 7.5e-11), interference_w=np.zeros(4),
                                channel=SimpleNamespace(params=SimpleNamespace(bandwidth_hz=5e5, noise_psd_w_per_hz=1e-17)))
    assert not drains_everything(sim, knowledge, "full_band")
    assert drains_everything(sim, knowledge, "band_split")
    sim.field.remaining_mb = np.array([7.48, 7.48])
    assert not drains_everything(sim, knowledge, "band_split")
    assert not drains_everything(sim, knowledge, "full_band")
    with pytest.raises(ValueError, match="unknown stay check"):
        drains_everything(sim, knowledge, "tdma")


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), cell=st.integers(0, 255), energy=st.floats(15.0, 90.0),
       scale=st.floats(0.01, 5.0))
def test_the_band_split_stay_check_passes_whatever_the_full_band_check_passes(seed, cell, energy, scale):
    # A share lambda of the band sends at least lambda q_i, so if sum_i r_i / q_i <= 1 the shares
    # r_i / q_i of B already suffice and the smallest shares sum to <= B: band_split passes.
    from hdrl_planner.layouts import generator_layouts
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.oracle import ExpectedChannel, drains_everything

    cfg = load_config()
    sim = MissionSim(generator_layouts(559017, 1, cfg)[0][1], cfg)
    sim.reset(seed)
    flyable = np.nonzero(~sim.world.no_fly.reshape(-1))[0]
    c = int(flyable[cell % flyable.size])
    sim.uav.cell = (c % sim.world.size, c // sim.world.size)
    sim.uav.energy = energy
    sim.field.remaining_mb = np.asarray(sim.field.remaining_mb, dtype=float) * scale
    knowledge = ExpectedChannel()
    if drains_everything(sim, knowledge, "full_band"):
        assert drains_everything(sim, knowledge, "band_split")


def test_the_field_rule_stays_where_everything_drains():
    # Generator layout 559017 (link capacity exceeds data growth: the oracle hovers at node 1 all
    # mission and reaches the ceiling).  At (5, 11) after the reset, hovering there drains every node
    # before the return, so with agent.field_stay the rule hovers; without it, it moves on (east).
    from hdrl_planner.layouts import generator_layouts
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.oracle import drains_everything, field_policy
    from uav_sim.flight import Option

    got = {}
    for stay in (False, True):
        cfg = load_config(overrides=[f"agent.field_stay={str(stay).lower()}"])
        sim = MissionSim(generator_layouts(559017, 1, cfg)[0][1], cfg)
        sim.reset(424242)
        sim.uav.cell = (5, 11)
        rule = field_policy()
        rule.reset(sim, 424242)
        assert drains_everything(sim, rule.knowledge)
        got[stay] = rule.option(sim)
    assert got[True] == int(Option.HOVER) and got[False] < int(Option.HOVER)


def test_the_field_rule_goes_home_along_the_best_shortest_move():
    # Scenario 1 from (5, 10), return due (E = 11): the landing cells are at x = 14-15, y = 0-1, so
    # both E (6, 10) and S (5, 9) are one move closer.  "first" takes the first of them in N/E/S/W
    # order (E); "best" the one with the larger field gain (S here).
    import dataclasses

    from hdrl_planner.mission import MissionSim
    from hdrl_planner.oracle import FIELD_MOVE_COST, field_gains, field_policy, return_due
    from hdrl_planner.scenario import load_scenario
    from uav_sim.flight import Option

    cfg = load_config()
    sc = load_scenario("1", cfg)
    for field_return in ("first", "best"):
        c = dataclasses.replace(cfg, agent=dataclasses.replace(cfg.agent, field_return=field_return))
        sim = MissionSim(sc, c)
        sim.reset(0)
        sim.uav.cell, sim.uav.energy = (5, 10), 11.0
        assert return_due(sim)
        k = sim.world.moves_to_landing[10, 5]
        assert sim.world.moves_to_landing[10, 6] == k - 1 and sim.world.moves_to_landing[9, 5] == k - 1
        rule = field_policy()
        rule.reset(sim, 0)
        got = rule.option(sim)
        if field_return == "first":
            assert got == int(Option.EAST)
        else:
            g = field_gains(sim, rule.knowledge, FIELD_MOVE_COST)
            assert g[int(Option.SOUTH)] > g[int(Option.EAST)]  # measured: S +0.01 (toward the best target), E +0.002
            assert got == int(Option.SOUTH)


def test_the_field_rule_charges_the_move_cost_and_step_cap_of_its_config(monkeypatch):
    # The field rule reads agent.field_move_cost and agent.field_step_cap of the sim's config (as it
    # reads the step weight): what it passes to field_gains, on scenario 1 at take-off.
    import dataclasses

    import hdrl_planner.oracle as oracle
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.scenario import load_scenario

    seen = []
    real = oracle.field_gains

    def spy(sim, knowledge, move_cost, step_weight=0.0, step_cap=0.0):
        seen.append((move_cost, step_weight, step_cap))
        return real(sim, knowledge, move_cost, step_weight, step_cap)

    monkeypatch.setattr(oracle, "field_gains", spy)
    cfg = load_config()
    for cost, cap in ((0.01, 0.0), (0.02, 0.25)):
        c = dataclasses.replace(cfg, agent=dataclasses.replace(cfg.agent, field_move_cost=cost, field_step_cap=cap,
                                                               field_step_weight=0.3))
        sim = MissionSim(load_scenario("1", c), c)
        sim.reset(0)
        rule = oracle.field_policy()
        rule.reset(sim, 0)
        rule.option(sim)
        assert seen[-1] == (cost, 0.3, cap)


def test_storage_risk_terms_by_hand():
    # B = 0.5 MHz, N0 = config value; a signal S = 3 B N0 with no interference gives SINR 3, so
    # log2(1 + 3) = 2 bit/s/Hz and the whole band carries q = 2 B x 0.25 s / 1e6 = 0.25 Mb per slot.
    # D = [64.9, 64.7, 65.0, 0.1] with d_inc = 0.2, D_max = 65: need = [0.1, -0.1, 0.2, -64.7], so
    # nodes 1 and 3 are at risk with need / q = 0.4 and 0.8; D / q = [259.6, 258.8, 260, 0.4],
    # clipped at 2 -> [2, 2, 2, 0.4].
    from types import SimpleNamespace

    from hdrl_planner.learning.features import PlannerFeatures

    cfg = load_config()
    b, n0 = cfg.channel.bandwidth_hz, cfg.channel.noise_psd_w_per_hz
    channel = SimpleNamespace(signal_w=np.full(4, 3.0 * b * n0), interference_w=0.0, noise_factor=1.0)
    sim = SimpleNamespace(config=cfg, num_nodes=4, slot_channel=channel,
                          field=SimpleNamespace(remaining_mb=np.array([64.9, 64.7, 65.0, 0.1])))
    r = PlannerFeatures().lower_risk(sim).reshape(4, 3)
    assert b == 500_000.0 and cfg.field.growth_mb == 0.2 and cfg.field.storage_mb == 65.0
    assert r[:, 0].tolist() == [1.0, 0.0, 1.0, 0.0]
    assert r[:, 1].tolist() == pytest.approx([0.4, 0.0, 0.8, 0.0], rel=1e-5)
    assert r[:, 2].tolist() == pytest.approx([2.0, 2.0, 2.0, 0.4], rel=1e-5)
    # between periods (no channel yet) the flags stay and the ratios read 0
    sim.slot_channel = None
    assert PlannerFeatures().lower_risk(sim).reshape(4, 3)[:, 0].tolist() == [1.0, 0.0, 1.0, 0.0]
    assert PlannerFeatures().lower_risk(sim).reshape(4, 3)[:, 1:].tolist() == [[0.0, 0.0]] * 4
    # a weaker channel: S = B N0 gives log2(2) = 1, q = 0.125 Mb; D = 0.1 -> D / q = 0.8, and a node
    # with need 0.5 Mb cannot be saved by the whole band: 0.5 / 0.125 = 4, clipped to 2
    sim.slot_channel = SimpleNamespace(signal_w=np.full(4, b * n0), interference_w=0.0, noise_factor=1.0)
    sim.field.remaining_mb = np.array([65.3, 0.1, 0.0, 0.0])
    r = PlannerFeatures().lower_risk(sim).reshape(4, 3)
    assert r[0, 1] == pytest.approx(2.0) and r[1, 2] == pytest.approx(0.8, rel=1e-5) and r[2, 2] == 0.0


def test_per_node_actor_is_equivariant_and_laid_out_by_node():
    # nodes+risk for I = 3 nodes, M = 4 slots: [3 per node] x 3 = columns 0-8, E = 9, one-hot 10-13,
    # then 3 risk terms per node at 14-22; so node 1 reads columns 3, 4, 5, 17, 18, 19.
    import torch

    from hdrl_planner.learning.features import lower_node_layout
    from hdrl_planner.learning.networks import PerNodeActor

    per_node, shared = lower_node_layout("nodes+risk", 3, 4)
    assert per_node[1] == [3, 4, 5, 17, 18, 19] and shared == [9, 10, 11, 12, 13]
    assert lower_node_layout("nodes", 3, 4) == ([[0, 1, 2], [3, 4, 5], [6, 7, 8]], shared)
    with pytest.raises(ValueError, match="per-node inputs"):
        lower_node_layout("maps+nodes", 3, 4)
    torch.manual_seed(0)
    actor = PerNodeActor(per_node, shared, 16)
    x = torch.randn(4, 23)
    swapped = x.clone()  # nodes 0 and 2 exchanged: their scores must exchange, node 1's stay
    for a, b in ((0, 2), (2, 0)):
        swapped[:, per_node[a]] = x[:, per_node[b]]
    y, z = actor(x), actor(swapped)
    assert y.shape == (4, 3)
    assert torch.allclose(z, y[:, [2, 1, 0]], atol=1e-6)


def test_per_node_actor_splits_its_weights_exactly_as_the_concatenation():
    # forward() multiplies the shared halves of the embed and mix weights once per sample
    # (W [x; g] = W_x x + W_g g); it must be the concatenated formula of the docstring, with the
    # same gradients, for one observation and for a batch (7 nodes, M = 4, hidden 32).
    import torch

    from hdrl_planner.learning.features import lower_node_layout
    from hdrl_planner.learning.networks import PerNodeActor

    from torch.nn import functional as F

    def concatenated(obs):  # the docstring's formula, with the concatenations
        nodes = obs[..., actor.node_index]
        shared = obs[..., actor.global_index].unsqueeze(-2).expand(*nodes.shape[:-1], -1)
        h = F.relu(actor.embed(torch.cat((nodes, shared), dim=-1)))
        pool = h.mean(dim=-2, keepdim=True).expand_as(h)
        h = F.relu(actor.mix(torch.cat((h, pool), dim=-1)))
        return actor.score(h).squeeze(-1)

    torch.manual_seed(1)
    actor = PerNodeActor(*lower_node_layout("nodes+risk", 7, 4), 32)
    for x in (torch.randn(47), torch.randn(5, 47)):
        y, ref = actor(x), concatenated(x)
        assert y.shape == ref.shape == (*x.shape[:-1], 7)
        assert torch.allclose(y, ref, atol=1e-6)
    x = torch.randn(8, 47)
    grads = []
    for f in (actor.forward, concatenated):
        actor.zero_grad()
        (f(x) * torch.arange(7.0)).sum().backward()
        grads.append([p.grad.clone() for p in actor.parameters()])
    for a, b in zip(*grads):
        assert torch.allclose(a, b, atol=1e-5)


def test_per_node_actor_config_and_model_round_trip(tmp_path):
    import torch

    from hdrl_planner.learning.agents import Agent, Dims, LearnedPolicy
    from hdrl_planner.learning.networks import PerNodeActor

    with pytest.raises(ConfigError, match="per_node needs per-node inputs"):
        load_config(None, ["agent.lower_actor=per_node", "agent.lower_inputs=maps"])
    with pytest.raises(ConfigError, match="lower_actor"):
        load_config(None, ["agent.lower_actor=transformer"])
    cfg = load_config(None, preset_overrides("default") + ["agent.lower_actor=per_node"])
    enc = StateEncoder(ObservationEncoder(), cfg.agent.upper_inputs, cfg.agent.lower_inputs, 7, 4)
    agent = Agent("tbh-ddpg", Dims(enc.upper_dim, enc.lower_dim, 7, 4), cfg.agent, seed=0)
    assert isinstance(agent.lower.actor, PerNodeActor)
    path = tmp_path / "a.pt"
    torch.save(agent.export_actors(ObservationEncoder(), "1"), path)
    policy = LearnedPolicy.load(path)
    assert isinstance(policy.agent.lower.actor, PerNodeActor)
    x = torch.randn(2, enc.lower_dim)
    assert torch.equal(policy.agent.lower.actor(x), agent.lower.actor(x))


def test_per_option_actor_config_and_model_round_trip(tmp_path):
    # the default preset's upper actor is per-option for tbh-ddpg and tdma-ddpg (their DDPG upper
    # level), an MLP for tbjn-ddpg's joint action and tbh-sac; an actors file flies it back exactly
    import torch

    from hdrl_planner.learning.agents import Agent, Dims, LearnedPolicy
    from hdrl_planner.learning.networks import PerOptionActor

    with pytest.raises(ConfigError, match="per_option needs the planner inputs without maps"):
        load_config(None, ["agent.upper_actor=per_option", "agent.upper_inputs=maps+planner"])
    with pytest.raises(ConfigError, match="upper_actor"):
        load_config(None, ["agent.upper_actor=attention"])
    cfg = load_config(None, preset_overrides("default"))
    enc = StateEncoder(ObservationEncoder(), cfg.agent.upper_inputs, cfg.agent.lower_inputs, 7, 4)
    dims = Dims(enc.upper_dim, enc.lower_dim, 7, 4)
    kinds = {algo: type(Agent(algo, dims, cfg.agent, seed=0).upper.actor).__name__
             for algo in ("tbh-ddpg", "tdma-ddpg", "tbjn-ddpg", "tbh-sac")}
    assert kinds == {"tbh-ddpg": "PerOptionActor", "tdma-ddpg": "PerOptionActor", "tbjn-ddpg": "Sequential",
                     "tbh-sac": "Sequential"}
    agent = Agent("tbh-ddpg", dims, cfg.agent, seed=0)
    path = tmp_path / "a.pt"
    torch.save(agent.export_actors(ObservationEncoder(), "1"), path)
    policy = LearnedPolicy.load(path)
    assert isinstance(policy.agent.upper.actor, PerOptionActor)
    x = torch.randn(2, enc.upper_dim)
    assert torch.equal(policy.agent.upper.actor(x), agent.upper.actor(x))


def test_per_option_land_actor_gives_the_land_flag_to_the_land_option_alone(tmp_path):
    # agent.upper_actor per_option_land: the land option's own inputs hold the land-now flag (the last
    # upper input).  With the network blind to the shared inputs and the options' mean, flipping the flag can then move
    # the land score and no other; the plain per-option actor (the flag shared only) moves none.  An
    # actors file flies it back exactly.
    from hdrl_planner.learning.agents import Agent, Dims, LearnedPolicy
    from hdrl_planner.learning.features import upper_land_column, upper_option_layout

    with pytest.raises(ConfigError, match="per_option_land needs the land-now flag"):
        load_config(None, preset_overrides("default") + ["agent.upper_actor=per_option_land",
                                                         "agent.upper_inputs=planner+field"])
    cfg = load_config(None, preset_overrides("default") + ["agent.upper_actor=per_option_land"])
    enc = StateEncoder(ObservationEncoder(), cfg.agent.upper_inputs, cfg.agent.lower_inputs, 7, 4)
    land = upper_land_column(cfg.agent.upper_inputs, 7)
    assert land == enc.upper_dim - 1  # planner+field+land: the flag comes last
    moves, shared = upper_option_layout(cfg.agent.upper_inputs, 7)
    dims = Dims(enc.upper_dim, enc.lower_dim, 7, 4)
    x = torch.rand(3, enc.upper_dim)
    changed = {}
    for arch in ("per_option", "per_option_land"):
        agent = Agent("tbh-ddpg", dims, load_config(None, preset_overrides("default")
                                                     + [f"agent.upper_actor={arch}"]).agent, seed=0)
        actor = agent.upper.actor
        with torch.no_grad():
            actor.embed.weight[:, actor.per_option:] = 0.0  # blind to the shared inputs
            actor.mix.weight[:, actor.mix.in_features // 2:] = 0.0  # and to the options' mean
            if arch == "per_option_land":
                actor.embed.weight[:, actor.per_option - 1] = 1.0  # the land column matters
        off, on = x.clone(), x.clone()
        off[:, land], on[:, land] = 0.0, 1.0
        with torch.no_grad():
            changed[arch] = (actor(on) - actor(off)).abs().amax(dim=0) > 1e-6
        if arch == "per_option_land":
            path = tmp_path / "a.pt"
            torch.save(agent.export_actors(ObservationEncoder(), "1"), path)
            policy = LearnedPolicy.load(path)
            assert policy.agent.upper.actor.land_index == land
            assert torch.equal(policy.agent.upper.actor(x), actor(x))
    assert changed["per_option"].tolist() == [False] * 6
    assert changed["per_option_land"].tolist() == [False] * 5 + [True]
    # per option: its move's columns, the kind one-hot (3) and the land column, then the shared inputs
    assert agent.upper.actor.embed.in_features == len(moves[0]) + 3 + 1 + len(shared)


def test_upper_critic_input_softmax_makes_the_critic_blind_to_a_common_score_offset():
    # agent.upper_critic_input: the DDPG upper critic of tbh-ddpg and tdma-ddpg sees the raw scores
    # (the paper, MODEL.md 9) or softmax(scores).  By hand: softmax(0, 0, 0, 0, 0, ln 2) =
    # (1, 1, 1, 1, 1, 2) / 7.  Under softmax, Q(s, a + c 1) = Q(s, a) for every offset c, so the
    # gradient of Q along the scores sums to 0 and the actor loss cannot drive the scores' common
    # level; under the raw scores it does (the shipped models' scores drifted to ~3e5).
    from hdrl_planner.learning.agents import Agent, Dims

    with pytest.raises(ConfigError, match="agent.upper_critic_input: must be one of scores, softmax, got 'tanh'"):
        load_config(None, ["agent.upper_critic_input=tanh"])
    obs = torch.randn(3, 5)
    sums = {}
    for seen in ("scores", "softmax"):
        cfg = load_config(None, [f"agent.upper_critic_input={seen}"])
        agents = {algo: Agent(algo, Dims(5, 6, 7, 4), cfg.agent, seed=0) for algo in ("tbh-ddpg", "tdma-ddpg")}
        for agent in agents.values():
            up = agent.upper
            a = torch.zeros(3, 6, requires_grad=True)
            up.critic(obs, up.transform(a)).sum().backward()
            sums[seen, agent.algo] = a.grad.sum(dim=1)
        a = torch.tensor([[0.0, 0, 0, 0, 0, math.log(2.0)]])
        want = torch.tensor([[1.0, 1, 1, 1, 1, 2]]) / 7 if seen == "softmax" else a
        assert torch.allclose(agents["tbh-ddpg"].upper.transform(a), want)
    for algo in ("tbh-ddpg", "tdma-ddpg"):
        assert torch.allclose(sums["softmax", algo], torch.zeros(3), atol=1e-6)
        assert sums["scores", algo].abs().min() > 1e-4


def test_land_flag_is_set_exactly_on_an_l_cell_with_e_at_most_1():
    # scenario 1's landing zone holds (14, 1) (see the gated test above): there with E = 0.5 the flag
    # is 1 (policies.land_now); with E = 1.5 on the same cell, or E = 0.5 one cell off L, it is 0
    from hdrl_planner.policies import land_now

    sim = make_sim(1)
    sim.reset(0)
    enc = StateEncoder(ObservationEncoder(), "planner+scaled+land", "nodes", 7, 4)
    assert enc.upper_dim == upper_planner_dim(7) + 9 + 1
    for cell, energy, want in (((14, 1), 0.5, 1.0), ((14, 1), 1.5, 0.0), ((14, 3), 0.5, 0.0)):
        sim.uav.cell, sim.uav.energy = cell, energy
        assert enc.upper(sim)[-1] == want == float(land_now(sim))


@pytest.mark.parametrize("mode", ["discrete", "continuous"])
def test_sac_imitation_teaches_the_expert_action_and_is_off_at_weight_0(mode):
    from hdrl_planner.learning.sac import SACConfig, SACLearner

    # two distinguishable states, each with its expert action: an option one-hot (discrete) or a
    # split whose largest share the softmax of the mean scores must put first (continuous)
    eye = np.eye(6, dtype=np.float32)
    split_a = np.array([0.7, 0.1, 0.05, 0.05, 0.05, 0.05], dtype=np.float32)
    labels = {"discrete": (eye[5], eye[2]), "continuous": (split_a, split_a[::-1].copy())}[mode]

    def filled() -> ReplayBuffer:
        buf = ReplayBuffer(4, 6, 256, seed=0, expert_dim=6)
        for i in range(128):
            s = np.array([1, 0, 0, 0] if i % 2 else [0, 1, 0, 0], dtype=np.float32)
            buf.add(s, eye[0], 0.0, s, False, expert=labels[0] if i % 2 else labels[1])
        return buf

    def learner(weight: float) -> SACLearner:
        return SACLearner(SACConfig(obs_dim=4, action_dim=6, mode=mode, hidden=32, actor_lr=1e-2, batch_size=64,
                                    action_scale=5.0, expert_weight=weight, seed=0))

    taught, buf = learner(50.0), filled()
    for _ in range(200):
        out = taught.update(buf.sample(64))
    assert "imitation_loss" in out
    for state, want in (([1, 0, 0, 0], labels[0]), ([0, 1, 0, 0], labels[1])):
        got = taught.act(np.array(state, dtype=np.float32), explore=False)
        assert int(np.argmax(got)) == int(np.argmax(want))
    # weight 0: the labels in the batch change nothing (the same losses, bit for bit)
    plain, labelled = learner(0.0), learner(0.0)
    batch = filled().sample(64)
    without = {k: v for k, v in batch.items() if k != "expert"}
    assert plain.update(without) == labelled.update(batch)


def test_per_option_actor_scores_each_move_by_what_lies_that_way():
    # equivariance: permuting the four moves' columns (N -> E -> S -> W -> N) permutes the move
    # scores the same way and leaves hover and land unchanged; the layout takes each move's 5
    # planner columns and its 2 field terms, and shares the other 67 - 4 x 7 = 39 columns
    import torch

    from hdrl_planner.learning.features import upper_option_layout
    from hdrl_planner.learning.networks import PerOptionActor

    moves, shared = upper_option_layout("planner+field+land", 7)
    assert moves[0] == [6, 7, 8, 9, 10, 57, 58] and moves[3] == [21, 22, 23, 24, 25, 63, 64]
    assert len(shared) == 39 and 65 in shared and 66 in shared and not set(shared) & set(sum(moves, []))
    torch.manual_seed(0)
    actor = PerOptionActor(moves, shared, 16)
    obs = torch.randn(5, 67)
    rolled = obs.clone()
    for m in range(4):  # move m's columns now hold what move m - 1 saw
        rolled[:, moves[m]] = obs[:, moves[(m - 1) % 4]]
    a, b = actor(obs), actor(rolled)
    assert a.shape == (5, 6)
    assert torch.allclose(b[:, [1, 2, 3, 0]], a[:, :4], atol=1e-6) and torch.allclose(b[:, 4:], a[:, 4:], atol=1e-6)
    with pytest.raises(ValueError, match="planner inputs"):
        upper_option_layout("maps+planner", 7)


def test_best_of_experts_picks_the_better_episode_and_flies_it():
    """agent.upper_expert field+greedy: per episode the candidate with the higher reward on the
    episode's own layout and seed.  On the generator layout 557001 (seed 424242) greedy beats the field
    rule (both flown here independently), so the expert chooses greedy and flying it gives greedy's
    episode exactly; with two equal candidates the first is chosen."""
    from hdrl_planner.layouts import random_scenario_dict, scenario_from_dict
    from hdrl_planner.learning.experts import BestOfExperts, make_upper_expert
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.policies import make_policy
    from hdrl_planner.runner import run_episode

    cfg = load_config()
    sc = scenario_from_dict(random_scenario_dict(557001), "random-557001", cfg)
    seed = 424242
    greedy = run_episode(MissionSim(sc, cfg), make_policy("greedy"), seed)
    field = run_episode(MissionSim(sc, cfg), make_policy("field"), seed)
    assert greedy["reward"] > field["reward"] + 10  # the case the best-of expert exists for
    expert = make_upper_expert("field+greedy")
    assert isinstance(expert, BestOfExperts) and expert.names == ("field", "greedy")
    flown = run_episode(MissionSim(sc, cfg), expert, seed)  # run_episode resets it on its own sim first
    assert expert.choices == [1] and flown == greedy
    tie = BestOfExperts(["field", "field"])
    run_episode(MissionSim(sc, cfg), tie, seed)
    assert tie.choices == [0]
    with pytest.raises(ValueError, match="at least two"):
        BestOfExperts(["field"])
    with pytest.raises(ConfigError, match="agent.upper_expert: must be one of .*field\\+greedy, got 'field\\+oracle'"):
        load_config(overrides=["agent.upper_expert=field+oracle"])


def test_field_settings_come_from_the_config_and_an_actors_file_with_defaults_for_missing_keys():
    # the default preset sets all seven (config/presets/default.yaml); an actors file keeps them, and
    # a file from before field_move_cost / field_step_cap / field_stay_check existed flies with their
    # defaults 0.01 / 0 / full_band
    import dataclasses

    f = FieldSettings.of(load_config(None, preset_overrides("default")).agent)
    assert f == FieldSettings(potential_horizons_slots=(4.0, 8.0), potential_normalised=True, field_step_weight=0.3,
                              field_stay=True, field_stay_check="band_split", field_move_cost=0.02, field_step_cap=0.25)
    assert f.to_actors()["potential_horizons_slots"] == [4.0, 8.0]
    assert FieldSettings.from_actors(f.to_actors()) == f
    older = {k: v for k, v in f.to_actors().items() if k not in ("field_move_cost", "field_step_cap", "field_stay_check")}
    assert FieldSettings.from_actors(older) == dataclasses.replace(f, field_move_cost=0.01, field_step_cap=0.0,
                                                                   field_stay_check="full_band")
    assert FieldSettings.from_actors({}) == FieldSettings.of(load_config(None).agent)
