"""``hdrl train``, ``hdrl eval`` and ``hdrl cost-table``."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from ..cli import UsageError, add_common, config_from_args, count, json_text


def cmd_train(args) -> int:
    from .stopping import EXIT_SIGTERM, StopRequested
    from .train import TrainArgs, Trainer

    if args.resume:
        run_dir = Path(args.resume)
        targs, cfg = Trainer.read_run_config(run_dir)
        refuse_resume_changes(args, targs, cfg, run_dir)
        if args.episodes is not None:
            targs.episodes = args.episodes
    else:
        from hdrl_interfaces.config import load_config
        from .presets import preset_overrides

        model = model_settings_given(args) if args.init_from else None
        for dest, value in TRAIN_DEFAULTS.items():
            if getattr(args, dest) is None:
                setattr(args, dest, value)
        # --init-from: the model's settings come before the user's --set, so that the config's checks
        # see the actors it will train (the Trainer adopts them too; here a --set of one is refused)
        cfg = load_config(args.config, preset_overrides(args.preset) + model_overrides(model) + list(args.overrides))
        if model is not None:
            refuse_model_setting_changes(args, cfg, model)
        targs = TrainArgs(algo=args.algo, scenario=str(args.scenario), episodes=args.episodes, init_from=args.init_from,
                          seed=args.seed, backend=args.backend, checkpoint_every=args.checkpoint_every,
                          tensorboard=not args.no_tensorboard, preset=args.preset,
                          eval_every=args.eval_every, eval_episodes=args.eval_episodes,
                          eval_scenario=args.eval_scenario or "")
        if targs.eval_scenario and targs.eval_every == 0:
            raise UsageError("--eval-scenario picks the layouts of the evaluations of --eval-every N; give N")
        stamp = time.strftime("%Y%m%d-%H%M%S")
        run_dir = Path(args.out) if args.out else Path("runs") / "train" / f"{targs.algo}-s{Path(targs.scenario).stem}-seed{targs.seed}-{stamp}"
        if (run_dir / "config.yaml").exists():
            raise UsageError(f"{run_dir} already holds a run: use --resume {run_dir}")
    trainer = Trainer(targs, cfg, run_dir)
    if args.export_latest:
        if not args.resume:
            raise UsageError("--export-latest needs --resume RUN")
        trainer.load_checkpoint()
        path = trainer.export(run_dir / "actors_latest.pt")
        print(f"wrote {path} (actors after {trainer.episode} of {targs.episodes} episodes)")
        trainer.close()
        return 0
    try:
        start = f" from {trainer.init_path}" if trainer.init_path is not None else ""
        print(f"training {targs.algo}{start} on {trainer.layouts_text} ({targs.backend} backend), "
              f"{targs.episodes} episodes, seed {targs.seed} -> {run_dir}", flush=True)
        trainer.train(resume=bool(args.resume), stop_after=args.stop_after)
    except StopRequested as exc:  # SIGTERM (a scheduler, docker stop): stopped at an episode's end
        print(f"{exc}; continue with: hdrl train --resume {run_dir}", file=sys.stderr)
        return EXIT_SIGTERM
    except OSError as exc:  # disk full, quota, I/O error: one line, exit 1 (no traceback)
        if isinstance(exc, FileNotFoundError):
            raise
        from .train import DiskWriteError

        what = exc.strerror if isinstance(exc, DiskWriteError) else f"cannot write to {run_dir}: {exc.strerror or exc}"
        kept = f"; the previous {run_dir / 'checkpoint.pt'} is intact (--resume {run_dir} continues from it)" \
            if (run_dir / "checkpoint.pt").exists() else ""
        print(f"error: training stopped in episode {trainer.episode}: {what}{kept}", file=sys.stderr)
        return 1
    finally:
        trainer.close()
    print(f"run directory: {run_dir}")
    return 0


# ``hdrl train``'s flags that define a run, and their defaults for a new run.  The parser leaves
# them None, so that ``--resume`` can tell a flag that was given from one that was not.
TRAIN_DEFAULTS = {"algo": "tbh-ddpg", "scenario": "1", "episodes": 1500, "seed": 0, "backend": "ros",
                  "checkpoint_every": 50, "preset": "default", "eval_every": 0, "eval_episodes": 3, "init_from": ""}


def model_settings_given(args) -> dict:
    """``--init-from MODEL``: the settings the model was trained with (:func:`.learned.read_model_settings`,
    no torch); without ``--algo`` the training takes the model's algorithm."""
    from .learned import read_model_settings

    _, meta, settings = read_model_settings(args.init_from)
    if args.algo is None:
        args.algo = str(meta.get("algo"))
    return settings


