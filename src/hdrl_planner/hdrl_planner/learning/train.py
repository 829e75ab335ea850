"""Training loop (Algorithm 1) for every algorithm, over either backend, resumable.

Per episode e (environment seed = ``seed * 100_003 + e``):

* per flight period: encode s(delta_n), the upper level picks an option, the UAV flies;
* per slot m: encode s(delta_{n,m}), the lower level picks the split, store
  <s(delta_{n,m}), a_b, r_lo, s(delta_{n,m+1})> in the lower buffer;
* store <s(delta_n), a_f, r_up, s(delta_{n+1})> in the upper buffer (r_up from eq. 13);
* one update per level once its buffer holds ``learning_starts`` transitions, after every
  ``update_every``-th period (1: every period).  The lower update and the experts' labels run
  during the next step (``MissionSim.while_next_step``): over ROS the nodes answer meanwhile, and
  the numbers are the same as in process.

A run directory holds ``config.yaml`` (the resolved config and run arguments), ``metrics.csv`` (one
row per episode), ``tb/`` (TensorBoard scalars), ``checkpoint.pt`` (networks, optimisers, both
buffers, RNG states, counters; written atomically every ``checkpoint_every`` episodes) and, at the
end, ``actors.pt`` (what a planner needs to fly).  ``resume`` continues exactly from the last
checkpoint: the metrics after it are dropped and recomputed identically.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np
import torch
import yaml

from uav_sim.flight import NUM_OPTIONS

from hdrl_interfaces.config import (Config, ConfigError, build_dataclass, config_from_dict, config_to_dict,
                                    has_node_mask, layout_node_counts, read_yaml)
from ..envs import HierarchicalUavEnv
from ..mission import MissionSim
from ..policies import reward_split
from ..oracle import ClimbPolicy
from ..layouts import RANDOM_LAYOUTS, FolderLayouts, is_layout_folder
from ..runner import run_episode
from hdrl_interfaces.scenario import BUILTIN, load_scenario
from .algorithms import Dims, algorithm_class, make_agent
from .experts import make_upper_expert
from .learned import LearnedPolicy, read_model_settings, trained_layout_nodes
from .encoder import ObservationEncoder
from .actors_file import agent_flies_any_node_count, inputs_see_maps
from .features import FieldSettings, NodePadding, StateEncoder
from .networks import ABSENT_NODE_SCORE
from .stopping import StopRequested, stop_on_sigterm
from .utils import set_single_thread

METRIC_FIELDS = ["episode", "reward", "collected_mb", "lost_mb", "remaining_mb", "collisions", "landed",
                 "crashed", "flight_periods", "upper_updates", "lower_updates", "critic_loss_upper",
                 "critic_loss_lower", "expert_driven", "scenario", "eval_reward", "wall_s"]

VALIDATION_LAYOUT_SEED = 31_337_000  # generator seeds of the model-selection layouts (test layouts use others)
#: The smallest map (cells per side) the CNN encoder takes: 2Y - 1 = 11 holds the 11 x 11 local crop
#: and pools to the 5 x 5 global view (encoder.ObservationEncoder).
MIN_ENCODER_MAP_CELLS = 6
LAYOUTS_DIR = "layouts"  # --scenario FOLDER: the run's copy of the folder's scenario files
EVAL_LAYOUTS_DIR = "eval_layouts"  # --eval-scenario FILE or FOLDER: the run's copy of its files
INIT_ACTORS_FILE = "init_actors.pt"  # --init-from MODEL: the run's copy of the model


def _counts_text(counts) -> str:
    """(5, 7, 12) -> "5, 7 and 12"."""
    words = [str(n) for n in counts]
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


@dataclass
class TrainArgs:
    algo: str = "tbh-ddpg"
    scenario: str = "1"
    episodes: int = 1500
    seed: int = 0
    backend: str = "ros"
    checkpoint_every: int = 50
    encoder_seed: int = 0
    tensorboard: bool = True
    preset: str = "paper"
    eval_every: int = 0  # noise-free evaluation every N episodes; the best actors go to actors_best.pt
    eval_episodes: int = 3
    # the layouts of those evaluations: a built-in name, a scenario file or a folder ("": the
    # training layouts, for --scenario random scenarios 1-3 and three validation layouts)
    eval_scenario: str = ""
    # hdrl train --init-from: the actors file (a path, a run directory or a shipped model's name) the
    # actors start from, trained with its settings ("": from scratch)
    init_from: str = ""


class DiskWriteError(OSError):
    """A training file (checkpoint, actors, metrics) could not be written: disk full, quota, I/O.
    The message names the file, the error and what is left intact."""


def save_atomically(obj: Any, path: Path) -> None:
    """``torch.save(obj)`` into ``path`` through ``path.tmp``: written, flushed, fsynced, then renamed
    over ``path``.  Any failure removes the .tmp and leaves the previous ``path`` as it was; a
    failed write (ENOSPC...) raises :class:`DiskWriteError`.  (A Python file object, not a path:
    torch then reports the OSError itself instead of an opaque RuntimeError of its zip writer.)"""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "wb") as f:
            torch.save(obj, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            tmp.unlink()
        except OSError:
            pass
        if isinstance(exc, OSError) and not isinstance(exc, DiskWriteError):
            raise DiskWriteError(exc.errno, f"cannot write {path}: {exc.strerror or exc}") from exc
        raise


def episode_seed(seed: int, episode: int) -> int:
    return seed * 100_003 + episode


class Progress:
    """One status line: episode, reward, moving average, episodes/min, ETA."""

    def __init__(self, total: int, start: int, stream=sys.stderr, window: int = 100) -> None:
        self.total, self.start, self.stream, self.window = total, start, stream, window
        self.t0 = time.monotonic()
        self.rewards: list[float] = []
        self.tty = stream.isatty()
        self._last_print = 0.0

    def update(self, episode: int, reward: float, final: bool = False) -> None:
        self.rewards.append(reward)
        now = time.monotonic()
        done = episode + 1 - self.start
        rate = done / max(now - self.t0, 1e-9) * 60.0
        eta_s = (self.total - episode - 1) / max(rate / 60.0, 1e-9)
        avg = float(np.mean(self.rewards[-self.window:]))
        line = (f"episode {episode + 1}/{self.total}  reward {reward:9.2f}  avg{self.window} {avg:9.2f}  "
                f"{rate:6.1f} ep/min  ETA {int(eta_s // 60):d}m{int(eta_s % 60):02d}s")
        if self.tty:
            print("\r" + line, end="\n" if final else "", file=self.stream, flush=True)
        elif final or now - self._last_print >= 10.0 or done == 1:
            print(line, file=self.stream, flush=True)
            self._last_print = now


class Trainer:
    #: Polled once per episode: True asks the training to stop as on a SIGTERM (:mod:`.stopping`).
    #: For a training outside the main thread, where no signal handler can be set (a Ray trial).
    stop_asked: Callable[[], bool] | None = None

    def __init__(self, args: TrainArgs, config: Config, run_dir: Path, backend_options: dict | None = None) -> None:
        algorithm_class(args.algo)  # ValueError for a name the registry does not know
        set_single_thread()
        self.args, self.config, self.run_dir = args, config, Path(run_dir)
        self.random_layouts = args.scenario == RANDOM_LAYOUTS
        folder = self._layout_folder()  # --scenario FOLDER (else None)
        self.layout_stream = self.random_layouts or folder is not None  # a new layout every episode
        if self.layout_stream and args.backend != "direct":  # before the folder's files are read
            what = ("random trains on a new layout" if self.random_layouts else
                    f"{args.scenario} (a folder) trains on one of its layouts")
            raise ConfigError([f"--scenario {what} every episode; the ROS nodes hold one scenario, so it needs "
                               "--backend direct"])
        self.init_path, self.init_meta, settings = self._init_actors()  # --init-from MODEL (else None x 3)
        if settings is not None:  # the model's networks and inputs: trained with its settings
            self.config = config = replace(config, agent=replace(config.agent, **settings))
        self.folder = self._folder_layouts(folder) if folder is not None else None  # the user's layouts
        self.scenario = self._layout(0) if self.layout_stream else load_scenario(args.scenario, config)
        a = self._agent_config()  # before any node starts
        self.env = HierarchicalUavEnv(self.scenario, config, args.backend, **(backend_options or {}))
        self.encoder = ObservationEncoder(map_size=self._encoder_map_size(a), seed=args.encoder_seed)
        m = config.episode.slots_per_period
        self.num_slots = m
        num_nodes = a.max_layout_nodes if a.node_mask else self.scenario.num_nodes
        # agent.random_layout_nodes: the inputs of every count, padded to the largest
        self.padding = (NodePadding(self.encoder, a.upper_inputs, a.lower_inputs, num_nodes, m, FieldSettings.of(a))
                        if a.node_mask else None)
        self.inputs = self.padding or StateEncoder(self.encoder, a.upper_inputs, a.lower_inputs, num_nodes, m,
                                                   FieldSettings.of(a))
        self.dims = Dims(self.inputs.upper_dim, self.inputs.lower_dim, num_nodes, m)
        self.agent = make_agent(args.algo, self.dims, a, args.seed)
        self.experts = (a.expert_episodes > 0 or a.expert_flies_upper or self.agent.upper_expert
                        or self.agent.lower_expert)
        self.oracle = None  # the upper level's expert (learning/experts.py)
        if self.experts:
            self.oracle = make_upper_expert(a.upper_expert)
            if isinstance(self.oracle, ClimbPolicy):
                # the rule's potential is the inputs' (same config horizons): one computation per period
                self.oracle.knowledge = self.inputs.features.knowledge
        self.eval_layouts = self._eval_layouts()  # --eval-scenario (else None: evaluate_now's defaults)
        self.best_eval = -float("inf")
        self.episode = 0  # next episode to run
        self.writer = None

    def _init_actors(self) -> tuple[Path | None, dict | None, dict | None]:
        """The actors file of ``--init-from``, its metadata and the settings it was trained with
        (:func:`~.learned.read_model_settings`), else (None, None, None): the run's own copy
        (``RUN/init_actors.pt``) once it has one, so a resumed run needs nothing outside its
        directory.  A model of another algorithm is refused."""
        copy = self.run_dir / INIT_ACTORS_FILE
        if not copy.is_file() and not self.args.init_from:
            return None, None, None
        path, meta, settings = read_model_settings(copy if copy.is_file() else self.args.init_from)
        if meta.get("algo") != self.args.algo:
            raise ConfigError([f"--init-from {self.args.init_from}: {path} holds {meta.get('algo')} actors, not "
                               f"{self.args.algo}'s (give --algo {meta.get('algo')}, or leave --algo out)"])
        return path, meta, settings

    def _layout_folder(self) -> Path | None:
        """The folder of ``--scenario FOLDER``, else None: the run's own copy, ``RUN/layouts/``, once
        it has one (:meth:`write_run_config`), so a resumed run flies what it began with, whatever
        became of the folder since."""
        copy = self.run_dir / LAYOUTS_DIR
        if copy.is_dir():
            return copy
        return Path(self.args.scenario) if is_layout_folder(self.args.scenario) else None

    def _folder_layouts(self, folder: Path) -> FolderLayouts:
        """The layouts of ``folder`` (:class:`~hdrl_planner.layouts.FolderLayouts`), checked against
        the inputs: maps of several sizes only where the inputs see no maps."""
        layouts = FolderLayouts(folder, self.config)
        sizes = layouts.map_sizes
        a = self.config.agent
        if len(sizes) > 1 and inputs_see_maps(self.args.algo, a.upper_inputs, a.lower_inputs):
            raise ConfigError([f"{self.args.scenario}: the layouts have maps of several sizes ("
                               + "; ".join(f"{y} x {y}: {', '.join(names)}" for y, names in sorted(sizes.items()))
                               + f"), and agent.upper_inputs {a.upper_inputs} / agent.lower_inputs {a.lower_inputs} "
                               "see the maps, whose size fixes the network inputs: train each map size on its own, "
                               "or with inputs without maps (the default preset's)"])
        return layouts

    def _eval_layouts(self):
        """The scenarios of ``--eval-scenario`` (a built-in name, a scenario file or a folder), else
        None; from the run's copy ``RUN/eval_layouts/`` once it has one.  Each must fit the actors
        (:func:`~.actors_file.fit_problem`: the node count unless they pool the nodes, the slots,
        the map size where they see the maps)."""
        from .actors_file import describe_actors, fit_problem

        ref, copy = self.args.eval_scenario, self.run_dir / EVAL_LAYOUTS_DIR
        self._eval_files: list[Path] = []  # what write_run_config copies
        if copy.is_dir():
            scenarios = FolderLayouts(copy, self.config).scenarios
        elif not ref:
            return None
        elif is_layout_folder(ref):
            layouts = FolderLayouts(ref, self.config)
            scenarios, self._eval_files = layouts.scenarios, layouts.files
        else:
            scenarios = [load_scenario(ref, self.config)]
            self._eval_files = [] if ref in BUILTIN else [Path(ref)]
        meta = self.agent.export_actors(self.encoder, "")
        unfit = [sc.name for sc in scenarios
                 if fit_problem("", meta, sc.num_nodes, self.num_slots, sc.world.size, "")]
        if unfit:
            names = ", ".join(unfit[:3]) + (f" and {len(unfit) - 3} more" if len(unfit) > 3 else "")
            raise ConfigError([f"--eval-scenario {ref}: the actors of this training cannot fly {len(unfit)} of its "
                               f"{len(scenarios)} layouts ({names}): they are {describe_actors(meta)}. Evaluation "
                               "layouts need the training's node count (unless the actors pool the nodes: --set "
                               "agent.upper_actor=per_option_land_pooled) and, where the inputs see the maps, its "
                               "map size"])
        return scenarios

    def _encoder_map_size(self, a) -> int:
        """The CNN encoder's input size, 2Y - 1 for the Y x Y map (eq. 14's maps, UAV-centred).  A map
        smaller than :data:`MIN_ENCODER_MAP_CELLS` is refused where the inputs see the maps (the
        11 x 11 local crop and the 5 x 5 pooled view do not fit); inputs without maps never use the
        encoder, which is then built at that smallest size."""
        size = self.scenario.world.size
        if size >= MIN_ENCODER_MAP_CELLS:
            return 2 * size - 1
        if inputs_see_maps(self.args.algo, a.upper_inputs, a.lower_inputs):
            raise ConfigError([f"{self.args.scenario}: the map of {self.scenario.name} is {size} x {size}; the inputs "
                               f"{a.upper_inputs} / {a.lower_inputs} see the maps through the CNN encoder, which "
                               f"needs maps of at least {MIN_ENCODER_MAP_CELLS} x {MIN_ENCODER_MAP_CELLS}: train "
                               "with inputs without maps (the default preset's)"])
        return 2 * MIN_ENCODER_MAP_CELLS - 1

    def _agent_config(self):
        """``config.agent``, checked against the node counts of the training layouts.  Several
        counts (``agent.random_layout_nodes`` of --scenario random, or a folder's layouts) pad the
        inputs to the largest and need actors none of whose weights depends on the count; for a
        folder the counts are its layouts' (``random_layout_nodes`` stays for --scenario random)."""
        a, algo = self.config.agent, self.args.algo
        if a.node_mask and not self.random_layouts:
            where = (f"the layouts of {self.args.scenario} bring their own ({_counts_text(self.folder.node_counts)} "
                     "nodes): drop the key" if self.folder is not None else
                     f"this training flies scenario {self.args.scenario} alone (drop the key, or train --scenario random)")
            raise ConfigError([f"agent.random_layout_nodes is the node counts of --scenario random; {where}"])
        if self.folder is not None and len(self.folder.node_counts) > 1:
            a = replace(a, random_layout_nodes=self.folder.node_counts)
        if self.init_meta is not None:  # the model's actors: its checks (its settings cannot change)
            return self._init_node_mask(a)
        if a.node_mask and not agent_flies_any_node_count(algo, a):
            what = (f"the layouts of {self.args.scenario} have {_counts_text(self.folder.node_counts)} nodes"
                    if self.folder is not None else "agent.random_layout_nodes")
            raise ConfigError([f"{what}: {algo}'s actors depend on the node count (layouts of several counts train "
                               "tbh-ddpg or tdma-ddpg with actors that pool the nodes: --set "
                               "agent.upper_actor=per_option_land_pooled --set agent.lower_actor=per_node)"])
        return a

    def _init_node_mask(self, a):
        """``--init-from``: the training's inputs end with the node mask exactly where the model's do
        (a model that learned several node counts has one more input per node); and every training
        layout must fit the model (:func:`~.actors_file.fit_problem`)."""
        from .actors_file import fit_problem

        meta, source = self.init_meta, f"--init-from {self.args.init_from}"
        model_mask = has_node_mask(trained_layout_nodes(meta))  # as LearnedPolicy flies it
        if model_mask and not a.node_mask:  # the model's mask over this training's own counts
            a = replace(a, random_layout_nodes=self.node_counts)
        if model_mask != a.node_mask:
            why = ("it learned several node counts, and its inputs end with a node mask that a training of 7 "
                   "nodes alone has not: fine-tune the 7-node model (default) instead" if model_mask else
                   "it learned one node count, without the node mask that layouts of several counts need: "
                   "fine-tune a model that learned several (many_nodes), or train from scratch")
            raise ConfigError([f"{source}: {self.init_path} cannot start this training: {why}"])
        layouts = self.folder.scenarios if self.folder is not None else [] if self.random_layouts else [self.scenario]
        for sc in layouts:
            problem = fit_problem(source, meta, sc.num_nodes, self.config.episode.slots_per_period, sc.world.size,
                                  f"the training layout {sc.name}", hint="Fine-tune a model that fits these layouts "
                                  "(default and many_nodes pool the nodes and see no maps), or train from scratch")
            if problem:
                raise ConfigError([problem])
        return a

    def start_from_init_actors(self) -> None:
        """``--init-from``: the actors (and the DDPG target actors) take the model's weights, and the
        frozen CNN encoder its weights where the inputs see the maps; the critics start as built."""
        from .learned import read_actors

        actors = read_actors(self.init_path)
        try:
            self.agent.load_actors(actors)
            if inputs_see_maps(self.args.algo, self.config.agent.upper_inputs, self.config.agent.lower_inputs):
                self.encoder.load_state_dict(actors["encoder"])
        except (KeyError, RuntimeError) as exc:
            reason = str(exc).strip().splitlines()[0][:300] if str(exc).strip() else type(exc).__name__
            raise ConfigError([f"--init-from {self.args.init_from}: the actors of {self.init_path} do not fit this "
                               f"training's networks: {reason}"]) from None

    @property
    def layouts_text(self) -> str:
        """What the training flies, in words (``hdrl train``'s first line)."""
        if self.folder is not None:
            n = len(self.folder.files)
            return (f"the {n} layout{'s' if n != 1 else ''} of {self.args.scenario} "
                    f"({_counts_text(self.folder.node_counts)} nodes; one per episode, under the 8 symmetries)")
        if self.random_layouts:
            return "random layouts (the built-in images and generator layouts)"
        return f"scenario {self.args.scenario}"

    @property
    def node_counts(self) -> tuple[int, ...]:
        """The node counts of the training layouts (in the actors file: ``learned_node_counts``)."""
        if self.folder is not None:
            return self.folder.node_counts
        if self.random_layouts:
            return layout_node_counts(self.config.agent.random_layout_nodes)
        return (self.scenario.num_nodes,)

    def _pad(self, per_node: np.ndarray, fill: float = 0.0) -> np.ndarray:
        """A per-node vector of this episode's layout (a split, scores) at the agent's node count."""
        return per_node if self.padding is None else self.padding.split(per_node, fill)

    def _layout(self, episode: int):
        from ..layouts import training_layout

        if self.folder is not None:
            return self.folder.layout(episode, self.args.seed)
        return training_layout(episode, self.args.seed, self.config)

    # ---- run directory ----------------------------------------------------------------------------
    def write_run_config(self) -> None:
        self.run_dir.mkdir(parents=True, exist_ok=True)
        meta = {"train": asdict(self.args), "config": config_to_dict(self.config),
                "dims": asdict(self.dims), "torch": str(torch.__version__)}
        (self.run_dir / "config.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))
        # the run's own copies of the layouts it trains and evaluates on (_folder_layouts, _eval_layouts)
        for name, files in ((LAYOUTS_DIR, self.folder.files if self.folder is not None else []),
                            (EVAL_LAYOUTS_DIR, self._eval_files)):
            copy = self.run_dir / name
            for path in files:
                if path.parent != copy:
                    copy.mkdir(exist_ok=True)
                    shutil.copyfile(path, copy / path.name)
        if self.init_path is not None and self.init_path != self.run_dir / INIT_ACTORS_FILE:
            shutil.copyfile(self.init_path, self.run_dir / INIT_ACTORS_FILE)

    @staticmethod
    def read_run_config(run_dir: Path) -> tuple[TrainArgs, Config]:
        path = Path(run_dir) / "config.yaml"
        if not path.exists():
            raise FileNotFoundError(f"{run_dir}: not a training run (no config.yaml)")
        from .algorithms import ALGOS
        from .presets import PRESETS

        # a damaged or hand-edited config.yaml: every problem named, not a traceback
        meta = read_yaml(path)
        problems: list[str] = []
        if not isinstance(meta, dict) or not {"train", "config"} <= set(meta):
            raise ConfigError([f"{path}: not a training run's config.yaml (expected the mappings train: and "
                               f"config: that hdrl train writes)"])
        targs = build_dataclass(TrainArgs, meta["train"], "train", problems)
        for name, choices in (("algo", ALGOS), ("backend", ("ros", "direct")), ("preset", PRESETS)):
            if not problems and getattr(targs, name) not in choices:
                problems.append(f"train.{name}: unknown {name} {getattr(targs, name)!r}; one of {', '.join(choices)}")
        if problems:
            raise ConfigError([f"{path}: {p}" for p in problems])
        return targs, config_from_dict(meta["config"], f"{path}: config")

    def _open_metrics(self, keep_rows: int) -> None:
        path = self.run_dir / "metrics.csv"
        rows: list[dict] = []
        if keep_rows > 0:
            if path.exists():
                with path.open(errors="replace") as f:
                    rows = [r for r in csv.DictReader(f) if r.get("episode")][:keep_rows]
            if len(rows) < keep_rows:  # a metrics.csv lost, cut short or edited: the curve has a gap, said once
                gap = f"episode {keep_rows} is" if len(rows) + 1 == keep_rows else f"episodes {len(rows) + 1}-{keep_rows} are"
                print(f"note: {path} holds {len(rows)} episodes but the checkpoint is at episode {keep_rows}; "
                      f"{gap} missing from the curve", file=sys.stderr)
        self._metrics_file = path.open("w", newline="")
        # extrasaction: a column this version does not write (an edited file) is dropped, not an error
        self._metrics = csv.DictWriter(self._metrics_file, fieldnames=METRIC_FIELDS, extrasaction="ignore")
        self._metrics.writeheader()
        for r in rows:
            self._metrics.writerow(r)
        self._metrics_file.flush()
        if self.args.tensorboard and self.writer is None:
            from torch.utils.tensorboard import SummaryWriter

            self.writer = SummaryWriter(str(self.run_dir / "tb"), purge_step=keep_rows)

    def save_checkpoint(self) -> None:
        state = {"episode": self.episode, "agent": self.agent.state_dict(with_buffers=True),
                 "torch_rng": torch.get_rng_state(), "best_eval": self.best_eval}
        # atomic: a kill or a full disk never leaves half a checkpoint (nor a checkpoint.pt.tmp)
        save_atomically(state, self.run_dir / "checkpoint.pt")

    def load_checkpoint(self) -> None:
        path = self.run_dir / "checkpoint.pt"
        if not path.exists():
            self.episode = 0
            return
        try:  # a damaged checkpoint (a copy cut short, another file under its name): named, not a traceback
            state = torch.load(path, map_location="cpu", weights_only=False)
            self.agent.load_state_dict(state["agent"])
            torch.set_rng_state(state["torch_rng"])
            self.episode = int(state["episode"])
            self.best_eval = float(state.get("best_eval", -float("inf")))
        except Exception as exc:  # noqa: BLE001 - torch.load and load_state_dict raise many kinds
            raise ConfigError([f"{path}: not a checkpoint this run can continue from ({type(exc).__name__}: "
                               f"{str(exc).splitlines()[0][:200] if str(exc) else 'no detail'}); the run's "
                               f"metrics and actors are as they were. Restore the file, or delete it to train "
                               f"the run again from episode 0"]) from None

    # ---- one episode --------------------------------------------------------------------------------
    def run_episode(self, episode: int, explore: bool = True, learn: bool = True) -> dict[str, Any]:
        """Algorithm 1 for one episode.  With experts on (``agent.expert_episodes`` or an
        ``expert_weight``), the upper expert (``agent.upper_expert``) labels every flight period and
        the reward-aware split every slot (TBJN-DDPG: the period's splits join its joint label);
        during the first ``expert_episodes`` episodes the experts also fly (their actions are
        stored), afterwards the learner flies and the experts only label (DAgger-style)."""
        env, agent, sim = self.env, self.agent, self.env.sim
        if self.layout_stream and learn:
            self.scenario = self._layout(episode)
            env.sim = sim = MissionSim(self.scenario, self.config)
        agent.set_episode(episode)
        env.reset(episode_seed(self.args.seed, episode))
        drive = self.experts and learn and episode < self.config.agent.expert_episodes
        expert_upper = drive or self.config.agent.expert_flies_upper  # the expert flies the upper level
        label_upper = learn and (expert_upper or agent.upper_expert)  # labels only where they are used
        label_lower = learn and (drive or agent.lower_expert)
        # TBJN-DDPG: the period's reward-aware splits join the upper label (HierarchicalAgent.upper_label_dim)
        label_splits_up = learn and agent.upper_expert and agent.splits_in_upper_label
        no_split = np.zeros(self.dims.num_nodes, dtype=np.float32)
        if self.oracle is not None and learn:
            self.oracle.reset(sim, episode_seed(self.args.seed, episode))
        onehot = np.eye(NUM_OPTIONS, dtype=np.float32)
        critic_losses: dict[str, list[float]] = {"upper": [], "lower": []}

        def update(level: str) -> None:
            losses = agent.update_level(level)
            if f"{level}/critic_loss" in losses:
                critic_losses[level].append(losses[f"{level}/critic_loss"])

        done = False
        s_up = self.inputs.upper(sim)
        while not done:
            option, a_up = agent.act_upper(s_up, explore)
            # the upper expert's option in the state before this flight
            up_label = expert_label(sim, lambda: self.oracle.option(sim), label_upper, now=expert_upper)
            if expert_upper and up_label:
                # the expert flies; scores whose argmax is its option; TBJN-DDPG's joint action keeps
                # the actor's bandwidth scores after them (the split its slots fly, agents.act_lower)
                option = up_label[0]
                a_up = np.concatenate([onehot[option] * 3.0, a_up[NUM_OPTIONS:]]).astype(np.float32)
            _obs, _r_f, done, info = env.flight_step(option)
            e_up = onehot[up_label[0]] if up_label else None
            slot = 0
            s_lo = None
            split_labels: list[list] = []  # TBJN-DDPG: each flown slot's expert split, for the upper label
            while not info["period_done"]:
                if s_lo is None and agent.needs_lower_features:
                    s_lo = self.inputs.lower(sim, slot)
                ratios, a_lo = agent.act_lower(s_lo, slot, explore, sim=sim)
                # the reward-aware split of the state before this slot's step
                lo_label = expert_label(sim, lambda: (reward_split(sim, self.config.agent.lower_expert_margin_mb,
                                                                   self.config.agent.lower_expert_save)
                                                      / sim.bandwidth_hz).astype(np.float32),
                                        (label_lower and a_lo is not None) or label_splits_up,
                                        now=drive and a_lo is not None)
                if label_splits_up:
                    split_labels.append(lo_label)
                if drive and lo_label and a_lo is not None:  # the expert flies its split
                    ratios = lo_label[0].astype(np.float64)
                    # scores whose softmax is the split (a padded node: the score of an absent one)
                    a_lo = self._pad(np.log(lo_label[0] + 1e-6), ABSENT_NODE_SCORE).astype(np.float32)
                _obs, r_lo, done, info = env.slot_step(ratios[:sim.num_nodes])  # padded nodes: no band
                e_lo = self._pad(lo_label[0]) if lo_label else None
                slot += 1
                if learn and a_lo is not None:
                    s_lo_next = self.inputs.lower(sim, slot % self.num_slots)
                    agent.lower_buffer.add(s_lo, a_lo, r_lo, s_lo_next, done,
                                           expert=e_lo if agent.lower_expert else None)
                    # within the period the next slot's inputs are these (slot_step already began
                    # that slot), so they are not computed twice
                    s_lo = s_lo_next
                else:
                    s_lo = None
            s_up_next = self.inputs.upper(sim)
            if e_up is not None and label_splits_up:  # slots the episode did not fly: zeros (no loss)
                e_up = np.concatenate([e_up] + [lab[0] for lab in split_labels]
                                      + [no_split] * (self.num_slots - len(split_labels)))
            if learn:
                agent.upper_buffer.add(s_up, a_up, float(info["r_up"]), s_up_next, done,
                                       expert=e_up if agent.upper_expert else None)
                # Algorithm 1's updates after the period.  The next option is chosen by the upper actor
                # alone, so the lower update can wait for the next flight step: over ROS it runs while
                # uav_sim answers the flight (MissionSim.while_next_step), with the same numbers.
                agent.count_period()
                update("upper")
                if done:
                    update("lower")
                else:
                    sim.while_next_step(lambda: update("lower"))
            s_up = s_up_next
        s = sim.summary()
        return {
            "episode": episode, "reward": s["reward"], "collected_mb": s["collected_mb"], "lost_mb": s["lost_mb"],
            "remaining_mb": s["remaining_mb"], "collisions": s["collisions"], "landed": int(s["landed"]),
            "crashed": int(s["crashed"]), "flight_periods": s["flight_periods"],
            "upper_updates": len(critic_losses["upper"]), "lower_updates": len(critic_losses["lower"]),
            "critic_loss_upper": float(np.mean(critic_losses["upper"])) if critic_losses["upper"] else "",
            "critic_loss_lower": float(np.mean(critic_losses["lower"])) if critic_losses["lower"] else "",
            "expert_driven": int(drive), "scenario": s["scenario"], "eval_reward": "",
        }

    def evaluate_now(self) -> float:
        """Noise-free mean reward of the current actors on the evaluation layouts (for random-layout
        training: scenarios 1-3 and three generator layouts of the validation seed
        ``VALIDATION_LAYOUT_SEED``; for a folder: its layouts as written; else the training
        scenario; ``--eval-scenario``'s where given), ``eval_episodes`` episodes each."""
        from ..layouts import random_scenario_dict
        from hdrl_interfaces.scenario import scenario_from_dict
        from .evaluate import EVAL_SEED_BASE

        scenarios = [self.scenario]
        if self.eval_layouts is not None:
            scenarios = self.eval_layouts
        elif self.folder is not None:
            scenarios = self.folder.scenarios
        elif self.random_layouts:
            scenarios = [load_scenario(k, self.config) for k in ("1", "2", "3")]
            scenarios += [scenario_from_dict(random_scenario_dict(VALIDATION_LAYOUT_SEED + k), f"validation-{k}",
                                             self.config) for k in range(3)]
        policy = LearnedPolicy(self.agent.export_actors(self.encoder, self.scenario.name), self.config.agent)
        rewards = []
        for sc in scenarios:
            sim = MissionSim(sc, self.config)
            for k in range(self.args.eval_episodes):
                rewards.append(run_episode(sim, policy, EVAL_SEED_BASE + 999_000 + k)["reward"])
        return float(np.mean(rewards))

    # ---- the loop -------------------------------------------------------------------------------------
    def train(self, resume: bool = False, stop_after: int | None = None, progress: bool = True) -> Path:
        """Run until ``args.episodes`` (or ``stop_after`` more episodes); returns the run directory.
        A SIGTERM stops it at the end of an episode with a checkpoint (:mod:`.stopping`)."""
        if resume:
            self.load_checkpoint()
        if self.episode == 0 and self.init_meta is not None:  # a new run, or one stopped before its first checkpoint
            self.start_from_init_actors()
        if not resume:
            self.write_run_config()
        self._open_metrics(self.episode)
        bar = Progress(self.args.episodes, self.episode) if progress else None
        end = self.args.episodes if stop_after is None else min(self.args.episodes, self.episode + stop_after)
        try:
            with stop_on_sigterm(self.stop_asked) as stop:
                self._loop(end, bar, stop)
            if self.episode >= self.args.episodes:
                self.export()
            if stop.requested:  # in the last episode of this call: the process still stops
                done = "the training is complete" if self.episode >= self.args.episodes else "checkpoint written"
                raise StopRequested(f"stopped after episode {self.episode} on SIGTERM, {done}")
        finally:
            self._metrics_file.close()
            if self.writer is not None:
                self.writer.close()
        return self.run_dir

    def _loop(self, end: int, bar, stop) -> None:
        """Episodes until ``end``; on a SIGTERM (``stop``, :mod:`.stopping`) it stops at the end of
        the episode with a checkpoint, raising :class:`StopRequested`."""
        saved = self.episode  # the episode of the latest checkpoint (a resumed run starts at one)
        while self.episode < end:
            t0 = time.monotonic()
            try:
                row = self.run_episode(self.episode)
            except Exception as exc:  # the ROS nodes got the SIGTERM too (one process group)
                if stop.requested:
                    raise StopRequested(f"stopped in episode {self.episode} on SIGTERM ({type(exc).__name__}: "
                                        f"{exc}); the checkpoint of episode {saved} stays") from exc
                raise
            if self.args.eval_every > 0 and (self.episode + 1) % self.args.eval_every == 0:
                row["eval_reward"] = score = self.evaluate_now()
                if score > self.best_eval:  # model selection on noise-free evaluations
                    self.best_eval = score
                    self.export(self.run_dir / "actors_best.pt")
            row["wall_s"] = round(time.monotonic() - t0, 4)
            self._metrics.writerow(row)
            self._metrics_file.flush()
            if self.writer is not None:
                for key in ("reward", "collected_mb", "lost_mb", "collisions", "landed", "flight_periods"):
                    self.writer.add_scalar(f"episode/{key}", float(row[key]), self.episode)
                for key in ("critic_loss_upper", "critic_loss_lower"):
                    if row[key] != "":
                        self.writer.add_scalar(f"loss/{key}", float(row[key]), self.episode)
            self.episode += 1
            if bar is not None:
                bar.update(self.episode - 1, row["reward"], final=self.episode == end)
            stop.poll()  # a SIGTERM set it already; a caller's request (stop_asked) is read here
            if self.episode % self.args.checkpoint_every == 0 or self.episode == end or stop.requested:
                self.save_checkpoint()
                saved = self.episode
            if stop.requested and self.episode < end:
                raise StopRequested(f"stopped after episode {self.episode} on SIGTERM, checkpoint written")

    def export(self, path: Path | None = None) -> Path:
        path = path or self.run_dir / "actors.pt"
        path.parent.mkdir(parents=True, exist_ok=True)
        extra = {"episodes": self.episode, "seed": self.args.seed, "config_overrides_note":
                 "trained with the config in config.yaml next to this file",
                 "learned_node_counts": list(self.node_counts)}  # actors_file.learned_node_counts
        name = Path(self.args.scenario).name if self.folder is not None else self.scenario.name
        save_atomically(self.agent.export_actors(self.encoder, name, extra), path)
        return path

    def close(self) -> None:
        self.env.close()


def expert_label(sim, compute: Callable[[], Any], wanted: bool, now: bool) -> list:
    """An expert's label of the state before the next step, in a list that holds it once computed:
    at once when ``now`` (the expert flies: its action is needed before the step), else during the
    step (``MissionSim.while_next_step``: over ROS while the node answers), so it is there after
    the step; an empty list when not ``wanted``."""
    out: list = []
    if wanted:
        if now:
            out.append(compute())
        else:
            sim.while_next_step(lambda: out.append(compute()))
    return out


def read_metrics(run_dir: Path) -> list[dict[str, float]]:
    with (Path(run_dir) / "metrics.csv").open() as f:
        return [{k: _number(v) for k, v in r.items()} for r in csv.DictReader(f)]


def _number(v):
    """A metrics cell as float (nan when empty); text columns (scenario) stay text."""
    if v in ("", None):
        return float("nan")
    try:
        return float(v)
    except ValueError:
        return v


def dumps(obj: Any) -> str:
    return json.dumps(obj, default=float)
