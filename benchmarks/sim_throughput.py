"""Throughput of the simulator core, in one process: slots/s, observations/s, optimal_split calls/s.

    .venv/bin/python benchmarks/sim_throughput.py                  # this tree; medians of 7 repeats
    .venv/bin/python benchmarks/sim_throughput.py --json           # the same, one JSON object
    .venv/bin/python benchmarks/sim_throughput.py --baseline DIR   # A/B against another source tree

* slots/s: MissionSim on scenario 1, flight_step + slot_step, with a cheap fixed policy (a seeded
  random sequence of the options north/east/south/west/hover, no land: episodes run until the
  battery is empty) and the equal split.  Episodes are reset with seeds 0, 1, ... until ``--slots``
  slots have run; one repeat = one such run.
* observations/s: MissionSim.upper_features() (the centred maps [5, 31, 31] plus E / E_max) at the
  cells of a recorded episode, and ObservationBuilder.maps() alone.
* optimal_split calls/s: over the slots the greedy policy meets in scenarios 1-3 (seed 0), i.e. the
  real inputs (about 95% of them without interference); per-call medians for I = 0 and I > 0 too.

Targets on one core: >= 20,000 slots/s, >= 5,000 observations/s; optimal_split < 0.5 ms per call (median,
7 nodes).  Each rate is given twice, per wall-clock second and per CPU-second of this process (on a
shared machine the second is the better estimate of one core), as the median over ``--repeats``
repeats with min and max beside it.  Below the slots/s target (per CPU-second) a cProfile summary of
the simulation loop follows (``--profile`` prints it always).
With ``--baseline DIR`` (a source tree with src/uav_sim, src/iot_field, src/hdrl_planner, e.g. a copy
from before a change) both trees run in alternation, each repeat in a fresh worker process of its
own, on the same optimal_split inputs; ratios are the medians of the per-pair ratios (same run,
same machine state).  On a shared machine, read the min/max spread before the medians.
"""

from __future__ import annotations

import argparse
import cProfile
import datetime
import io
import json
import os
import platform
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("uav_sim", "iot_field", "hdrl_planner")
TARGETS = {"slots_per_s": 20000.0, "observations_per_s": 5000.0}