def model_overrides(model: dict | None) -> list[str]:
    """The settings a model was trained with (:func:`.learned.trained_agent_settings`) as ``--set``
    overrides; none without a model."""
    from .presets import as_overrides

    return as_overrides({"agent": model}) if model is not None else []


def refuse_model_setting_changes(args, cfg, model: dict) -> None:
    """``--init-from MODEL`` trains with the model's network and input settings
    (:func:`.learned.trained_agent_settings`); a ``--set``, or a ``--config`` file's ``agent:`` entry,
    setting one to another value is refused, naming the model's value (the preset's own values
    simply give way to the model's)."""
    from hdrl_interfaces.config import config_from_dict, load_config, read_yaml

    clashes = []
    set_keys = {o.split("=", 1)[0].strip() for o in args.overrides}
    file_data = read_yaml(args.config) if args.config else {}
    file_agent = file_data.get("agent") if isinstance(file_data, dict) else None
    file_cfg = config_from_dict(file_data, str(args.config)) if isinstance(file_agent, dict) else None
    packaged = load_config().agent  # a file's entry equal to the packaged default is no choice (a copy of default.yaml)
    for k in model:
        if f"agent.{k}" in set_keys and getattr(cfg.agent, k) != model[k]:
            clashes.append(f"--set agent.{k} (the model has {model[k]}, this training {getattr(cfg.agent, k)})")
        elif (file_cfg is not None and k in file_agent and getattr(file_cfg.agent, k) != model[k]
              and getattr(file_cfg.agent, k) != getattr(packaged, k)):
            clashes.append(f"{args.config}: agent.{k} (the model has {model[k]}, the file {getattr(file_cfg.agent, k)})")
    if clashes:
        raise UsageError(f"--init-from {args.init_from} trains with the model's network and input settings, but "
                         f"{', '.join(clashes)} would change them: drop those settings, or train from scratch")


def refuse_resume_changes(args, targs, cfg, run_dir: Path) -> None:
    """``--resume RUN`` continues RUN with its own settings (RUN/config.yaml).  A flag given beside
    it that would change them is refused, naming each (the same value as the run's is fine, so the
    original command line with ``--resume RUN`` added works); ``--episodes`` extends the run."""
    from hdrl_interfaces.config import apply_overrides, config_from_dict, config_to_dict, load_config

    from .presets import as_overrides, preset_overrides

    changed: list[str] = []
    for dest in TRAIN_DEFAULTS:
        value = getattr(args, dest)
        if dest == "episodes" or value is None:
            continue
        run_value = getattr(targs, dest)
        if str(value) != str(run_value):
            changed.append(f"--{dest.replace('_', '-')} {value} (the run has {run_value})")
    if args.eval_scenario is not None and args.eval_scenario != targs.eval_scenario:
        changed.append(f"--eval-scenario {args.eval_scenario} (the run has {targs.eval_scenario or 'the training layouts'})")
    if args.out is not None and Path(args.out).resolve() != Path(run_dir).resolve():
        changed.append(f"--out {args.out} (the run is {run_dir})")
    if args.no_tensorboard and targs.tensorboard:
        changed.append("--no-tensorboard (the run writes TensorBoard logs)")
    if args.config is not None or args.overrides:
        # a --config file defines the whole config (as it did for the run); --set alone changes the run's
        given_cfg = load_config(args.config, preset_overrides(targs.preset) + list(args.overrides)) if args.config \
            else config_from_dict(apply_overrides(config_to_dict(cfg), list(args.overrides)), "--set")
        given = dict(o.split("=", 1) for o in as_overrides(config_to_dict(given_cfg)))
        run = dict(o.split("=", 1) for o in as_overrides(config_to_dict(cfg)))
        keys = sorted(k for k, v in given.items() if run.get(k) != v)
        if keys:
            shown = ", ".join(f"{k}={given[k]} (the run has {run.get(k)})" for k in keys[:4])
            more = f" and {len(keys) - 4} more" if len(keys) > 4 else ""
            changed.append(f"{'--config/--set' if args.config else '--set'} {shown}{more}")
    if changed:
        raise UsageError(f"--resume {run_dir} continues the run with its own settings ({run_dir / 'config.yaml'}), "
                         f"but these flags would change them: {'; '.join(changed)}. Drop them, or start a new run "
                         f"(--out NEW_DIR) with them; only --episodes N changes a resumed run (its total episodes)")


