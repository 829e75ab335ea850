"""``hdrl reproduce``: section 4 of the paper from the experiment files (issue 10).

    hdrl reproduce [--preset auto|quick|full] [--only fig6,table5]      # REPRODUCTION.md + figures, no training
    hdrl reproduce --status [--json] [--preset full|quick]               # trials planned and done per experiment
    hdrl reproduce --run [--preset full|quick] [--only ...] [--address HOST:6379] [--max-concurrent N]
    hdrl reproduce --estimate [--preset ...]                             # compute per experiment (rates.yaml)
    hdrl reproduce --run --training-presets default --algorithms tbh-sac --seeds 1,2   # part of the plan
    hdrl reproduce --calibrate                                           # measure the training rates here

Paths are relative to ``--root`` (default: the current directory, the repository root):
``docs/results/reproduce/`` (committed results), ``docs/REPRODUCTION.md``, ``runs/reproduce/``
(training runs and checkpoints, not committed; ``--runs-dir`` moves them, e.g. to storage shared
by the machines of a Ray cluster).
"""

from __future__ import annotations

import json
import socket
import sys
import time
from pathlib import Path

from ..cli import UsageError, count


def _only(text: str | None) -> list[str] | None:
    if not text:
        return None
    return [t.strip() for t in text.split(",") if t.strip()]


def _items(text: str | None, flag: str, allowed: tuple[str, ...]) -> tuple[str, ...]:
    if text is None:
        return ()
    items = tuple(_only(text) or ())
    bad = [x for x in items if x not in allowed]
    if bad or not items:
        raise UsageError(f"reproduce: {flag}: {', '.join(bad) if bad else 'nothing given'} "
                         f"(choose from {', '.join(allowed)})")
    return items


def _trial_filter(args):
    """The --training-presets / --algorithms / --seeds subset (:class:`.plan.TrialFilter`)."""
    from ..learning.algos import ALGOS
    from .plan import TrialFilter
    from .spec import TRAINING_PRESETS

    seeds = ()
    if args.seeds is not None:
        try:
            seeds = tuple(int(x) for x in _only(args.seeds) or ())
        except ValueError:
            seeds = ()
        if not seeds or any(x < 0 for x in seeds):
            raise UsageError(f"reproduce: --seeds: expected seeds like 0 or 1,2 (integers >= 0), got {args.seeds!r}")
    keep = TrialFilter(_items(args.training_presets, "--training-presets", TRAINING_PRESETS),
                       _items(args.algorithms, "--algorithms", tuple(ALGOS)), seeds)
    if keep and not (args.run or args.estimate):
        raise UsageError("reproduce: --training-presets, --algorithms and --seeds go with --run or --estimate")
    return keep


def _experiments(args):
    from .spec import load_experiments

    return load_experiments(args.experiments_dir, _only(args.only))


