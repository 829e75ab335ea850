"""Scheduling the missing trials: Ray Tune (the real path) or one after another (``--serial``, tests).

Ray Tune: every work item of :func:`.plan.missing_work` is one Tune trial of a grid over trial
ids, with resources ``{"cpu": 1}``; the trial function runs :func:`.trial.run_trial` on one torch
thread and reports its progress (phase, episode, reward, 100-episode average, ETA) through
``tune.report``, which Tune's table shows.  Trials are not restored by Tune: a new ``--run``
plans again from the committed results, and an interrupted training resumes from its own
checkpoint in ``runs/reproduce/<trial_id>/``.

* Local (default): ``ray.init(num_cpus=<cores>)`` on this machine only, bound to 127.0.0.1, no
  dashboard, no usage statistics; so at most <cores> trials run at once (``--max-concurrent``
  lowers that).
* ``--address HOST:6379``: joins a running Ray cluster (``ray start --head`` on one machine,
  ``ray start --address HOST:6379`` on the others) from one of its machines.  Every machine
  needs the project installed at the same path (the trials write ``runs/reproduce/`` there; put
  it on shared storage with ``--runs-dir`` so that an interrupted trial resumes wherever it
  lands).  The small results travel back through a Ray actor pinned to the driver's machine, so
  they are written into the driver's ``docs/results/reproduce/``; a second one holds the reference
  results (greedy, oracle) the trials have evaluated, so that trials on equal settings share them
  as a serial sweep's do (:class:`~.trial.ReferenceStore`).

A SIGTERM to the driver (``kill PID``, a scheduler's time limit) stops the sweep politely, as it
stops a serial one: the driver posts it on a third actor (:class:`~..learning.stopping.StopBoard`),
every trial in training reads it after its episode, writes a checkpoint and ends, a trial not
started yet ends at once, and then Tune stops the rest (a trial in its evaluation loses only that:
its training is finished and kept).  A second SIGTERM stops everything at once.
"""

from __future__ import annotations

import os
import socket
import sys
import time
from pathlib import Path

from ..learning.stopping import StopBoard, StopRequested, stop_on_sigterm
from .lock import TrialBusy
from .trial import FileSink, ReferenceResults, ReferenceStore, print_progress, run_trial

METRIC_COLUMNS = {"phase": "phase", "episode": "episode", "episodes": "of", "reward": "reward",
                  "avg100": "avg100", "ep_per_min": "ep/min", "eta_min": "ETA min"}