def trained_scenario(model: str | None) -> str | None:
    """What the training of a run directory ``model`` (or of an actors file in one) flew, as an
    ``hdrl eval --scenario``: the run's copy of its layout folder (``RUN/layouts``), else its
    scenario where that still names one from here; None for ``--scenario random``, for a model
    outside a run directory, and for a scenario file no longer there."""
    import yaml

    from hdrl_interfaces.scenario import BUILTIN

    from ..layouts import RANDOM_LAYOUTS
    from .train import LAYOUTS_DIR

    if not model or not Path(model).exists():  # None, or a shipped model's name
        return None
    run = Path(model) if Path(model).is_dir() else Path(model).parent
    if (run / LAYOUTS_DIR).is_dir():
        return str(run / LAYOUTS_DIR)
    try:  # the train section alone (Trainer.read_run_config would also need today's config keys)
        scenario = str(yaml.safe_load((run / "config.yaml").read_text())["train"]["scenario"])
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return None
    if scenario == RANDOM_LAYOUTS:
        return None
    if not (scenario in BUILTIN or Path(scenario).is_file()):
        print(f"note: {run} trained on {scenario}, which is not there from here; flying scenario 1 "
              "(--scenario picks another)", file=sys.stderr)
        return None
    return scenario


def resolve_model(ref: str | None, num_nodes: int | None = None) -> Path:
    """A model path: an actors file, a run directory (its actors.pt), a shipped model's name
    (``many_nodes``), or None for the shipped planner of ``num_nodes`` nodes (:func:`default_model_path`)."""
    from .actors_file import resolve_actors_path
    from .learned import default_model_path

    return default_model_path(num_nodes) if ref is None else resolve_actors_path(ref)


def check_models_fit(models: list[Path], scenarios: list[tuple[str, object]], cfg, where: str) -> None:
    """ConfigError unless each model can fly its scenario (a file that is not a model, or a model
    for another node count: refused before torch loads); of a folder's layouts, the first two
    problems in full, then the other layouts by name."""
    from hdrl_interfaces.config import ConfigError
    from .actors_file import check_actors_fit

    problems, unfit = [], []
    for model, (label, sc) in zip(models, scenarios):
        try:
            check_actors_fit(model, sc, cfg)
        except ConfigError as exc:
            problems += [p for p in exc.problems if p not in problems]
            unfit.append(label)
    if len(unfit) > 2:
        problems = problems[:2] + [f"and {len(unfit) - 2} more layouts of {where} the model does not "
                                   f"fit: {', '.join(unfit[2:])}"]
    if problems:
        raise ConfigError(problems)


