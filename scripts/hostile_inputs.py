#!/usr/bin/env python3
"""Hostile-input suite (issue 8): run the ``hdrl`` CLI on bad files, values and models, one
subprocess per case with a 4 s timeout, and classify each outcome:

* ``clear``     -- refused: exit 1 (validate) or 2, an ``error:``/problem line on stderr or stdout,
                   no traceback, nothing written;
* ``ok``        -- accepted and finished (expected only for the valid controls; an episode's JSON
                   must hold no null, i.e. no NaN/inf);
* ``accepted``  -- a bad input that exited 0 (a failure);
* ``traceback`` -- a Python traceback, or an exit status other than 0/1/2;
* ``hang``      -- still running after the timeout;
* ``written``   -- refused, but it left files behind.

Usage: ``python scripts/hostile_inputs.py [-k SUBSTRING] [--timeout 4] [--json]``; the exit status
is 1 when any case is not as expected.  Needs the packages importable (PYTHONPATH or the venv).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
PKG = REPO / "src" / "hdrl_planner" / "hdrl_planner"
MODEL = PKG / "models" / "tbh_ddpg_default.pt"
MODEL_7_NODES = PKG / "models" / "tbh_ddpg_scenario1.pt"  # a model that flies 7 nodes on 16 x 16 maps only
SHARED = REPO / "src" / "hdrl_interfaces" / "hdrl_interfaces"  # default.yaml and the scenarios
SC1 = SHARED / "scenarios" / "scenario_1.yaml"
HDRL = [sys.executable, "-c", "import sys; from hdrl_planner.cli import main; sys.exit(main())"]

SMALL = {"name": "small", "map": ["...L.", ".....", "..C..", ".F...", "T...."],
         "iot_nodes": [{"cell": [2, 0], "data_mb": 10}, {"cell": [4, 3], "data_mb": 20}],
         "jammers": [{"cell": [4, 0]}]}


@dataclass
class Case:
    name: str
    args: list[str]  # {d} is replaced by the case directory
    files: dict[str, str | bytes] = field(default_factory=dict)
    good: bool = False  # a valid control: must be accepted
    timeout: float | None = None  # a valid control that imports torch and flies a learned episode may take longer


def ydump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False)


def cases() -> list[Case]:
    out: list[Case] = []

    def cfg_case(name, text, good=False):
        out.append(Case(f"validate-config:{name}", ["validate", "{d}/c.yaml"], {"c.yaml": text}, good))

    def sc_case(name, data_or_text, good=False, extra=()):
        text = data_or_text if isinstance(data_or_text, (str, bytes)) else ydump(data_or_text)
        out.append(Case(f"validate-scenario:{name}", ["validate", "{d}/s.yaml", *extra], {"s.yaml": text}, good))
        out.append(Case(f"episode-scenario:{name}", ["episode", "--policy", "greedy", "--json", "--scenario",
                                                     "{d}/s.yaml"], {"s.yaml": text}, good))

    def set_case(name, value, good=False, policy="greedy"):
        out.append(Case(f"episode-set:{name}", ["episode", "--policy", policy, "--json", "--set", value], good=good))

    # ---- files: shape, size, encoding, YAML features ------------------------------------------------
    bomb = "a: &a [x,x,x,x,x,x,x,x,x]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(9))
    files = {
        "empty": "", "blank": "\n\n   \n", "comment-only": "# nothing here\n", "null-doc": "~\n",
        "list-doc": "- 1\n- 2\n", "scalar-doc": "42\n", "string-doc": "hello\n",
        "bad-syntax": "uav: {energy_max: 9\n", "tab-indent": "uav:\n\tenergy_max: 9\n",
        "two-docs": "uav: {}\n---\nfield: {}\n", "dup-key": "uav: {energy_max: 80}\nuav: {energy_max: 10}\n",
        "dup-nested-key": "uav:\n  energy_max: 80\n  energy_max: 10\n",
        "yaml-bomb": bomb, "recursive-alias": "uav: &a {x: *a}\n", "deep-nesting": "a: " + "[" * 5000 + "]" * 5000 + "\n",
        "deep-mapping": "a: " + "{b: " * 3000 + "1" + "}" * 3000 + "\n",
        "huge-int": "uav: {energy_max: " + "9" * 6000 + "}\n", "big-int": "uav: {energy_max: " + "9" * 400 + "}\n",
        "unhashable-key": "? [1, 2]\n: 3\n", "binary-tag": "uav: {energy_max: !!binary aGVsbG8=}\n",
        "python-tag": "uav: !!python/object/apply:os.system ['true']\n", "date-value": "uav: {energy_max: 2001-01-01}\n",
        "long-key": "uav: {" + "k" * 100_000 + ": 1}\n", "long-string": "agent: {upper_inputs: " + "x" * 200_000 + "}\n",
        "many-unknown": "".join(f"k{i}: {i}\n" for i in range(20_000)),
        "control-char": "uav: {energy_max: \x07}\n", "bool-number": "uav: {energy_max: yes}\n",
        "inf-value": "uav: {energy_max: .inf}\n", "nan-value": "field: {growth_mb: .nan}\n",
        "jammer-list-huge": "channel: {jammer_power_dbm_choices: [" + ", ".join(["10"] * 5000) + "]}\n",
        "jammer-list-nested": "channel: {jammer_power_dbm_choices: [[10]]}\n",
        "section-scalar": "uav: 5\n", "section-list": "uav: [1]\n",
    }
    for name, text in files.items():
        cfg_case(name, text)
        out.append(Case(f"episode-config:{name}", ["episode", "--policy", "hover", "--config", "{d}/c.yaml"],
                        {"c.yaml": text}))
    cfg_case("not-utf8-latin1", "uav: {energy_max: 80} # caf\xe9\n".encode("latin-1"))
    cfg_case("not-utf8-utf16", "uav: {energy_max: 80}\n".encode("utf-16"))
    cfg_case("binary-garbage", bytes(range(256)) * 8)
    cfg_case("two-MB", "# " + "x" * 2_000_000 + "\n")
    cfg_case("fifty-MB", "# " + "x" * 50_000_000 + "\n")
    out.append(Case("validate:directory", ["validate", "{d}"]))
    out.append(Case("validate:missing", ["validate", "{d}/nope.yaml"]))
    out.append(Case("validate:dev-zero", ["validate", "/dev/zero"]))
    out.append(Case("validate:fifo", ["validate", "{d}/fifo"], {"fifo": "FIFO"}))
    out.append(Case("episode:config-directory", ["episode", "--config", "{d}"]))
    out.append(Case("episode:config-dev-zero", ["episode", "--config", "/dev/zero"]))
    out.append(Case("episode:scenario-directory", ["episode", "--scenario", "{d}"]))

    # ---- configs that validated but crashed, hung or gave NaN/inf ---------------------------------------
    bad_values = {
        "uav.rotorcraft.rotor_tip_speed_mps": [0, -1, 1e-300], "uav.rotorcraft.mean_induced_speed_mps": [0, 1e-200],
        "uav.rotorcraft.blade_profile_power_w": [1e300], "uav.rotorcraft.induced_power_w": [1e300],
        "uav.altitude_m": [0, 1e200, 1e-300], "uav.speed_mps": [0, 1e300, 1e-300], "uav.energy_max": [1e12, 0, 1e6],
        "episode.slots_per_period": [1e9, 0, 100000], "episode.d_cell_m": [0, 1e-300, 1e300],
        "channel.jammer_power_dbm_choices": ["[1e6]", "[400]"], "channel.jammer_beamwidth_deg_choices": ["[0.0000001]", "[180]"],
        "channel.jammer_layer_inr_db_max": [0, 1e-300], "channel.noise_psd_w_per_hz": [0, 1e-320, 1e300],
        "channel.bandwidth_hz": [0, 1e300, 1e-300], "channel.node_tx_power_w": [1e300], "channel.alpha_los": [1e300],
        "channel.path_loss_factor": [1e300], "channel.shadowing_var_los_db2": [1e6, 1e300], "channel.isotropic_gain": [1e300],
        "channel.delta_csi_db": [1e300], "channel.delta_inf": [1e300], "field.growth_mb": [1e308, 1e200],
        "field.storage_mb": [0, 1e-320, 1e300], "field.threshold_mb": [1e300], "reward.collection_factor": [1e308],
        "reward.loss_penalty": [-1e308], "reward.crash_factor_constant": [-1e308], "reward.return_factor": [1e308],
        "agent.batch_size": [0, 10**12], "agent.upper.buffer_size": [10**12],
    }
    for key, values in bad_values.items():
        for v in values:
            section, _, leaf = key.rpartition(".")
            data: dict = {}
            node = data
            for part in section.split("."):
                node = node.setdefault(part, {})
            node[leaf] = yaml.safe_load(str(v)) if isinstance(v, str) else v
            cfg_case(f"{key}={v}", ydump(data))
            set_case(f"{key}={v}", f"{key}={v}")
    set_case("rotorcraft-zero-hover-power", "uav.rotorcraft={blade_profile_power_w: 0, induced_power_w: 0}")
    cfg_case("zero-hover-power", "uav: {rotorcraft: {blade_profile_power_w: 0, induced_power_w: 0}}\n")
    cfg_case("cheap-moves-long-episode", "uav: {energy_max: 1900, speed_mps: 10}\n")

    # ---- bad --set values -------------------------------------------------------------------------------
    for name, value in {
        "open-list": "channel.bandwidth_hz=[1", "open-map": "uav={energy_max: 3", "no-equals": "uav.energy_max",
        "empty-key": "=5", "empty-part": "uav..energy_max=5", "trailing-dot": "uav.=5", "unknown": "uav.bogus=1",
        "section-number": "uav=5", "alias": "uav.energy_max=*x", "anchor-bomb": "uav.energy_max=" + bomb.replace("\n", " "),
        "long-value": "uav.energy_max=" + "9" * 20_000, "mapping-value": "uav.energy_max={a: 1}",
        "tab": "uav.energy_max=\t", "control": "uav.energy_max=\x01", "two-docs": "uav.energy_max=1\n---\n2",
        "string": "uav.energy_max=ninety", "bool": "uav.energy_max=true", "null": "uav.energy_max=~",
        "list-for-number": "uav.energy_max=[1, 2]", "number-for-list": "channel.jammer_power_dbm_choices=5",
        "empty-list": "channel.jammer_power_dbm_choices=[]", "nan": "uav.energy_max=.nan",
        "nested-too-deep": "uav.energy_max.x.y=1", "tag": "uav.energy_max=!!python/name:os.system",
        "bad-inputs-name": "agent.upper_inputs=pixels", "long-key": "k" * 5000 + "=1",
        "node-counts-text": "agent.random_layout_nodes=many", "node-counts-fraction": "agent.random_layout_nodes=[2.5]",
        "node-counts-40": "agent.random_layout_nodes=[3, 40]", "node-counts-mlp-actors": "agent.random_layout_nodes=[3, 9]",
    }.items():
        set_case(name, value)
    # several node counts: only --scenario random, and only actors that pool the nodes (refused before training)
    pooled = ["--preset", "default", "--set", "agent.upper_actor=per_option_land_pooled",
              "--set", "agent.random_layout_nodes=[3, 9]", "--episodes", "1", "--no-tensorboard"]
    out.append(Case("train:node-counts-one-scenario", ["train", "--scenario", "1", *pooled, "--out", "{d}/run"]))
    out.append(Case("train:node-counts-sac", ["train", "--scenario", "random", "--backend", "direct", "--algo",
                                              "tbh-sac", *pooled, "--out", "{d}/run"]))
    out.append(Case("episode-set:non-utf8-bytes", ["episode", "--set", os.fsdecode(b"uav.energy_max=\xff\xfe")]))
    out.append(Case("episode:seed-negative", ["episode", "--seed", "-1"]))
    out.append(Case("episode:seed-text", ["episode", "--seed", "abc"]))
    out.append(Case("episode:unknown-policy", ["episode", "--policy", "nope"]))
    out.append(Case("episode:policy-bad-module", ["episode", "--policy", "no_such_mod:factory"]))
    out.append(Case("episode:reference-policy-with-model", ["episode", "--policy", "greedy", "--model", "x.pt"]))
    out.append(Case("episode:scenario-4", ["episode", "--scenario", "4"]))
    out.append(Case("plot:bad-config-writes-nothing", ["plot-episode", "--policy", "hover", "--set",
                                                        "uav.altitude_m=0", "--out", "{d}/out.png"]))

    # ---- scenarios --------------------------------------------------------------------------------------------
    def small(**kw):
        d = json.loads(json.dumps(SMALL))
        d.update(kw)
        return d

    sc_case("duplicate-map", "map: ['T.L', '...', '...']\n" + ydump(SMALL))
    sc_case("name-list", small(name=[1, 2, 3]))
    sc_case("name-long", small(name="n" * 10_000))
    sc_case("description-map", small(description={"a": 1}))
    sc_case("map-100", small(map=["T" + "." * 98 + "L"] + ["." * 100] * 99))
    sc_case("map-33", small(map=["T" + "." * 31 + "L"] + ["." * 33] * 32))
    sc_case("map-ragged", small(map=["T....", "..", ".....", ".....", "....L"]))
    sc_case("map-one-long-row", small(map=["T" * 500_000]))
    sc_case("map-unicode", small(map=["...L\u00e9", ".....", "..C..", ".F...", "T...."]))
    sc_case("map-not-list", small(map="T...L"))
    sc_case("map-ints", small(map=[1, 2, 3]))
    sc_case("map-empty", small(map=[]))
    sc_case("nodes-many", small(map=["." * 32] * 31 + ["T" + "." * 30 + "L"],
                                iot_nodes=[{"cell": [x, y], "data_mb": 1} for y in range(30) for x in range(32)][:40]))
    sc_case("nodes-empty", small(iot_nodes=[]))
    sc_case("nodes-none", small(iot_nodes=None))
    sc_case("node-huge-coord", small(iot_nodes=[{"cell": [10**100, 0], "data_mb": 1}]))
    sc_case("node-float-coord", small(iot_nodes=[{"cell": [1.5, 0], "data_mb": 1}]))
    sc_case("node-negative-coord", small(iot_nodes=[{"cell": [-1, 0], "data_mb": 1}]))
    sc_case("node-bool-coord", small(iot_nodes=[{"cell": [True, 0], "data_mb": 1}]))
    sc_case("node-three-coords", small(iot_nodes=[{"cell": [1, 0, 0], "data_mb": 1}]))
    sc_case("node-data-inf", "name: x\nmap: ['...L.', '.....', '..C..', '.F...', 'T....']\n"
                             "iot_nodes: [{cell: [2, 0], data_mb: .inf}]\n")
    sc_case("node-data-huge-int", "name: x\nmap: ['...L.', '.....', '..C..', '.F...', 'T....']\n"
                                  "iot_nodes: [{cell: [2, 0], data_mb: " + "9" * 400 + "}]\n")
    sc_case("node-data-string", small(iot_nodes=[{"cell": [2, 0], "data_mb": "lots"}]))
    sc_case("node-data-over-storage", small(iot_nodes=[{"cell": [2, 0], "data_mb": 66}]))
    sc_case("node-extra-key", small(iot_nodes=[{"cell": [2, 0], "data_mb": 1, "power": 3}]))
    sc_case("node-not-mapping", small(iot_nodes=[[2, 0]]))
    sc_case("jammers-many", small(jammers=[{"cell": [0, 4]}] * 40))
    sc_case("jammer-extra-key", small(jammers=[{"cell": [0, 4], "power": 1}]))
    sc_case("jammers-mapping", small(jammers={"cell": [0, 4]}))
    sc_case("start-huge", small(start=[10**50, 0]))
    sc_case("start-not-T", small(start=[1, 0]))
    sc_case("no-landing-reachable", small(map=["...LF", "...FF", "..C..", ".F...", "T...."]))
    sc_case("unknown-key", small(extra=1))
    sc_case("dup-node-key", "name: x\nmap: ['...L.', '.....', '..C..', '.F...', 'T....']\n"
                            "iot_nodes: [{cell: [2, 0], cell: [3, 0], data_mb: 1}]\n")
    sc_case("bomb-in-scenario", bomb + ydump(SMALL))
    sc_case("valid-small", SMALL, good=True)
    out.append(Case("validate-scenario:with-bad-config", ["validate", "{d}/s.yaml", "--config", "{d}/c.yaml"],
                    {"s.yaml": ydump(SMALL), "c.yaml": "uav: {altitude_m: 0}\n"}))

    # ---- valid controls ---------------------------------------------------------------------------------
    cfg_case("valid-default", (SHARED / "config" / "default.yaml").read_text(), good=True)
    cfg_case("valid-partial", "uav: {energy_max: 80}\n", good=True)
    cfg_case("valid-yaml12-exponent", "uav: {energy_max: 9e1}\nchannel: {noise_psd_w_per_hz: 1e-17}\n", good=True)
    cfg_case("valid-negative-jammer-dbm", "channel: {jammer_power_dbm_choices: [-10, 0, 10]}\n", good=True)
    cfg_case("valid-alias", "uav: &u {energy_max: 80}\n", good=True)
    set_case("valid-negative-jammer-dbm", "channel.jammer_power_dbm_choices=[-20, -10]", good=True)
    set_case("valid-bandwidth", "channel.bandwidth_hz=350000", good=True)
    set_case("valid-exponent", "channel.bandwidth_hz=3.5e5", good=True)
    set_case("valid-energy-1000", "uav.energy_max=1000", good=True)
    set_case("valid-slots-8", "episode.slots_per_period=8", good=True)
    out.append(Case("episode:valid-default-learned", ["episode", "--policy", "learned", "--json"], good=True,
                    timeout=20.0))

    # ---- model files -------------------------------------------------------------------------------------
    model_files = {"text.pt": "hello, I am not a model\n", "empty.pt": "", "yaml.pt": ydump(SMALL),
                   "binary.pt": bytes(range(256)) * 4, "truncated.pt": ("MODEL", 60_000),
                   "flipped.pt": ("FLIP", 0), "other-torch.pt": ("TORCH", {"weights": [1, 2]}),
                   "list.pt": ("TORCH", [1, 2, 3]), "wrong-algo.pt": ("ACTORS", {"algo": "tbh-sac"}),
                   "unknown-algo.pt": ("ACTORS", {"algo": "dqn"}), "wrong-obs.pt": ("ACTORS", {"dims": "obs"}),
                   "missing-key.pt": ("ACTORS", {"del": "upper_actor"}), "wrong-format.pt": ("ACTORS", {"format": "v9"}),
                   "bad-hidden.pt": ("ACTORS", {"hidden": "x"}),
                   "bad-node-counts.pt": ("ACTORS", {"random_layout_nodes": "many"}),
                   "huge-node-counts.pt": ("ACTORS", {"random_layout_nodes": [10**9]})}
    for fname, spec in model_files.items():
        files_ = {fname: spec if isinstance(spec, (str, bytes)) else spec}
        out.append(Case(f"episode-model:{fname}", ["episode", "--policy", "learned", "--model", "{d}/" + fname], files_))
        out.append(Case(f"eval-model:{fname}", ["eval", "{d}/" + fname, "--episodes", "1"], files_))
    for where in (["episode", "--policy", "learned", "--model", "{d}"], ["eval", "{d}", "--episodes", "1"]):
        out.append(Case(f"{where[0]}-model:folder", where))
    out.append(Case("episode-model:missing", ["episode", "--policy", "learned", "--model", "{d}/none.pt"]))
    out.append(Case("eval-model:missing", ["eval", "{d}/none.pt"]))
    out.append(Case("eval-model:unknown-shipped-name", ["eval", "many_node"]))
    out.append(Case("eval:unknown-reference", ["eval", "--references", "greedy,orcale"]))
    # a folder of layouts: one broken file stops it before anything flies; an empty folder; a good one
    small = ydump(SMALL)
    out.append(Case("eval-folder:one-broken-file", ["eval", "--scenario", "{d}/f", "--episodes", "1"],
                    {"f/a.yaml": small, "f/b.yaml": "name: b\nmap: [TT]\n"}))
    out.append(Case("eval-folder:empty", ["eval", "--scenario", "{d}/f"], {"f/readme.txt": "no layouts here"}))
    out.append(Case("eval-folder:good", ["eval", "--policy", "greedy", "--scenario", "{d}/f", "--episodes", "1",
                                         "--references", "none"], {"f/a.yaml": small}, good=True, timeout=30))
    # training on a folder of layouts: refused before a run directory exists (and one good control)
    one_node = ydump(dict(SMALL, name="one", iot_nodes=SMALL["iot_nodes"][:1]))
    big = ydump(dict(SMALL, name="big", map=[row + "." for row in SMALL["map"]] + ["......"]))
    train = ["train", "--scenario", "{d}/f", "--backend", "direct", "--episodes", "1", "--no-tensorboard",
             "--out", "{d}/run"]
    for name, files_, extra in (("one-broken-file", {"f/a.yaml": small, "f/b.yaml": "name: b\nmap: [TT]\n"}, []),
                                ("empty", {"f/readme.txt": "no layouts here"}, []),
                                ("node-counts-mlp-actors", {"f/a.yaml": small, "f/b.yaml": one_node}, []),
                                ("node-counts-key", {"f/a.yaml": small}, ["--set", "agent.upper_actor=per_option_land_pooled",
                                                                         "--set", "agent.random_layout_nodes=[3, 9]"]),
                                ("map-sizes-with-maps", {"f/a.yaml": small, "f/b.yaml": big}, ["--preset", "paper"]),
                                ("ros-backend", {"f/a.yaml": small}, ["--backend", "ros"])):
        out.append(Case(f"train-folder:{name}", train + extra, files_))
    # a 5 x 5 map: smaller than the CNN encoder takes; trains with the default preset's inputs (no maps)
    tiny = ["train", "--scenario", "{d}/s.yaml", "--backend", "direct", "--episodes", "1", "--no-tensorboard",
            "--out", "{d}/run"]
    out.append(Case("train-small-map:paper-preset-maps", tiny + ["--preset", "paper"], {"s.yaml": small}))
    out.append(Case("train-small-map:default-preset", tiny + ["--set", "agent.expert_episodes=1"], {"s.yaml": small},
                    good=True, timeout=60))
    for name, extra in (("without-eval-every", ["--eval-scenario", "{d}/g"]),
                        ("other-node-count", ["--eval-every", "1", "--eval-scenario", "{d}/g"])):
        out.append(Case(f"train-eval-scenario:{name}", train + extra, {"f/a.yaml": small, "g/b.yaml": one_node}))
    out.append(Case("train-folder:good", train + ["--set", "agent.expert_episodes=1"], {"f/a.yaml": small, "f/b.yaml": big},
                    good=True, timeout=60))
    small_text = ydump(SMALL)
    # the shipped model flies any node count (a control); the paper-preset scenario-1 model only 7 nodes
    out.append(Case("episode-model:shipped-any-node-count", ["episode", "--policy", "learned", "--scenario",
                                                             "{d}/s.yaml", "--json"], {"s.yaml": small_text},
                    good=True, timeout=30))
    out.append(Case("episode-model:other-node-count", ["episode", "--policy", "learned", "--model", str(MODEL_7_NODES),
                                                       "--scenario", "{d}/s.yaml"], {"s.yaml": small_text}))
    out.append(Case("eval-model:other-node-count", ["eval", str(MODEL_7_NODES), "--scenario", "{d}/s.yaml",
                                                    "--episodes", "1"], {"s.yaml": small_text}))
    out.append(Case("episode-model:other-slot-count", ["episode", "--policy", "learned", "--set",
                                                       "episode.slots_per_period=3"]))
    out.append(Case("eval-model:other-slot-count", ["eval", "--episodes", "1", "--set", "episode.slots_per_period=5"]))
    for name, extra in {"text": ["--model-path", "{d}/text.pt"], "folder": ["--model-path", "{d}"],
                        "other-node-count": ["--model-path", str(MODEL_7_NODES), "--scenario", "{d}/s.yaml"],
                        "bad-set": ["--set", "channel.bandwidth_hz=[1"], "bad-config": ["--config", "{d}/text.pt"]}.items():
        out.append(Case(f"bringup-model:{name}", ["bringup", "--policy", "learned", "--runs-root", "{d}/runs", *extra],
                        {"text.pt": "not a model\n", "s.yaml": small_text}))
    # --resume on a damaged run directory (its config.yaml, its checkpoint) and with a flag that would
    # change the run: refused, and the run left as it was
    run_config = ydump(run_config_yaml())
    resume = ["train", "--resume", "{d}/run", "--episodes", "2"]
    for name, files_, extra in (
            ("config-not-a-mapping", {"run/config.yaml": "hello\n"}, []),
            ("config-empty", {"run/config.yaml": ""}, []),
            ("config-bad-values", {"run/config.yaml": "train: {seed: -1, episodes: x}\nconfig: {}\n"}, []),
            ("config-unknown-algo", {"run/config.yaml": "train: {algo: dqn}\nconfig: {}\n"}, []),
            ("config-unknown-key", {"run/config.yaml": "train: {algo: tbh-ddpg, bogus: 1}\nconfig: {}\n"}, []),
            ("config-bad-config", {"run/config.yaml": "train: {}\nconfig: {uav: {energy_max: -3}}\n"}, []),
            ("checkpoint-text", {"run/config.yaml": run_config, "run/checkpoint.pt": "not a checkpoint\n"}, []),
            ("checkpoint-truncated", {"run/config.yaml": run_config, "run/checkpoint.pt": ("MODEL", 5000)}, []),
            ("checkpoint-other-torch", {"run/config.yaml": run_config, "run/checkpoint.pt": ("TORCH", {"a": 1})}, []),
            ("changing-flags", {"run/config.yaml": run_config}, ["--algo", "tbh-sac", "--set", "uav.energy_max=80"])):
        out.append(Case(f"train-resume:{name}", resume + extra, files_))
    # several models compared: one that is no model, or one that cannot fly the layout, stops it all
    out.append(Case("eval-compare:one-text-model", ["eval", "default", "{d}/text.pt", "--episodes", "1"],
                    {"text.pt": "not a model\n"}))
    out.append(Case("eval-compare:one-model-too-small", ["eval", "default", str(MODEL_7_NODES), "--scenario",
                                                         "{d}/s.yaml", "--episodes", "1"], {"s.yaml": small}))
    out.append(Case("eval-compare:with-policy", ["eval", "default", "many_nodes", "--policy", "greedy"]))
    # --init-from a file that is no model, or a model that cannot start the training
    init = ["train", "--backend", "direct", "--episodes", "1", "--no-tensorboard", "--out", "{d}/run", "--init-from"]
    for name, extra, files_ in (("text", ["{d}/text.pt"], {"text.pt": "not a model\n"}),
                                ("truncated", ["{d}/m.pt"], {"m.pt": ("MODEL", 60_000)}),
                                ("bad-node-counts", ["{d}/m.pt"], {"m.pt": ("ACTORS", {"random_layout_nodes": "many"})}),
                                ("bad-hidden", ["{d}/m.pt"], {"m.pt": ("ACTORS", {"hidden": "x"})}),
                                ("missing", ["{d}/none.pt"], {}),
                                ("folder", ["{d}"], {}),
                                ("other-algo", ["default", "--algo", "tbh-sac"], {}),
                                ("mask-on-7-nodes", ["many_nodes"], {}),
                                ("mask-missing", ["default", "--scenario", "{d}/f"],
                                 {"f/a.yaml": small, "f/b.yaml": one_node}),
                                ("model-too-small", [str(MODEL_7_NODES), "--scenario", "{d}/s.yaml"], {"s.yaml": small}),
                                ("set-clash", ["default", "--set", "agent.hidden_size=64"], {})):
        out.append(Case(f"train-init-from:{name}", init + extra, files_))
    return out


def run_config_yaml() -> dict:
    """A ``config.yaml`` as ``hdrl train --backend direct`` writes it (default preset)."""
    from dataclasses import asdict

    from hdrl_interfaces.config import config_to_dict, load_config
    from hdrl_planner.learning.presets import preset_overrides
    from hdrl_planner.learning.train import TrainArgs

    return {"train": asdict(TrainArgs(backend="direct", preset="default", tensorboard=False)),
            "config": config_to_dict(load_config(None, preset_overrides("default")))}


def materialise(case: Case, d: Path) -> None:
    import torch

    for name, spec in case.files.items():
        p = d / name
        p.parent.mkdir(parents=True, exist_ok=True)  # "f/a.yaml": a file in a folder of the case
        if spec == "FIFO":
            os.mkfifo(p)
        elif isinstance(spec, str):
            p.write_text(spec)
        elif isinstance(spec, bytes):
            p.write_bytes(spec)
        elif spec[0] == "MODEL":
            p.write_bytes(MODEL.read_bytes()[: spec[1]])
        elif spec[0] == "FLIP":
            data = bytearray(MODEL.read_bytes())
            data[len(data) // 2: len(data) // 2 + 100] = b"\0" * 100
            p.write_bytes(bytes(data))
        elif spec[0] == "TORCH":
            torch.save(spec[1], p)
        elif spec[0] == "ACTORS":
            actors = torch.load(MODEL, weights_only=True)
            change = dict(spec[1])
            if "del" in change:
                del actors[change.pop("del")]
            if change.get("dims") == "obs":
                actors["dims"] = dict(actors["dims"], upper_in=actors["dims"]["upper_in"] + 5)
                change.pop("dims")
            actors.update(change)
            torch.save(actors, p)


def classify(case: Case, timeout: float, root: Path) -> dict:
    d = Path(tempfile.mkdtemp(dir=root))
    materialise(case, d)
    before = {p.relative_to(d) for p in d.rglob("*")}
    args = [a.replace("{d}", str(d)) for a in case.args]
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", MPLBACKEND="Agg")
    t0 = time.monotonic()
    try:
        r = subprocess.run(HDRL + args, capture_output=True, timeout=timeout, cwd=d, env=env)
        wall = time.monotonic() - t0
    except subprocess.TimeoutExpired:
        shutil.rmtree(d, ignore_errors=True)
        return {"case": case.name, "outcome": "hang", "wall_s": timeout, "message": ""}
    err = r.stderr.decode("utf-8", "replace")
    out = r.stdout.decode("utf-8", "replace")
    after = {p.relative_to(d) for p in d.rglob("*")}
    shutil.rmtree(d, ignore_errors=True)
    message = (err.strip() or out.strip()).splitlines()[-1][:300] if (err.strip() or out.strip()) else ""
    if "Traceback" in err or r.returncode not in (0, 1, 2):
        outcome = "traceback"
        message = err.strip().splitlines()[-1][:300] if err.strip() else f"exit {r.returncode}"
    elif r.returncode == 0:
        nan = '"reward": null' in out or "NaN" in out or "Infinity" in out or ": null" in out
        outcome = ("ok" if not nan else "nan") if case.good else "accepted"
    elif after - before:
        outcome = "written"
        message = f"left {sorted(map(str, after - before))[:3]}"
    else:
        outcome = "clear" if message and len(err) + len(out) < 20_000 else "unclear"
    return {"case": case.name, "outcome": outcome, "wall_s": round(wall, 2), "message": message}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-k", default="", help="only cases whose name contains this")
    ap.add_argument("--timeout", type=float, default=4.0)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("-v", action="store_true", help="print every case, not only the unexpected ones")
    a = ap.parse_args()
    todo = [c for c in cases() if a.k in c.name]
    results = []
    with tempfile.TemporaryDirectory() as root:
        for c in todo:
            res = classify(c, c.timeout or a.timeout, Path(root))
            res["expected"] = "ok" if c.good else "clear"
            results.append(res)
            if a.v or res["outcome"] != res["expected"]:
                print(f"{res['outcome']:9s} {res['wall_s']:5.2f}s  {c.name}: {res['message']}", flush=True)
    counts: dict[str, int] = {}
    for r in results:
        counts[r["outcome"]] = counts.get(r["outcome"], 0) + 1
    bad = [r for r in results if r["outcome"] != r["expected"]]
    slowest = max((r["wall_s"] for r in results), default=0.0)
    print(f"{len(results)} cases: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
          + f"; unexpected {len(bad)}; slowest {slowest:.2f} s")
    if a.json:
        print(json.dumps({"counts": counts, "unexpected": bad, "results": results}))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