# ---- machine -------------------------------------------------------------------------------------
def machine() -> dict:
    model = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numpy as np

    try:
        date = subprocess.run(["date"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        date = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    return {
        "date": date,
        "nproc": os.cpu_count(),
        "usable_cpus": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count(),
        "cpu_model": model,
        "load_average": [round(x, 2) for x in os.getloadavg()],
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
    }


# ---- the measurements ------------------------------------------------------------------------------
def make_sim(scenario: int = 1):
    from hdrl_planner.envs import make_sim as _make_sim

    return _make_sim(scenario)


class Clock:
    """Wall-clock and CPU time of this process (on a shared machine the CPU rate is the better
    estimate of what one core does; both are reported)."""

    def __enter__(self):
        self.wall, self.cpu = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc):
        self.wall, self.cpu = time.perf_counter() - self.wall, time.process_time() - self.cpu
        return False

    def rates(self, count: int) -> tuple[float, float]:
        return count / self.wall, count / max(self.cpu, 1e-9)


def simulation_run(sim, n_slots: int, options: list[int], equal) -> int:
    """Episodes (seeds 0, 1, ...) until n_slots slots ran; returns the slots run."""
    k = slots = episode = 0
    while slots < n_slots:
        sim.reset(episode)
        episode += 1
        while not sim.done:
            step = sim.flight_step(options[k % len(options)])
            k += 1
            if step.terminated:
                break
            while not sim.slot_step(equal).period_done:
                slots += 1
            slots += 1
    return slots


def bench_simulation(repeats: int, n_slots: int) -> tuple[list[tuple[float, float]], object]:
    import numpy as np

    sim = make_sim(1)
    equal = np.full(sim.num_nodes, sim.bandwidth_hz / sim.num_nodes)
    options = np.random.default_rng(12345).integers(0, 5, size=4096).tolist()  # N/E/S/W/hover, no land
    simulation_run(sim, 2000, options, equal)  # warm-up
    rates = []
    for _ in range(repeats):
        with Clock() as clock:
            slots = simulation_run(sim, n_slots, options, equal)
        rates.append(clock.rates(slots))
    return rates, (sim, options, equal)


def profile_simulation(state, n_slots: int, top: int = 18) -> str:
    sim, options, equal = state
    prof = cProfile.Profile()
    prof.enable()
    simulation_run(sim, n_slots, options, equal)
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    lines = [ln for ln in out.getvalue().splitlines() if ln.strip()]
    start = next((i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls")), 0)
    return "\n".join(lines[start:]).replace(str(REPO) + "/", "")


def bench_observations(repeats: int, n_obs: int) -> tuple[list[tuple], list[tuple]]:
    import numpy as np

    sim = make_sim(1)
    options = np.random.default_rng(7).integers(0, 5, size=4096).tolist()
    equal = np.full(sim.num_nodes, sim.bandwidth_hz / sim.num_nodes)
    sim.reset(0)
    cells, k = [], 0
    while not sim.done:  # one episode: the cells an agent would observe from
        cells.append(sim.cell)
        if sim.flight_step(options[k]).terminated:
            break
        k += 1
        while not sim.slot_step(equal).period_done:
            pass
    builder = sim.observation
    upper, maps_only = [], []
    for _ in range(repeats):
        with Clock() as clock:
            for i in range(n_obs):
                sim.uav.cell = cells[i % len(cells)]  # the observation reads only the cell and the layers
                sim.upper_features()
        upper.append(clock.rates(n_obs))
        with Clock() as clock:
            for i in range(n_obs):
                builder.maps(cells[i % len(cells)])
        maps_only.append(clock.rates(n_obs))
    return upper, maps_only


def collect_split_inputs() -> list[tuple]:
    """(signal_w, interference_w, remaining_mb, noise_factor) of every slot of greedy episodes."""
    from hdrl_planner.policies import make_policy

    inputs = []
    for scenario in (1, 2, 3):
        sim = make_sim(scenario)
        policy = make_policy("greedy")
        sim.reset(0)
        policy.reset(sim, 0)
        while not sim.done:
            if sim.flight_step(policy.option(sim)).terminated:
                break
            while True:
                ch = sim.slot_channel
                inputs.append((ch.signal_w.copy(), float(ch.interference_w), sim.field.remaining_mb.copy(),
                               float(ch.noise_factor)))
                if sim.slot_step(policy.split(sim)).period_done:
                    break
    return inputs


def bench_split(repeats: int, inputs: list[tuple], max_calls: int) -> dict:
    import numpy as np

    from hdrl_planner.config import load_config
    from iot_field.bandwidth import optimal_split

    cfg = load_config()
    total, psd, tau = cfg.channel.bandwidth_hz, cfg.channel.noise_psd_w_per_hz, cfg.slot_s
    step = max(1, len(inputs) // max_calls)
    sample = inputs[::step][:max_calls]
    for s, i, d, nf in sample[:20]:  # warm-up
        optimal_split(s, i, d, total, psd, nf, tau)
    rates, per_call = [], []
    for _ in range(repeats):
        times = []
        with Clock() as clock:
            for s, i, d, nf in sample:
                t0 = time.perf_counter()
                optimal_split(s, i, d, total, psd, nf, tau)
                times.append(time.perf_counter() - t0)
        rates.append(clock.rates(len(sample)))
        per_call.append(times)
    per_call = np.median(np.array(per_call), axis=0)  # each input's median over the repeats
    jammed = np.array([i > 0.0 for _, i, _, _ in sample])
    return {
        "calls": len(sample),
        "rates": rates,
        "median_ms": float(np.median(per_call) * 1e3),
        "p90_ms": float(np.percentile(per_call, 90) * 1e3),
        "max_ms": float(per_call.max() * 1e3),
        "median_ms_no_interference": float(np.median(per_call[~jammed]) * 1e3) if (~jammed).any() else None,
        "median_ms_interference": float(np.median(per_call[jammed]) * 1e3) if jammed.any() else None,
        "share_with_interference": float(jammed.mean()),
        "nodes": int(sample[0][0].size) if sample else 0,
    }


def summary(values: list[float]) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "runs": values}


def summaries(rates: list[tuple[float, float]]) -> dict:
    """Wall-clock rates at the top level, CPU-time rates under "cpu"."""
    out = summary([w for w, _ in rates])
    out["cpu"] = summary([c for _, c in rates])
    return out


def run_all(args) -> dict:
    import iot_field

    result = {"machine": machine(), "tree": str(Path(iot_field.__file__).resolve().parents[3])}
    sim_rates, state = bench_simulation(args.repeats, args.slots)
    result["slots_per_s"] = summaries(sim_rates)
    upper, maps_only = bench_observations(args.repeats, args.observations)
    result["observations_per_s"] = summaries(upper)
    result["maps_per_s"] = summaries(maps_only)
    if args.split_inputs_file:
        import pickle

        with open(args.split_inputs_file, "rb") as fh:
            inputs = pickle.load(fh)
    else:
        inputs = collect_split_inputs()
    split = bench_split(args.repeats, inputs, args.split_calls)
    result["split_calls_per_s"] = summaries(split.pop("rates"))
    result["split"] = split
    below = result["slots_per_s"]["cpu"]["median"] < TARGETS["slots_per_s"]
    if args.profile or (below and not args.no_profile):
        result["profile"] = profile_simulation(state, args.slots)
    return result


# ---- output ----------------------------------------------------------------------------------------
def fmt(s: dict, unit: str) -> str:
    c = s["cpu"]
    return (f"{s['median']:>10,.0f} {unit} wall-clock (min {s['min']:,.0f}, max {s['max']:,.0f}); "
            f"{c['median']:>10,.0f} per CPU-second (min {c['min']:,.0f}, max {c['max']:,.0f}); {len(s['runs'])} runs")


def print_report(r: dict) -> None:
    m = r["machine"]
    print(f"date      {m['date']}")
    print(f"machine   {m['cpu_model']}, nproc {m['nproc']} (usable {m['usable_cpus']}), load average "
          f"{' '.join(str(x) for x in m['load_average'])}")
    print(f"software  Python {m['python']}, numpy {m['numpy']}, {m['platform']}")
    print(f"tree      {r['tree']}")
    print(f"simulation      {fmt(r['slots_per_s'], 'slots/s')}   target >= {TARGETS['slots_per_s']:,.0f}")
    print(f"observations    {fmt(r['observations_per_s'], 'upper_features/s')}   target >= "
          f"{TARGETS['observations_per_s']:,.0f}")
    print(f"                {fmt(r['maps_per_s'], 'maps/s')}")
    sp = r["split"]
    print(f"optimal_split   {fmt(r['split_calls_per_s'], 'calls/s')}")
    extra = ""
    if sp["median_ms_no_interference"] is not None:
        extra += f", I = 0: {sp['median_ms_no_interference']:.3f} ms"
    if sp["median_ms_interference"] is not None:
        extra += f", I > 0: {sp['median_ms_interference']:.3f} ms"
    print(f"                per call median {sp['median_ms']:.3f} ms, p90 {sp['p90_ms']:.3f} ms, max "
          f"{sp['max_ms']:.3f} ms{extra}  ({sp['calls']} greedy slots, {sp['nodes']} nodes, "
          f"{100 * sp['share_with_interference']:.1f}% with I > 0; target median < 0.5 ms)")
    if "profile" in r:
        print("\nprofile of the simulation loop (cProfile, by own time):")
        print(r["profile"])


def compare(args) -> int:
    """Both trees in alternation, one worker process per repeat and tree."""
    baseline = Path(args.baseline).resolve()
    trees = {"baseline": baseline, "current": REPO}
    for name, tree in trees.items():
        missing = [p for p in PACKAGES if not (tree / "src" / p / p).is_dir()]
        if missing:
            print(f"{name} tree {tree}: no src/{missing[0]}/{missing[0]}", file=sys.stderr)
            return 2
    with tempfile.TemporaryDirectory() as tmp:
        inputs_file = Path(tmp) / "split_inputs.pkl"
        import pickle

        with open(inputs_file, "wb") as fh:
            pickle.dump(collect_split_inputs(), fh)
        runs = {name: [] for name in trees}
        for rep in range(args.repeats):
            for name, tree in trees.items():
                env = dict(os.environ, PYTHONPATH=os.pathsep.join(str(tree / "src" / p) for p in PACKAGES))
                cmd = [sys.executable, __file__, "--json", "--repeats", "1", "--slots", str(args.slots),
                       "--observations", str(args.observations), "--split-calls", str(args.split_calls),
                       "--split-inputs-file", str(inputs_file), "--no-profile"]
                out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
                runs[name].append(json.loads(out))
                print(f"repeat {rep + 1}/{args.repeats} {name:8s} {runs[name][-1]['slots_per_s']['median']:,.0f} "
                      f"slots/s wall-clock, {runs[name][-1]['slots_per_s']['cpu']['median']:,.0f} per CPU-second",
                      file=sys.stderr)
    metrics = [("slots_per_s", "simulation slots/s"), ("observations_per_s", "upper_features/s"),
               ("maps_per_s", "maps/s"), ("split_calls_per_s", "optimal_split calls/s")]
    report = {"machine": machine(), "baseline": str(baseline), "current": str(REPO), "metrics": {}}
    for key, label in metrics:
        entry = {"label": label}
        for clock in ("wall", "cpu"):
            vals = {name: [r[key]["median"] if clock == "wall" else r[key]["cpu"]["median"] for r in runs[name]]
                    for name in trees}
            ratios = [c / b for c, b in zip(vals["current"], vals["baseline"])]
            entry[clock] = {"baseline": summary(vals["baseline"]), "current": summary(vals["current"]),
                            "ratio": summary(ratios)}
        report["metrics"][key] = entry
    for name in trees:
        report[f"split_ms_{name}"] = statistics.median(r["split"]["median_ms"] for r in runs[name])
    if args.json:
        print(json.dumps(report))
        return 0
    m = report["machine"]
    print(f"date      {m['date']}")
    print(f"machine   {m['cpu_model']}, nproc {m['nproc']} (usable {m['usable_cpus']}), load average "
          f"{' '.join(str(x) for x in m['load_average'])}")
    print(f"baseline  {baseline}\ncurrent   {REPO}")
    print(f"{args.repeats} alternating repeats (one worker process each); medians (min..max); ratio = "
          f"median of the per-repeat current/baseline ratios")
    for key, entry in report["metrics"].items():
        for clock, unit in (("wall", "wall-clock"), ("cpu", "per CPU-second")):
            b, c, q = entry[clock]["baseline"], entry[clock]["current"], entry[clock]["ratio"]
            print(f"  {entry['label']:22s} {unit:15s} baseline {b['median']:>9,.0f} ({b['min']:,.0f}..{b['max']:,.0f})"
                  f"  current {c['median']:>9,.0f} ({c['min']:,.0f}..{c['max']:,.0f})  ratio {q['median']:.2f}x "
                  f"({q['min']:.2f}..{q['max']:.2f})")
    print(f"  optimal_split per call median: baseline {report['split_ms_baseline']:.3f} ms, current "
          f"{report['split_ms_current']:.3f} ms")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=7, help="repeats per measurement (default 7)")
    ap.add_argument("--slots", type=int, default=20000, help="slots per simulation repeat (default 20000)")
    ap.add_argument("--observations", type=int, default=20000, help="observations per repeat (default 20000)")
    ap.add_argument("--split-calls", type=int, default=2000, help="optimal_split calls per repeat (default 2000)")
    ap.add_argument("--split-inputs-file", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--baseline", default=None, help="A/B against this source tree (alternating workers)")
    ap.add_argument("--profile", action="store_true", help="print a cProfile summary of the simulation loop")
    ap.add_argument("--no-profile", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)
    if args.baseline:
        return compare(args)
    result = run_all(args)
    if args.json:
        print(json.dumps(result))
    else:
        print_report(result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