def cmd_eval(args) -> int:
    from hdrl_interfaces.scenario import load_scenario, load_scenario_folder, resolve_scenario_path

    cfg = config_from_args(args)
    if args.policy and args.model:
        raise UsageError("eval: give a MODEL or --policy, not both")
    if len(args.model) > 1:
        return compare_models(args, cfg)
    args.model = args.model[0] if args.model else None
    if args.scenario is None:
        trained = None if args.policy else trained_scenario(args.model)
        args.scenario = trained or "1"
        if trained:
            print(f"scenario: {trained} (what the run trained on; --scenario picks another)", file=sys.stderr)
    folder = resolve_scenario_path(args.scenario).is_dir()  # a built-in name wins over a folder "1"
    scenarios = ([(p.name, sc) for p, sc in load_scenario_folder(args.scenario, cfg)] if folder
                 else [("", load_scenario(args.scenario, cfg))])
    models = [None if args.policy else resolve_model(args.model, sc.num_nodes) for _, sc in scenarios]
    if not args.policy:
        check_models_fit(models, scenarios, cfg, args.scenario)
    from .evaluate import (DEFAULT_REFERENCES, evaluate, evaluate_policy, format_eval, format_eval_layouts,
                           over_layouts, with_references)

    from ..policies import load_policy  # the one policy registry

    names = [n for n in (DEFAULT_REFERENCES if args.references is None else args.references) if n != args.policy]
    results, t0 = [], time.monotonic()
    for k, (model, (label, sc)) in enumerate(zip(models, scenarios)):
        if args.policy:  # per layout: "learned" is the shipped planner for the layout's node count
            policy = load_policy(args.policy, "", cfg, sc)
            result = {**evaluate_policy(policy, sc, cfg, args.episodes, args.seed, args.backend),
                      "algo": args.policy, "num_nodes": sc.num_nodes}
        else:
            result = evaluate(model, sc, cfg, args.episodes, args.seed, args.backend)
        if names:
            result = with_references(result, sc, cfg, names, args.episodes, args.seed)
        if folder:
            result = {"file": label, **result}
            took = time.monotonic() - t0
            print(f"layout {k + 1}/{len(scenarios)} {label}: reward {result['reward']['mean']:.2f} "
                  f"({took:.0f} s, ETA {took / (k + 1) * (len(scenarios) - k - 1):.0f} s)", file=sys.stderr, flush=True)
        results.append(result)
    if args.plot:
        from ..plotting import plot_eval

        where = f"{len(results)} layouts in {args.scenario}" if folder else results[0]["scenario"]
        plot_eval(results, args.plot, f"{results[0].get('algo', 'planner')} on {where}, "
                                      f"{args.episodes} noise-free episodes each")
        print(f"wrote {args.plot}", file=sys.stderr)
    if not folder:
        print(json_text(results[0]) if args.json else format_eval(results[0]))
        return 0
    summary = over_layouts(results)
    if args.json:
        print(json_text({"folder": args.scenario, "summary": summary, "layouts": results}))
    else:
        print(format_eval_layouts(args.scenario, results, summary))
    return 0