def cmd_reproduce(args) -> int:
    root = Path(args.root).resolve()
    modes = [m for m in ("run", "status", "estimate", "calibrate") if getattr(args, m)]
    if len(modes) > 1:
        raise UsageError(f"reproduce: give at most one of --run, --status, --estimate, --calibrate (got {', '.join(modes)})")
    if args.json and not args.status and not args.estimate:
        raise UsageError("reproduce: --json goes with --status or --estimate")
    if args.commit and not args.run:
        raise UsageError("reproduce: --commit goes with --run")
    if not args.run and not root.is_dir():  # --run starts a new study folder; the rest read one
        raise UsageError(f"reproduce --root {args.root}: no such directory (the repository or study folder "
                         "whose docs/results/reproduce/ holds the results; --run creates it)")
    keep = _trial_filter(args)
    exps = _experiments(args)
    from .plan import PaceProfiles, make_plan, missing_work, restrict, shared_trials, status
    from .spec import load_experiments

    if args.status or args.estimate:
        preset = "full" if args.preset == "auto" else args.preset
        plan = make_plan(exps, preset)
        if args.status:
            # the ETAs learn from every experiment's done trainings, not only those of --only
            st = status(plan, root, _runs_root(root, args), PaceProfiles(make_plan(_experiments_all(args), preset), root))
            if args.json:
                print(json.dumps(st))
            else:
                for name, c in st["experiments"].items():
                    stale = f", {c['stale']} stale (an earlier preset version: --run retrains them)" if c["stale"] else ""
                    running = f", {c['running']} running now" if c["running"] else ""
                    parts = ", ".join(f"{p} {b['done']} of {b['planned']}" for p, b in c["by_training_preset"].items())
                    print(f"{name:<8} {c['done']:>4} of {c['planned']:>4} trials done ({preset}: {parts}){running}{stale}")
                for r in st["running"]:
                    where = ("evaluating" if r["episode"] >= r["episodes"] else
                             f"training episode {r['episode']} of {r['episodes']}"
                             + (f", about {r['eta_min']:.0f} min left" if r["eta_min"] is not None else ""))
                    if r["pid"] is not None:
                        where += f" ({_process(r['pid'], r['host'])}"
                        if (r["sweep_pid"], r["sweep_host"]) != (r["pid"], r["host"]):  # a Ray trial
                            where += f"; its sweep: {_process(r['sweep_pid'], r['sweep_host'])}"
                        where += ")"
                    print(f"running: {r['trial_id']} ({', '.join(r['experiments'])}): {where}")
            return 0
        from .compute import estimate, load_rates

        runs = _runs_root(root, args)
        est = estimate(restrict(plan, keep), load_rates(), root, runs_root=runs)
        if args.json:
            print(json.dumps(est))
        else:
            def hours(h):
                return "?" if h is None else f"{h:.1f}"

            for name, e in est["experiments"].items():
                print(f"{name:<8} {e['planned']:>4} trials ({e['new']:>3} new, {e['shared']:>3} shared), "
                      f"{e['episodes']:>8,} training episodes, {hours(e['cpu_hours']):>7} CPU h; "
                      f"left: {e['left']:>3} trials, {hours(e['left_cpu_hours']):>6} CPU h")
            tot = est["total"]
            print(f"{'all':<8} {tot['trials']:>4} trials, {tot['episodes']:>8,} training episodes, "
                  f"{hours(tot['cpu_hours']):>7} CPU h; left: {tot['left']:>3} trials, "
                  f"{hours(tot['left_cpu_hours']):>6} CPU h")
            print(f"(left: less the episodes the interrupted trainings in {runs} have already)")
        return 0
    if args.calibrate:
        from .compute import calibrate

        path = calibrate([make_plan(exps, p) for p in ("quick", "full")], episodes=args.calibrate_episodes)
        print(f"wrote {path}")
        return 0
    if args.run:
        if args.commit:
            from .commit import repository_problem

            if (problem := repository_problem(root)) is not None:
                raise UsageError(f"reproduce {problem}")
        preset = "full" if args.preset == "auto" else args.preset
        plan = restrict(make_plan(exps, preset), keep)
        if not plan.trials:
            raise UsageError("reproduce --run: no planned trial matches --training-presets, --algorithms and --seeds "
                             "(see hdrl reproduce --estimate without them)")
        # sharing is counted over every experiment, not only those of --only: of the set in use and of
        # the packaged one (a custom --experiments-dir may hold copies of a few packaged experiments)
        everything = make_plan(_experiments_all(args), preset)
        shared = shared_trials(everything)
        if args.experiments_dir:
            shared |= shared_trials(make_plan(load_experiments(None), preset))
        # the ETAs of the progress lines learn from every experiment's done trainings
        profiles = PaceProfiles(everything, root)  # each class's curves read once, here and in status
        work = missing_work(plan, root, shared=shared, profiles=profiles)
        runs = _runs_root(root, args)
        st = status(plan, root, profiles=profiles)["experiments"]
        done = ", ".join(f"{k} {v['done']}/{v['planned']}" for k, v in st.items())
        from .compute import estimate, load_rates

        left_h = estimate(plan, load_rates(), root, runs_root=runs)["total"].get("left_cpu_hours")
        cost = f", about {left_h:.1f} CPU h by reproduce/rates.yaml (an upper bound)" if left_h else ""
        print(f"reproduce --run --preset {preset}: {len(work)} trial(s) to run of {len(plan.trials)} planned "
              f"({done}){cost}; runs in {runs}", file=sys.stderr, flush=True)
        t0 = time.monotonic()
        if args.serial:
            from .sweep import run_serial

            failed = run_serial(work, root, runs, commit=args.commit)
        else:
            from .sweep import run_ray

            failed = run_ray(work, root, runs, address=args.address, max_concurrent=args.max_concurrent,
                             name=f"reproduce-{preset}", commit=args.commit)
        # counted from the results on disk: an interrupted sweep (Ctrl-C) leaves trials not done
        # (only this run's trials: results removed meanwhile by hand are not this run's)
        ran = {w["trial_id"] for w in work}
        left = sum(1 for w in missing_work(plan, root) if w["trial_id"] in ran)
        finished = len(work) - left
        stopped = left - failed
        print(f"reproduce --run: {finished} of {len(work)} trial(s) finished, {failed} failed"
              + (f", {stopped} not run or interrupted (run again to resume them)" if stopped > 0 else "")
              + f", {(time.monotonic() - t0) / 60:.1f} min", file=sys.stderr, flush=True)
        if not args.no_report:
            _report(root, exps, args)
            if args.commit:
                from .commit import commit_report

                commit_report(root)
        return 1 if failed or stopped > 0 else 0
    _report(root, exps, args)
    return 0