def run_serial(work: list[dict], root: Path, runs_root: Path, report=print_progress, commit: bool = False) -> int:
    """Every work item in order, in this process (no Ray), the trials sharing their reference
    results (:class:`~.trial.ReferenceResults`); with ``commit``, each finished trial's results are
    committed (:mod:`.commit`).  Returns the number of failures.  Ctrl-C ends the sweep after the
    trial it interrupts (the caller still prints its summary and writes the report); a SIGTERM
    raises :class:`StopRequested` at once (a scheduler's grace period leaves no time for a report)."""
    from .commit import commit_trial

    failures = 0
    references = ReferenceResults()
    for k, item in enumerate(work, 1):
        print(f"trial {k}/{len(work)}: {item['trial_id']} ({', '.join(e['experiment'] for e in item['evals'])})",
              file=sys.stderr, flush=True)
        try:
            result = run_trial(item, root, runs_root, FileSink(root), report, references)
            if not result["written"]:
                print(f"trial {item['trial_id']}: {result['training']}; skipped", file=sys.stderr, flush=True)
            elif commit:
                commit_trial(Path(root), item)
        except TrialBusy as exc:  # not a failure: it stays not done here, and the other process does it
            print(f"trial {exc}", file=sys.stderr, flush=True)
        except StopRequested as exc:  # SIGTERM: the training stopped with a checkpoint; so does the sweep, at once
            raise StopRequested(f"trial {item['trial_id']}: {exc}; the next --run resumes it") from None
        except KeyboardInterrupt:  # Ctrl-C: the sweep ends here, with its summary and report (as on Ray)
            print(f"trial {item['trial_id']}: interrupted (Ctrl-C); the next --run resumes it from its last "
                  "checkpoint", file=sys.stderr, flush=True)
            break
        except Exception as exc:  # noqa: BLE001 - one failed trial does not stop the sweep
            failures += 1
            print(f"trial {item['trial_id']} failed: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
    return failures


def _quiet_ray_env(local: bool) -> None:
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"  # no usage statistics leave the machine
    os.environ.setdefault("RAY_AIR_NEW_OUTPUT", "0")  # the classic table, with our progress columns
    os.environ.setdefault("RAY_DEDUP_LOGS", "0")
    if local:
        # Ray's single-machine mode (as on macOS / Windows): the node address is 127.0.0.1 and every
        # Ray process listens on the loopback interface only (without it Ray takes the address of
        # the default route and its gRPC servers listen on all interfaces).
        os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"


def init_ray(address: str | None, num_cpus: int | None = None):
    _quiet_ray_env(local=not address)
    import ray

    if address:
        return ray.init(address=address, include_dashboard=False, log_to_driver=True, logging_level="WARNING")
    from ray._private import ray_constants

    ray_constants.ENABLE_RAY_CLUSTER = False  # in case ray was imported before the variable was set
    return ray.init(num_cpus=num_cpus or os.cpu_count() or 1, include_dashboard=False,
                    _node_ip_address="127.0.0.1", log_to_driver=True, logging_level="WARNING")


#: Seconds between a Ray trial's questions to the sweep's StopBoard.  One question costs ~6 ms here
#: with both cores busy (BENCHMARKS.md), a few per cent of the shortest episodes (0.2 s) if asked
#: after each; so a SIGTERM reaches a trial within this, plus the episode it is in.
STOP_POLL_S = 2.0


def _tune_trial(config: dict, works: dict, root: str, runs_root: str, sink, references_store, stop_board,
                driver: tuple[int, str]) -> None:
    import ray
    from ray import tune

    def report(metrics: dict) -> None:
        tune.report({k: v for k, v in metrics.items() if k != "trial_id"})

    def the_end(phase: str, written: int = 0, note: str = "") -> None:
        # ``note``: a line for the sweep's terminal, printed by the driver (PoliteStop): a worker's own
        # stderr reaches the driver by Ray's log forwarding, which may still be behind when the sweep exits
        tune.report({"phase": phase, "episode": 0, "episodes": 0, "reward": float("nan"), "avg100": float("nan"),
                     "ep_per_min": 0.0, "eta_min": 0.0, "written": written, "note": note})

    asked = {"at": None, "stop": False}

    def stop_asked() -> bool:  # polled after every episode; the board is asked every STOP_POLL_S at most
        now = time.monotonic()
        if not asked["stop"] and (asked["at"] is None or now - asked["at"] >= STOP_POLL_S):
            asked["at"], asked["stop"] = now, ray.get(stop_board.requested.remote())
        return asked["stop"]

    tid = config["trial_id"]
    if stop_asked():  # the driver got a SIGTERM before this trial began
        the_end(NOT_BEGUN)
        return
    try:
        out = run_trial(works[tid], root, runs_root, sink, report, ReferenceResults(references_store), stop_asked,
                        sweep=driver)
    except TrialBusy as exc:
        the_end(BUSY, note=f"trial {exc}")
        return
    except StopRequested as exc:  # at an episode's end, with a checkpoint
        the_end(STOPPED, note=f"trial {tid}: {exc}; the next --run resumes it")
        return
    the_end(DONE, len(out["written"]))


#: The phase a Ray trial reports last: it finished; another process runs it (its lock is held);
#: the sweep's SIGTERM stopped its training, or came before it began.
DONE, BUSY, STOPPED, NOT_BEGUN = "done", "busy", "stopped", "not begun"


def _polite_stop(flag, board):
    """A Tune stopper for the driver's SIGTERM (``flag``, :func:`~..learning.stopping.stop_on_sigterm`):
    it posts the stop on ``board`` for the trials, and stops the experiment once no trial is
    still training (each of those ends at its episode's end, with a checkpoint).  It also prints
    each trial's last note (why it is busy or stopped) on the driver's stderr."""
    from ray import tune

    class PoliteStop(tune.Stopper):
        def __init__(self) -> None:
            self.phase: dict[str, str] = {}  # Tune's trial id -> the phase it reported last
            self.posted = False

        def __call__(self, trial_id: str, result: dict) -> bool:
            self.phase[trial_id] = result.get("phase", "")
            if result.get("note"):  # the trial's last word (busy, stopped), printed here on the driver
                print(result["note"], file=sys.stderr, flush=True)
            return False

        def stop_all(self) -> bool:
            if not flag.requested:
                return False
            if not self.posted:
                board.request.remote()
                self.posted = True
                print("reproduce --run: SIGTERM: each trial in training stops at the end of its episode, with a "
                      "checkpoint (a second SIGTERM stops at once)", file=sys.stderr, flush=True)
            return "train" not in self.phase.values()

        def stopped(self) -> int:
            return sum(1 for p in self.phase.values() if p == STOPPED)

    return PoliteStop()


def _commit_callback(works: dict, root: Path):
    """A Tune callback that commits each trial's results when it completes (on the driver, where
    the results are written)."""
    from ray import tune

    from .commit import commit_trial

    class CommitResults(tune.Callback):
        def on_trial_complete(self, iteration, trials, trial, **info):
            # a trial that Tune stopped (the sweep's SIGTERM, in its evaluation) may have written
            # part of its results: only a trial that reported DONE is committed
            if (trial.last_result or {}).get("phase") == DONE:
                commit_trial(root, works[trial.config["trial_id"]])

    return CommitResults()


def run_ray(work: list[dict], root: Path, runs_root: Path, address: str | None = None,
            max_concurrent: int | None = None, name: str = "reproduce", commit: bool = False) -> int:
    """Every work item as one Ray Tune trial (1 CPU each); with ``commit``, each finished trial's
    results are committed (:mod:`.commit`).  Returns the number of failed trials; raises
    :class:`StopRequested` after a SIGTERM stopped the sweep (see the module docstring)."""
    if not work:
        return 0
    init_ray(address)
    import ray
    from ray import tune
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    try:
        here = NodeAffinitySchedulingStrategy(ray.get_runtime_context().get_node_id(), soft=False)
        sink = ray.remote(num_cpus=0)(FileSink).options(scheduling_strategy=here).remote(str(Path(root).resolve()))
        store = ray.remote(num_cpus=0)(ReferenceStore).options(scheduling_strategy=here).remote()
        board = ray.remote(num_cpus=0)(StopBoard).options(scheduling_strategy=here).remote()
        works = {w["trial_id"]: w for w in work}
        trainable = tune.with_resources(
            tune.with_parameters(_tune_trial, works=works, root=str(Path(root).resolve()),
                                 runs_root=str(Path(runs_root).resolve()), sink=sink, references_store=store,
                                 stop_board=board, driver=(os.getpid(), socket.gethostname())),
            {"cpu": 1})
        reporter = tune.CLIReporter(metric_columns=METRIC_COLUMNS, parameter_columns={"trial_id": "trial"},
                                    max_column_length=64, max_report_frequency=15, max_progress_rows=40)
        storage = Path(runs_root).resolve() / "ray"
        storage.mkdir(parents=True, exist_ok=True)
        callbacks = [_commit_callback(works, Path(root).resolve())] if commit else None
        with stop_on_sigterm() as sigterm:  # here, in the main thread: Ray's own handler exits at once
            stopper = _polite_stop(sigterm, board)
            tuner = tune.Tuner(
                trainable,
                param_space={"trial_id": tune.grid_search([w["trial_id"] for w in work])},
                tune_config=tune.TuneConfig(max_concurrent_trials=max_concurrent, reuse_actors=False,
                                            trial_dirname_creator=lambda t: t.config["trial_id"]),
                run_config=tune.RunConfig(name=f"{name}-{time.strftime('%Y%m%d-%H%M%S')}", storage_path=str(storage),
                                          failure_config=tune.FailureConfig(max_failures=0),
                                          progress_reporter=reporter, verbose=1, stop=stopper,
                                          callbacks=callbacks))
            results = tuner.fit()
        failed = [r for r in results if r.error is not None]
        for r in failed:
            print(f"trial {r.config.get('trial_id')} failed: {r.error}", file=sys.stderr)
        if sigterm.requested:  # as a serial sweep: at once, with no summary or report (a grace period is short)
            raise StopRequested(f"{stopper.stopped()} trial(s) stopped at the end of an episode with a checkpoint; "
                                "the next --run resumes them")
        return len(failed)
    finally:
        ray.shutdown()