def compare_models(args, cfg) -> int:
    """``hdrl eval MODEL MODEL ...``: every model on the same episodes of each layout, the references
    flown once per layout; one table (or JSON) and, with ``--plot``, one chart."""
    from hdrl_interfaces.scenario import load_scenario, load_scenario_folder, resolve_scenario_path

    from .evaluate import (DEFAULT_REFERENCES, compared, evaluate, format_comparison, over_layouts,
                           reference_results)

    labels = [ref if args.model.index(ref) == k else f"{ref} ({k + 1})" for k, ref in enumerate(args.model)]
    if args.scenario is None:  # what the run directories trained on, where they all trained on the same
        trained = {t for t in map(trained_scenario, args.model) if t is not None}  # shipped models: no say
        args.scenario = next(iter(trained)) if len(trained) == 1 else "1"
        if trained:
            print(f"scenario: {args.scenario} ({'what the runs trained on' if len(trained) == 1 else 'the runs did not all train on the same layouts'}"
                  "; --scenario picks another)", file=sys.stderr)
    folder = resolve_scenario_path(args.scenario).is_dir()
    scenarios = ([(p.name, sc) for p, sc in load_scenario_folder(args.scenario, cfg)] if folder
                 else [("", load_scenario(args.scenario, cfg))])
    paths = {label: [resolve_model(ref, sc.num_nodes) for _, sc in scenarios] for label, ref in zip(labels, args.model)}
    for label in labels:  # every model checked before anything flies
        check_models_fit(paths[label], scenarios, cfg, args.scenario)
    names = list(DEFAULT_REFERENCES if args.references is None else args.references)
    rows, t0 = [], time.monotonic()
    for k, (file, sc) in enumerate(scenarios):
        refs = reference_results(sc, cfg, names, args.episodes, args.seed) if names else {}
        results = {label: compared(evaluate(paths[label][k], sc, cfg, args.episodes, args.seed, args.backend), refs)
                   for label in labels}
        rows.append({**({"file": file} if folder else {}), "scenario": sc.name, "num_nodes": sc.num_nodes,
                     "results": results})
        took = time.monotonic() - t0
        print(f"layout {k + 1}/{len(scenarios)} {file or sc.name}: "
              + ", ".join(f"{label} {results[label]['reward']['mean']:.2f}" for label in labels)
              + f" ({took:.0f} s, ETA {took / (k + 1) * (len(scenarios) - k - 1):.0f} s)", file=sys.stderr, flush=True)
    summary = {label: over_layouts([r["results"][label] for r in rows]) for label in labels}
    where = f"over {len(rows)} layouts in {args.scenario}" if folder else f"on {rows[0]['scenario']}"
    if args.plot:
        from ..plotting import plot_rewards

        first = [r["results"][labels[0]] for r in rows]
        series = {label: [r["results"][label]["reward"] for r in rows] for label in labels}
        series.update({n: [res["references"][n]["reward"] for res in first] for n in names})
        plot_rewards([r.get("file") or r["scenario"] for r in rows], series, [res.get("ceiling") for res in first],
                     args.plot, f"{len(labels)} models {where.replace(args.scenario, Path(args.scenario).name)}, "
                                f"{args.episodes} noise-free episodes each")
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.json:
        print(json_text({"models": labels, ("folder" if folder else "scenario"): args.scenario,
                         "summary": summary, "layouts": rows}))
    else:
        shown = {label: ", ".join(dict.fromkeys(str(p) for p in paths[label])) for label in labels}
        print(format_comparison(where, labels, shown, rows, summary))
    return 0


def cmd_cost_table(args) -> int:
    from .cost import cost_table

    rows = cost_table(paper_dims=args.paper_dims)
    if args.json:
        print(json.dumps(rows))
        return 0
    head = f"{'algo':<10} {'hidden':>6} {'params':>10} {'saved bytes':>12} {'actor FLOPs':>12} {'paper FLOPs':>12}"
    print(("paper dims (upper in 1740, lower in 1744)" if args.paper_dims else "our feature sizes"))
    print(head)
    for r in rows:
        paper = r.get("paper_actor_flops")
        print(f"{r['algo']:<10} {r['hidden']:>6} {r['params']:>10} {r['saved_bytes'] or 0:>12} "
              f"{r['actor_flops']:>12} {paper if paper is not None else '-':>12}")
    return 0