def _process(pid: int, host: str) -> str:
    """``pid N``, and ``on HOST`` when that is not this machine."""
    return f"pid {pid}" + ("" if host == socket.gethostname() else f" on {host}")


def _runs_root(root: Path, args) -> Path:
    from .plan import RUNS_SUBDIR

    return Path(args.runs_dir).resolve() if args.runs_dir else root / RUNS_SUBDIR


def _report(root: Path, exps, args) -> None:
    from .report import write_report

    t0 = time.monotonic()
    out, figures = write_report(root, exps if not args.only else _experiments_all(args), args.preset)
    print(f"wrote {out} and {len(figures)} figure(s) in {time.monotonic() - t0:.0f} s")


def _experiments_all(args):
    from .spec import load_experiments

    return load_experiments(args.experiments_dir)  # the document always covers every experiment


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="section 4 of the paper: REPRODUCTION.md from the committed results, "
                                         "or run the missing trials on Ray Tune (--run)")
    p.add_argument("--run", action="store_true", help="train and evaluate the trials not done yet (Ray Tune)")
    p.add_argument("--status", action="store_true", help="trials planned and done per experiment")
    p.add_argument("--estimate", action="store_true", help="training episodes and CPU hours per experiment, and what is left to run")
    p.add_argument("--calibrate", action="store_true", help="measure the training rates of this machine (rates.yaml)")
    p.add_argument("--json", action="store_true", help="with --status or --estimate: one JSON object")
    p.add_argument("--preset", default="auto", choices=("auto", "quick", "full"),
                   help="reproduction preset: quick (1 seed, few episodes) or full (the paper's counts); "
                        "--run and --status default to full, the report to auto (full where a trial is done)")
    p.add_argument("--only", default=None, metavar="EXP[,EXP]", help="experiments, e.g. fig6,table5 (default all)")
    p.add_argument("--training-presets", default=None, metavar="P[,P]",
                   help="with --run or --estimate: only the trials of these training presets (paper, default)")
    p.add_argument("--algorithms", default=None, metavar="A[,A]",
                   help="with --run or --estimate: only the trials of these algorithms, e.g. tbh-ddpg,tbh-sac")
    p.add_argument("--seeds", default=None, metavar="K[,K]",
                   help="with --run or --estimate: only the trials of these seeds, e.g. 1,2 (two processes can "
                        "split a sweep by seeds)")
    p.add_argument("--address", default=None, metavar="HOST:PORT",
                   help="join this Ray cluster (ray start --head on one machine); default: a local Ray on this machine")
    p.add_argument("--max-concurrent", type=count(1), default=None,
                   help="trials at once (default: as many as Ray has CPUs, one CPU each)")
    p.add_argument("--serial", action="store_true", help="without Ray: one trial after another in this process")
    p.add_argument("--root", default=".",
                   help="repository or study folder, whose docs/results/reproduce/ holds the results (default: "
                        "the current directory; --run creates it, the rest need it)")
    p.add_argument("--runs-dir", default=None, help="training runs (default ROOT/runs/reproduce)")
    p.add_argument("--experiments-dir", default=None, help="experiment YAML files (default: the packaged ones)")
    p.add_argument("--no-report", action="store_true", help="with --run: do not regenerate REPRODUCTION.md after")
    p.add_argument("--commit", action="store_true",
                   help="with --run: commit each finished trial's results to git (one commit per trial, its "
                        "result folders only)")
    p.add_argument("--calibrate-episodes", type=count(3), default=8, help=argparse_suppress())
    p.set_defaults(func=cmd_reproduce)


def argparse_suppress():
    import argparse

    return argparse.SUPPRESS
