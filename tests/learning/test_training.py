"""The training loop: hierarchical buffers, Algorithm 1's update rule, resume, determinism."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from hdrl_planner.config import load_config
from hdrl_planner.learning.agents import ALGOS, LearnedPolicy
from hdrl_planner.learning.features import StateEncoder
from hdrl_planner.learning.train import TrainArgs, Trainer, episode_seed
from hdrl_planner.runner import run_episode
from sigterm import sigterm_when

SMALL = ["agent.hidden_size=32", "agent.batch_size=32",
         "agent.upper.buffer_size=5000", "agent.lower.buffer_size=5000",
         "agent.upper.learning_starts=64", "agent.lower.learning_starts=64"]
HDRL = [sys.executable, "-m", "hdrl_planner.cli"]


def small_config(*extra: str):
    return load_config(overrides=SMALL + list(extra))


class RecordingEnv:
    """Wraps HierarchicalUavEnv and records every reward the trainer saw."""

    def __init__(self, env) -> None:
        self.env = env
        self.sim = env.sim
        self.periods: list[dict] = []

    def reset(self, seed):
        return self.env.reset(seed)

    def flight_step(self, option):
        obs, r_f, done, info = self.env.flight_step(option)
        self.periods.append({"r_f_partial": r_f, "r_lo": [], "r_up": info.get("r_up"), "r_f": info.get("r_f")})
        return obs, r_f, done, info

    def slot_step(self, ratios):
        obs, r_lo, done, info = self.env.slot_step(ratios)
        p = self.periods[-1]
        p["r_lo"].append(r_lo)
        if info["period_done"]:
            p["r_up"], p["r_f"] = info["r_up"], info["r_f"]
        return obs, r_lo, done, info

    def close(self):
        self.env.close()


def make_trainer(tmp_path, algo="tbh-ddpg", *extra, episodes=2) -> Trainer:
    args = TrainArgs(algo=algo, episodes=episodes, backend="direct", tensorboard=False, checkpoint_every=1)
    return Trainer(args, small_config(*extra), tmp_path / algo)


def test_hierarchical_buffers_hold_the_right_transitions(tmp_path):
    # Updates off (learning_starts beyond the buffer) so the episode is cheap and the buffers are exact.
    t = make_trainer(tmp_path, "tbh-ddpg", "agent.upper.learning_starts=4000", "agent.lower.learning_starts=4000")
    t.env = RecordingEnv(t.env)
    row = t.run_episode(0)
    periods = t.env.periods
    up, lo = t.agent.upper_buffer, t.agent.lower_buffer
    # one upper transition per flight period, one lower transition per slot
    assert len(up) == row["flight_periods"] == len(periods)
    assert len(lo) == sum(len(p["r_lo"]) for p in periods) == t.env.sim.totals.slots
    # eq. (13): the upper reward stored is r_f + the M lower rewards of the period
    for k, p in enumerate(periods):
        assert len(p["r_lo"]) in (0, 4)
        assert up.reward[k] == pytest.approx(p["r_f"] + sum(p["r_lo"]), rel=1e-6, abs=1e-4)
    # the lower buffer stores the slot rewards in order
    flat = [r for p in periods for r in p["r_lo"]]
    np.testing.assert_allclose(lo.reward[: len(lo)], np.array(flat, dtype=np.float32))
    # next state of transition k is the state of transition k+1 (same period, same UAV cell)
    np.testing.assert_array_equal(up.next_obs[0], up.obs[1])
    # the lower next state of slot 1 is the lower state of slot 2
    np.testing.assert_array_equal(lo.next_obs[0], lo.obs[1])
    # the episode ended (crash or landing): the last stored transitions are terminal
    assert up.done[len(up) - 1] == 1.0 and np.all(up.done[: len(up) - 1] == 0.0)
    assert row["upper_updates"] == 0 and row["lower_updates"] == 0


def test_learning_starts_is_respected(tmp_path):
    t = make_trainer(tmp_path, "tbh-ddpg", "agent.upper.learning_starts=50", "agent.lower.learning_starts=100")
    row = t.run_episode(0)
    n = row["flight_periods"]
    # Algorithm 1: one update per level per period once the buffer holds learning_starts transitions.
    # Upper: the buffer holds k transitions after period k, so periods 50..n update: n - 49 updates.
    assert t.agent.upper.num_updates == row["upper_updates"] == n - 49
    # Lower: 4 per period; period k (1-based) ends with 4k transitions, >= 100 from k = 25 on.
    slots_per_period = [4] * n
    if t.env.sim.totals.landed:
        slots_per_period[-1] = 0
    filled = np.cumsum(slots_per_period)
    assert t.agent.lower.num_updates == row["lower_updates"] == int(np.sum(filled >= 100))


def test_update_every_updates_after_every_kth_period_only(tmp_path):
    t = make_trainer(tmp_path, "tbh-ddpg", "agent.upper.learning_starts=50", "agent.lower.learning_starts=100",
                     "agent.upper.update_every=3", "agent.lower.update_every=2")
    row = t.run_episode(0)
    n = row["flight_periods"]
    # Upper: periods 50..n hold enough transitions (see above); of these only the multiples of 3
    # update.  Lower: periods whose 4k transitions reach 100, and only the even ones.
    assert t.agent.upper.num_updates == row["upper_updates"] == sum(1 for k in range(50, n + 1) if k % 3 == 0)
    slots_per_period = [4] * n
    if t.env.sim.totals.landed:
        slots_per_period[-1] = 0
    filled = np.cumsum(slots_per_period)
    assert t.agent.lower.num_updates == row["lower_updates"] == sum(
        1 for k in range(1, n + 1) if filled[k - 1] >= 100 and k % 2 == 0)
    # the period count is checkpointed: a resumed agent keeps the same phase
    state = t.agent.state_dict(with_buffers=False)
    assert state["periods"] == n
    t.agent.periods = 0
    t.agent.load_state_dict(state)
    assert t.agent.periods == n


@pytest.mark.parametrize("algo", ALGOS)
def test_every_algorithm_trains_and_exports_a_flyable_policy(tmp_path, algo):
    t = make_trainer(tmp_path, algo)
    row = t.run_episode(0)
    assert row["upper_updates"] > 0
    assert np.isfinite(row["critic_loss_upper"])
    if algo in ("tbh-ddpg", "tbh-sac"):
        assert row["lower_updates"] > 0 and np.isfinite(row["critic_loss_lower"])
    else:  # TBJN has one joint learner, TDMA a fixed lower rule
        assert t.agent.lower is None and row["lower_updates"] == 0
    t.episode = 1
    path = t.export()
    policy = LearnedPolicy.load(path, t.config.agent)
    summary = run_episode(t.env.sim, policy, seed=5)
    assert summary["flight_periods"] > 0
    assert summary["landed"] or summary["crashed"]


def test_training_is_seeded_and_deterministic(tmp_path):
    a = make_trainer(tmp_path / "a", "tbh-ddpg")
    b = make_trainer(tmp_path / "b", "tbh-ddpg")
    ra, rb = a.run_episode(0), b.run_episode(0)
    assert ra == rb
    for pa, pb in zip(a.agent.upper.actor.parameters(), b.agent.upper.actor.parameters()):
        assert torch.equal(pa, pb)
    assert episode_seed(0, 3) != episode_seed(1, 3)


def _metrics(run: Path) -> list[dict]:
    with (run / "metrics.csv").open() as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


def _train_cmd(out: Path, episodes: int, checkpoint_every: int = 2) -> list[str]:
    sets = [x for s in SMALL for x in ("--set", s)]
    return HDRL + ["train", "--algo", "tbh-ddpg", "--episodes", str(episodes), "--backend", "direct",
                   "--checkpoint-every", str(checkpoint_every), "--no-tensorboard", "--out", str(out)] + sets


@pytest.mark.slow
def test_resume_after_sigkill_matches_an_uninterrupted_run(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    episodes = 6
    full = tmp_path / "full"
    subprocess.run(_train_cmd(full, episodes), check=True, env=env, timeout=300, capture_output=True)

    cut = tmp_path / "cut"
    proc = subprocess.Popen(_train_cmd(cut, episodes), env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 240
        # kill it hard once the first checkpoint exists and it is inside a later episode
        while time.monotonic() < deadline:
            rows = _metrics(cut) if (cut / "metrics.csv").exists() else []
            if (cut / "checkpoint.pt").exists() and len(rows) >= 3:
                break
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    state = torch.load(cut / "checkpoint.pt", weights_only=False)
    assert state["episode"] in (2, 4)
    assert not (cut / "actors.pt").exists()

    subprocess.run(HDRL + ["train", "--resume", str(cut)], check=True, env=env, timeout=300, capture_output=True)
    assert _metrics(cut) == _metrics(full)  # every episode after the checkpoint recomputed identically
    a = torch.load(full / "actors.pt", weights_only=True)
    b = torch.load(cut / "actors.pt", weights_only=True)
    for key in ("upper_actor", "lower_actor"):
        for name in a[key]:
            assert torch.equal(a[key][name], b[key][name]), (key, name)


@pytest.mark.slow
def test_sigterm_stops_at_an_episode_end_with_a_checkpoint_and_resume_matches(tmp_path):
    # a scheduler's SIGTERM: the training finishes its episode, writes a checkpoint there (not at the
    # every-100 schedule, which this 6-episode run never reaches) and exits 143; --resume then
    # continues exactly, so the curve and the actors equal an uninterrupted run's
    env = dict(os.environ, MPLBACKEND="Agg")
    episodes = 6
    full, cut = tmp_path / "full", tmp_path / "cut"
    subprocess.run(_train_cmd(full, episodes, checkpoint_every=100), check=True, env=env, timeout=300,
                   capture_output=True)
    proc = subprocess.Popen(_train_cmd(cut, episodes, checkpoint_every=100), env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    checkpoint_before = []

    def two_episodes_done() -> bool:
        if (cut / "metrics.csv").exists() and len(_metrics(cut)) >= 2:
            checkpoint_before.append((cut / "checkpoint.pt").exists())  # none yet on the schedule
            return True
        return False

    err = sigterm_when(proc, two_episodes_done)
    assert proc.returncode == 143, err
    assert checkpoint_before == [False]
    state = torch.load(cut / "checkpoint.pt", weights_only=False)
    stopped = len(_metrics(cut))
    assert 2 <= stopped < episodes and state["episode"] == stopped  # at the end of the episode it was in
    assert f"stopped after episode {stopped} on SIGTERM, checkpoint written; continue with: hdrl train " \
           f"--resume {cut}" in err and "Traceback" not in err
    assert not (cut / "actors.pt").exists()

    subprocess.run(HDRL + ["train", "--resume", str(cut)], check=True, env=env, timeout=300, capture_output=True)
    assert _metrics(cut) == _metrics(full)
    a = torch.load(full / "actors.pt", weights_only=True)
    b = torch.load(cut / "actors.pt", weights_only=True)
    for key in ("upper_actor", "lower_actor"):
        for name in a[key]:
            assert torch.equal(a[key][name], b[key][name]), (key, name)


def test_resume_refuses_a_flag_that_would_change_the_run_and_accepts_the_original_command_line(tmp_path, capsys):
    # --resume RUN continues RUN with its config.yaml; a flag beside it used to be dropped silently
    from hdrl_planner.cli import main

    run = tmp_path / "run"
    cmd = _train_cmd(run, 1, checkpoint_every=1)[len(HDRL):]
    assert main(cmd) == 0
    before = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()}
    capsys.readouterr()
    assert main(["train", "--resume", str(run), "--episodes", "2", "--algo", "tbh-sac", "--seed", "3",
                 "--set", "channel.bandwidth_hz=350000", "--out", str(tmp_path / "other")]) == 2
    err = capsys.readouterr().err
    # the run trained tbh-ddpg, seed 0, at the default 0.5 MHz (default.yaml channel.bandwidth_hz)
    assert err.startswith(f"error: --resume {run} continues the run with its own settings ({run / 'config.yaml'}), "
                          "but these flags would change them: --algo tbh-sac (the run has tbh-ddpg); --seed 3 (the run "
                          "has 0); --out ") and "--set channel.bandwidth_hz=350000.0 (the run has 500000.0)" in err
    assert "Traceback" not in err
    assert {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()} == before  # nothing changed
    assert not (tmp_path / "other").exists()
    # the command line that started the run, with --resume added and a larger total: accepted
    assert main(_train_cmd(run, 2, checkpoint_every=1)[len(HDRL):] + ["--resume", str(run)]) == 0
    assert len(_metrics(run)) == 2


def test_resume_names_a_damaged_config_or_checkpoint_and_changes_nothing(tmp_path, capsys):
    import shutil

    from hdrl_planner.cli import main

    run = tmp_path / "run"
    assert main(_train_cmd(run, 1, checkpoint_every=1)[len(HDRL):]) == 0
    good_config = (run / "config.yaml").read_text()
    cases = {  # what is written into the copy, and the start of the one error line expected
        "config.yaml": ("train: {algo: dqn, seed: -1}\nconfig: {}\n",
                        "config.yaml: train.seed: must not be negative, got -1"),
        "checkpoint.pt": (b"not a checkpoint\n", "checkpoint.pt: not a checkpoint this run can continue from ("),
    }
    for name, (content, expected) in cases.items():
        copy = tmp_path / f"damaged-{name}"
        shutil.copytree(run, copy)
        (copy / name).write_bytes(content.encode() if isinstance(content, str) else content)
        before = {p.name: p.read_bytes() for p in copy.iterdir() if p.is_file()}
        capsys.readouterr()
        assert main(["train", "--resume", str(copy), "--episodes", "2"]) == 2
        err = capsys.readouterr().err
        assert f"error: {copy / expected}" in err and "Traceback" not in err, err
        assert {p.name: p.read_bytes() for p in copy.iterdir() if p.is_file()} == before
    # metrics.csv lost: the training resumes from the checkpoint and says which episodes are missing
    (run / "metrics.csv").unlink()
    assert main(["train", "--resume", str(run), "--episodes", "2"]) == 0
    assert f"note: {run / 'metrics.csv'} holds 0 episodes but the checkpoint is at episode 1; episode 1 is " \
           "missing from the curve" in capsys.readouterr().err
    assert [r["episode"] for r in _metrics(run)] == ["1"]  # the second episode (the column counts from 0)
    assert (run / "config.yaml").read_text() == good_config


def test_a_callers_stop_request_ends_the_training_after_its_episode_with_a_checkpoint(tmp_path):
    # a Ray trial trains outside the main thread, where no SIGTERM handler can be set: its sweep asks
    # through Trainer.stop_asked instead, polled once after each episode (episode = episodes done)
    from hdrl_planner.learning.stopping import StopRequested

    args = TrainArgs(algo="tbh-ddpg", episodes=10, backend="direct", tensorboard=False, checkpoint_every=100)
    t = Trainer(args, small_config(), tmp_path / "run")
    polled = []
    t.stop_asked = lambda: polled.append(t.episode) or t.episode >= 2
    try:
        with pytest.raises(StopRequested, match=r"^stopped after episode 2 on SIGTERM, checkpoint written$"):
            t.train(progress=False)
    finally:
        t.close()
    assert polled == [1, 2]
    assert torch.load(tmp_path / "run" / "checkpoint.pt", weights_only=False)["episode"] == 2
    assert len(_metrics(tmp_path / "run")) == 2 and not (tmp_path / "run" / "actors.pt").exists()


def test_stop_on_sigterm_sets_the_flag_then_stops_at_once_and_restores_the_handler():
    from hdrl_planner.learning.stopping import StopRequested, stop_on_sigterm

    before = signal.getsignal(signal.SIGTERM)
    with stop_on_sigterm() as stop:
        assert not stop.requested
        os.kill(os.getpid(), signal.SIGTERM)  # delivered to the main thread before kill returns
        assert stop.requested
        with pytest.raises(StopRequested, match="a second SIGTERM"):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1)  # the handler runs at the next bytecode at the latest
    assert signal.getsignal(signal.SIGTERM) is before


@pytest.mark.slow
@pytest.mark.ros
def test_ros_backend_gives_the_same_learning_curve_as_direct(tmp_path, monkeypatch):
    """Two training episodes with updates through the ROS 2 nodes (lockstep) equal the direct run."""
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", "17")
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "ros_log"))
    rows = {}
    actors = {}
    for backend in ("direct", "ros"):
        args = TrainArgs(algo="tbh-ddpg", episodes=2, backend=backend, tensorboard=False, checkpoint_every=1)
        t = Trainer(args, small_config(), tmp_path / backend)
        try:
            rows[backend] = [t.run_episode(e) for e in range(2)]
        finally:
            t.close()
        actors[backend] = [p.detach().clone() for p in t.agent.lower.actor.parameters()]
    assert rows["ros"] == rows["direct"]
    assert rows["direct"][1]["upper_updates"] > 0 and rows["direct"][1]["lower_updates"] > 0
    for a, b in zip(actors["direct"], actors["ros"]):
        assert torch.equal(a, b)


def test_a_model_keeps_the_potential_it_was_trained_with(tmp_path):
    # Trained with horizons [4, 8], the normalised potential, step weight 0.3 capped at 0.25 move
    # costs, move cost 0.02 and the stay flag, the
    # exported planner computes its inputs with them, whatever config it later flies under: its upper
    # input equals the trainer's on the same state, and differs from the input a default-potential
    # encoder computes there.
    t = make_trainer(tmp_path, "tbh-ddpg", "agent.upper_inputs=planner+field+land", "agent.upper_actor=per_option",
                     "agent.potential_horizons_slots=[4, 8]", "agent.field_step_weight=0.3", "agent.field_stay=true",
                     "agent.potential_normalised=true", "agent.field_move_cost=0.02", "agent.field_step_cap=0.25",
                     "agent.upper.learning_starts=4000", "agent.lower.learning_starts=4000")
    policy = LearnedPolicy.load(t.export())  # no agent config given: only what the file holds
    features = policy.inputs.features
    assert features.knowledge.horizons_slots == (4.0, 8.0) and features.field.field_step_weight == 0.3
    assert features.field.field_stay is True and features.knowledge.normalised is True
    assert (features.field.field_move_cost, features.field.field_step_cap) == (0.02, 0.25)
    sim = t.env.sim
    sim.reset(3)
    np.testing.assert_array_equal(policy.inputs.upper(sim), t.inputs.upper(sim))
    default = StateEncoder(t.encoder, "planner+field+land", t.config.agent.lower_inputs, t.scenario.num_nodes,
                           t.num_slots)
    assert not np.array_equal(default.upper(sim), t.inputs.upper(sim))