def register(sub) -> None:
    from .algorithms import ALGOS

    p = sub.add_parser("train", help="train an algorithm (Algorithm 1), resumable")
    # the flags of TRAIN_DEFAULTS default to None here (see refuse_resume_changes)
    add_common(p, policy=False, seed=False, scenario_default=None,
               scenario_help="1, 2, 3 (built-in), a scenario YAML path, or a layout per episode "
               "(--backend direct): a folder of scenario files (one of them under one of the 8 symmetries) or "
               "random (the built-in images and generator layouts); default 1")
    p.add_argument("--seed", type=count(0), default=None, help="training seed, not negative (default 0)")
    p.add_argument("--algo", default=None, choices=ALGOS, help="default tbh-ddpg")
    p.add_argument("--episodes", type=count(1), default=None, help="total episodes (default 1500)")
    p.add_argument("--backend", default=None, choices=("ros", "direct"),
                   help="ros: drive the uav_sim and iot_field nodes in lockstep (default); direct: in-process")
    p.add_argument("--checkpoint-every", type=count(1), default=None, help="episodes between checkpoints (default 50)")
    p.add_argument("--preset", default=None, choices=("default", "paper"),
                   help="default (the default): our best measured settings; paper: Table 4 and Algorithm 1 exactly")
    p.add_argument("--eval-every", type=count(0), default=None,
                   help="noise-free evaluation every N episodes; the best actors go to RUN/actors_best.pt (default 0: none)")
    p.add_argument("--eval-episodes", type=count(1), default=None, help="episodes per evaluation layout (default 3)")
    p.add_argument("--eval-scenario", default=None, metavar="SCENARIO",
                   help="the layouts of those evaluations: 1, 2, 3, a scenario YAML path or a folder of them, e.g. "
                        "layouts the training never flies (default: the training layouts; for random, scenarios "
                        "1-3 and three validation layouts)")
    p.add_argument("--init-from", default=None, metavar="MODEL",
                   help="fine-tune: the actors start from MODEL (an actors file, a run directory or a shipped "
                        "model's name: default, many_nodes), trained with its network and input settings; the "
                        "critics start afresh (default: from scratch)")
    p.add_argument("--out", default=None, help="run directory (default runs/train/<algo>-s<scenario>-seed<k>-<time>)")
    p.add_argument("--resume", default=None, metavar="RUN",
                   help="continue RUN exactly from its last checkpoint, with its own settings (a flag that would "
                        "change them is refused; --episodes N sets its total)")
    p.add_argument("--stop-after", type=int, default=None, help=argparse_suppress())
    p.add_argument("--no-tensorboard", action="store_true")
    p.add_argument("--export-latest", action="store_true",
                   help="with --resume RUN: write RUN/actors_latest.pt from its last checkpoint and stop")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("eval", help="evaluate a trained model (default: the shipped TBH-DDPG planner) on a scenario "
                       "or a folder of them, beside greedy and the oracle")
    p.add_argument("model", nargs="*", default=[],
                   help="actors file, run directory or a shipped model's name (default, many_nodes, scenario1); "
                        "several: compared on the same episodes, in one table")
    add_common(p, policy=False, scenario_help="1, 2, 3 (built-in), a scenario YAML path or a folder of them (each "
               "evaluated in turn); default: what a run directory MODEL (or its actors file) trained on, else 1",
               scenario_default=None)
    p.add_argument("--episodes", type=count(1), default=20)
    p.add_argument("--policy", default="", help="evaluate a reference policy instead (greedy, climb, reach, oracle, hover, random)")
    p.add_argument("--backend", default="direct", choices=("direct", "ros"))
    p.add_argument("--references", type=reference_list, default=None, metavar="NAMES",
                   help="reference policies flown on the same episodes, comma-separated (default greedy,oracle; "
                        "'none' for none)")
    p.add_argument("--plot", default="", metavar="PNG",
                   help="also draw the mean rewards (per layout of a folder) beside the references and the ceiling")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_eval)

    p = sub.add_parser("cost-table", help="parameters, saved size and actor FLOPs per algorithm (Table 5)")
    p.add_argument("--paper-dims", action="store_true", help="use the paper's input sizes (1740/1744)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_cost_table)


def reference_list(text: str) -> list[str]:
    """``--references``: comma-separated reference policy names ('none' or '' for none)."""
    import argparse

    from ..policies import REFERENCE_POLICIES

    names = [n.strip() for n in text.split(",") if n.strip() and n.strip() != "none"]
    unknown = [n for n in names if n not in REFERENCE_POLICIES]
    if unknown:
        raise argparse.ArgumentTypeError(f"unknown reference policy {', '.join(unknown)} "
                                         f"(known: {', '.join(REFERENCE_POLICIES)})")
    return names


def argparse_suppress():
    import argparse

    return argparse.SUPPRESS
